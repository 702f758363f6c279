// The in-process material points of in_process.hpp.
#include "coupling/points/in_process.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "coupling/surrogates/parameters.hpp"
#include "coupling/surrogates/uniaxial.hpp"
#include "dem/common/binary.hpp"

namespace sscm::coupling {
namespace {

void validate(const SurrogateInSitu& s, const char* who) {
  auto fail = [&](const char* key, const char* range, double value) {
    throw std::invalid_argument(std::string(who) + ": " + key + " must be " + range + "; got " +
                                std::to_string(value));
  };
  if (!(s.porosity > 0.0 && s.porosity < 1.0)) fail("porosity", "in (0, 1)", s.porosity);
  if (!(s.sigma_v0_MPa > 0.0) || !std::isfinite(s.sigma_v0_MPa)) fail("sigma_v0_MPa", "> 0", s.sigma_v0_MPa);
  if (!(s.sigma_h0_MPa > 0.0) || !std::isfinite(s.sigma_h0_MPa)) fail("sigma_h0_MPa", "> 0", s.sigma_h0_MPa);
  if (std::string problem =
          surrogates::parameter::out_of_range(surrogates::parameter::poisson_ratio, s.poisson_ratio);
      !problem.empty())
    throw std::invalid_argument(std::string(who) + ": " + problem);
}

// Response of a one-dimensional law from its vertical stress (MPa) and strain.
Response uniaxial_response(const SurrogateInSitu& in, double sigma_v_MPa, double eps, double tangent_MPa) {
  Response r;
  r.sigma_v_Pa = sigma_v_MPa * 1e6;
  r.sigma_h_Pa =
      surrogates::uniaxial_lateral_stress(in.sigma_h0_MPa, in.poisson_ratio, sigma_v_MPa, in.sigma_v0_MPa) *
      1e6;
  r.tangent_Pa = tangent_MPa * 1e6;
  r.tangent_exact = true;
  r.eps_vol = eps;  // no lateral strain
  r.porosity = surrogates::porosity_after_strain(in.porosity, eps);
  return r;
}

// A trial refused for `reason`: the committed response, cut_increment (the master cuts).
Trial refused(const Trial& committed, std::string reason) {
  Trial t = committed;
  t.refusal = Refusal::cut_increment;
  t.reason = std::move(reason);
  return t;
}

constexpr std::uint64_t kRticmTag = 0x314d434954524d50ull;  // "PMRTICM1"

}  // namespace

// ---------------------------------------------------------------------------------------------
// LinearPoint

LinearPoint::LinearPoint(double C_m_per_MPa, SurrogateInSitu in_situ)
    : C_m_per_MPa_(C_m_per_MPa), in_situ_(in_situ) {
  if (std::string problem =
          surrogates::parameter::out_of_range(surrogates::parameter::C_m_per_MPa, C_m_per_MPa);
      !problem.empty())
    throw std::invalid_argument("linear point: " + problem);
  validate(in_situ, "linear point");
  set_committed(evaluate(0.0), 0.0, 0.0);
}

std::unique_ptr<LinearPoint> LinearPoint::from_checkpoint(double C_m_per_MPa, SurrogateInSitu in_situ,
                                                          std::span<const std::byte> bytes) {
  const CheckpointHeader h = parse_checkpoint(bytes);
  if (h.kind != "linear") throw std::runtime_error("linear point: a checkpoint of a '" + h.kind + "' point");
  auto p = std::make_unique<LinearPoint>(C_m_per_MPa, in_situ);
  p->set_committed(h.committed, h.committed_eps, h.committed_time);
  return p;
}

Trial LinearPoint::evaluate(double eps) const {
  Trial t;
  const double sigma_v = in_situ_.sigma_v0_MPa + eps / C_m_per_MPa_;
  t.response = uniaxial_response(in_situ_, sigma_v, eps, 1.0 / C_m_per_MPa_);
  return t;
}

// Outside the domain the linear FMU shares (coupling/surrogates/uniaxial.hpp) the trial is
// refused with the FMU's reason, checked on the same numbers in the same order.
Trial LinearPoint::run_trial(double eps, double, double) {
  if (std::string why = surrogates::strain_outside_domain(in_situ_.porosity, eps); !why.empty())
    return refused(committed(), "linear point: " + why);
  const double sigma_v = in_situ_.sigma_v0_MPa + eps / C_m_per_MPa_;
  const double sigma_h = surrogates::uniaxial_lateral_stress(in_situ_.sigma_h0_MPa, in_situ_.poisson_ratio,
                                                             sigma_v, in_situ_.sigma_v0_MPa);
  if (std::string why = surrogates::stress_outside_domain(eps, sigma_v, sigma_h); !why.empty())
    return refused(committed(), "linear point: " + why);
  return evaluate(eps);
}

// ---------------------------------------------------------------------------------------------
// RticmPoint

RticmPoint::RticmPoint(const rticm::Parameters& p, SurrogateInSitu in_situ) : model_(p), in_situ_(in_situ) {
  in_situ_.sigma_v0_MPa = p.sigma_ref_MPa;
  validate(in_situ_, "RTiCM point");
  committed_state_ = model_.state();
  set_committed(response_of(committed_state_), 0.0, 0.0);
}

Trial RticmPoint::response_of(const rticm::State& s) const {
  Trial t;
  t.response = uniaxial_response(in_situ_, s.sigma_MPa, s.eps, s.tangent_MPa);
  return t;
}

// The domain the RTiCM FMU shares (coupling/surrogates/uniaxial.hpp), checked as the FMU does:
// a strain that leaves no volume or pore space before the integration, a tensile stress on the
// state the step ends in (the RTiCM class refuses a tensile vertical stress itself). A refused
// trial leaves the model at the committed state.
Trial RticmPoint::run_trial(double eps, double, double dt_s) {
  model_.set_state(committed_state_);
  if (std::string why = surrogates::strain_outside_domain(in_situ_.porosity, eps); !why.empty())
    return refused(committed(), "RTiCM point: " + why);
  try {
    if (dt_s > 0.0)
      model_.step(eps, dt_s);
    else
      model_.impose_instantaneous_strain(eps);
  } catch (const rticm::StepFailure& e) {
    model_.set_state(committed_state_);
    return refused(committed(), std::string("RTiCM point: ") + e.what());
  }
  const rticm::State& s = model_.state();
  const double sigma_h = surrogates::uniaxial_lateral_stress(in_situ_.sigma_h0_MPa, in_situ_.poisson_ratio,
                                                             s.sigma_MPa, in_situ_.sigma_v0_MPa);
  if (std::string why = surrogates::stress_outside_domain(s.eps, s.sigma_MPa, sigma_h); !why.empty()) {
    model_.set_state(committed_state_);
    return refused(committed(), "RTiCM point: " + why);
  }
  return response_of(s);
}

std::vector<std::byte> RticmPoint::save_committed() const {
  dem::common::ByteWriter w;
  w.tag(kRticmTag);
  w.put(committed_state_.time_s);
  w.put(committed_state_.eps);
  w.put(committed_state_.eps_inelastic);
  w.put(committed_state_.sigma_MPa);
  w.put(committed_state_.tangent_MPa);
  return w.take();
}

std::unique_ptr<RticmPoint> RticmPoint::from_checkpoint(const rticm::Parameters& p, SurrogateInSitu in_situ,
                                                        std::span<const std::byte> bytes) {
  const CheckpointHeader h = parse_checkpoint(bytes);
  if (h.kind != "rticm") throw std::runtime_error("RTiCM point: a checkpoint of a '" + h.kind + "' point");
  auto point = std::make_unique<RticmPoint>(p, in_situ);
  dem::common::ByteReader r(h.body);
  r.expect_tag(kRticmTag, "an RTiCM point state");
  rticm::State s;
  s.time_s = r.get<double>();
  s.eps = r.get<double>();
  s.eps_inelastic = r.get<double>();
  s.sigma_MPa = r.get<double>();
  s.tangent_MPa = r.get<double>();
  point->model_.set_state(s);
  point->committed_state_ = s;
  point->set_committed(h.committed, h.committed_eps, h.committed_time);
  return point;
}

}  // namespace sscm::coupling
