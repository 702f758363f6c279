#include "dem/bench/b1.hpp"

namespace dem::bench {

Engine<LinearSpringDashpot> make_b1_engine(Particles particles, const B1Settings& s) {
  return make_b1_engine<LinearSpringDashpot>(std::move(particles), s, B1Physics::particle_params(),
                                             B1Physics::wall_params());
}

}  // namespace dem::bench
