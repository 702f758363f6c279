#include "dem/bench/b1.hpp"

namespace dem::bench {

Engine<LinearSpringDashpot> make_b1_engine(Particles particles, const B1Settings& s) {
  Box box;
  const double lengths[3] = {B1Physics::box_x * s.box_scale, B1Physics::box_y * s.box_scale,
                             B1Physics::box_z * s.box_scale};
  for (int k = 0; k < 3; ++k) {
    box.lo[k] = 0.0;
    box.hi[k] = lengths[k];
  }
  EngineSettings es;
  es.time_step = B1Physics::time_step;
  es.skin = s.skin;
  es.threads = s.threads;
  Engine<LinearSpringDashpot> engine(std::move(particles), box, B1Physics::particle_params(),
                                     B1Physics::wall_params(), es);
  // Each wall travels 0.25 % of its box side over 20,000 steps (the reference schedule).
  const double duration = 20000 * B1Physics::time_step;
  for (int k = 0; k < 3; ++k) {
    AxisControl c;
    c.mode = WallControl::velocity;
    c.inward_velocity = 0.0025 * lengths[k] / duration;
    engine.set_axis_control(k, c);
  }
  return engine;
}

}  // namespace dem::bench
