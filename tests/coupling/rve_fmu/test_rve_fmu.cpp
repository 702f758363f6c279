// The sscm_rve FMU as an importer sees it (coupling/importer on build/fmu/sscm_rve.fmu), on the
// small sample of test_rve_point.cpp (21.5 % sample at 0.3x size, in-situ 10 / 6 MPa, no cache):
// - the XML's parameter defaults describe the paper's 21.5 % sample at 35 / 22 MPa;
// - a typical master sequence reaches the strain target, lateral strain stays zero;
// - Get/SetFMUstate: repeating a step after a restore is bitwise identical (all outputs);
// - a state serialized in one process continues identically in another process, in an
//   instance that was only instantiated (the reference importer's sequence);
// - two instances interleaved give what each gives alone;
// - a step the sample cannot take (breakdown) is fmi2Discard with the reason logged, the
//   status queries answer, the status output reads breakdown in stepFailed, and a restored
//   state steps again;
// - tangent_is_exact is 0 (the tangent is a secant);
// - a bad parameter value fails initialisation with a message naming it;
// - step_affine_flow reaches the strain steps (the same stress as RvePoint's with the flow);
// - the parameters' defaults and declared ranges are the case files' (one definition of each).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "coupling/importer/fmu.hpp"
#include "coupling/rve_fmu/point_fields.hpp"
#include "coupling/rve_fmu/rve_point.hpp"
#include "dem/config/run_case.hpp"
#include "dem/contact/sscm_parameters.hpp"
#include "dem/packing/parameters.hpp"
#include "dem/rve/parameters.hpp"

namespace {

using sscm::importer::Fmu;
using sscm::importer::Instance;
using sscm::importer::StepStatus;

const char* kOutputs[] = {"sigma_xx_MPa",     "sigma_yy_MPa",    "sigma_zz_MPa",   "eps_xx_actual",
                          "eps_yy_actual",    "eps_zz_actual",   "eps_vol",        "porosity_current",
                          "unbalanced_ratio", "inertial_number", "tangent_zz_MPa", "particle_steps"};

std::shared_ptr<Fmu> fmu() {
  static std::shared_ptr<Fmu> f = Fmu::open(SSCM_RVE_FMU);
  return f;
}

void small(Instance& c) {
  c.set_real("size_factor", 0.3);
  c.set_real("sigma_v0_MPa", 10.0);
  c.set_real("sigma_h0_MPa", 6.0);
  c.set_boolean("use_cache", false);
}

Instance started(const std::string& name) {
  Instance c(fmu(), name);
  small(c);
  c.setup_experiment(0.0);
  c.enter_initialization_mode();
  c.exit_initialization_mode();
  return c;
}

std::vector<double> outputs(const Instance& c) {
  std::vector<double> v;
  for (const char* n : kOutputs) v.push_back(c.get_real(n));
  for (const char* n : {"broken_grains", "contacts", "grains", "status", "tangent_is_exact"})
    v.push_back(c.get_integer(n));
  return v;
}

bool bitwise(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(RveFmu, DefaultsDescribeThePapersSampleInSitu) {
  const auto& md = fmu()->model_description();
  EXPECT_EQ(md.variable("porosity").start_value(), 0.215);
  EXPECT_EQ(md.variable("sigma_v0_MPa").start_value(), 35.0);
  EXPECT_EQ(md.variable("sigma_h0_MPa").start_value(), 22.0);
  EXPECT_EQ(md.variable("size_factor").start_value(), 1.0);
  EXPECT_EQ(md.variable("seed").start_value(), 1.0);
  EXPECT_EQ(md.variable("E_g_GPa").start_value(), 90.0);  // Table 1, 21.5 % row
  EXPECT_EQ(md.variable("T_c_um").start_value(), 5.2);
  EXPECT_TRUE(md.co_simulation->can_get_and_set_fmu_state);
  EXPECT_TRUE(md.co_simulation->can_serialize_fmu_state);
}

// One definition of each parameter: the FMU declares the default and the range the
// case files have, and the case reader refuses a value just outside that same range, naming it.
// FMI's min and max are closed, so an open end shows as the bound itself in the XML and as the
// first refused value in the case.
struct SharedParameter {
  const char* fmu_name;  // the FMU variable
  const char* table;     // where a case file gives it
  const dem::Parameter& definition;
  bool integer;
};

// The case the FMU composes (its default_case.toml, with a [numerics] table) with `key = value`
// in `table`.
std::string case_with(const std::string& table, const std::string& key, const std::string& value) {
  std::string text = sscm::rve_fmu::default_case_text() + "\n[numerics]\n";
  // Drop the key where the case has it, then give it at the top of its table.
  if (const auto at = text.find("\n" + key + " = "); at != std::string::npos)
    text.erase(at + 1, text.find('\n', at + 1) - at);
  const std::string header = "[" + table + "]";
  const auto line_end = text.find('\n', text.find("\n" + header) + 1);
  text.insert(line_end + 1, key + " = " + value + "\n");
  return text;
}

std::optional<std::string> case_error(const std::string& text) {
  try {
    (void)dem::config::parse_run_case_text(text, "ranges.toml");
  } catch (const dem::config::CaseError& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

TEST(RveFmu, ParameterDefaultsAndRangesAreTheCaseFilesOnes) {
  namespace sample = dem::packing::parameter;
  namespace numerics = dem::rve::parameter;
  namespace material = dem::contact::sscm_parameter;
  const SharedParameter shared[] = {
      {"porosity", "sample", sample::porosity, false},
      {"size_factor", "sample", sample::size_factor, false},
      {"seed", "sample", sample::seed, true},
      {"sigma_v0_MPa", "protocol", numerics::initial_axial_MPa, false},
      {"sigma_h0_MPa", "protocol", numerics::initial_lateral_MPa, false},
      {"R_r", "material", material::R_r, false},
      {"K_IC_MPa_sqrt_m", "material", material::K_IC_MPa_sqrt_m, false},
      {"threads", "numerics", numerics::threads, true},
      {"time_step_safety", "numerics", sscm::rve_fmu::parameter::time_step_safety, false},
      {"mass_scaling_max", "numerics", numerics::mass_scaling_max, false},
      {"equilibrium_unbalanced_ratio", "numerics", numerics::equilibrium_unbalanced_ratio, false},
  };
  constexpr double inf = std::numeric_limits<double>::infinity();
  const auto& md = fmu()->model_description();
  for (const SharedParameter& s : shared) {
    const dem::Parameter& p = s.definition;
    SCOPED_TRACE(s.fmu_name);
    const auto& v = md.variable(s.fmu_name);
    EXPECT_EQ(v.start_value(), p.default_value);
    ASSERT_TRUE(v.min.has_value() && v.max.has_value());
    EXPECT_EQ(*v.min, p.range.lo);
    EXPECT_EQ(*v.max, p.range.hi);

    // The case reader: the first value outside on each side is refused with the same range;
    // a closed finite bound is accepted.
    const std::string range = dem::describe(p.range);
    const double step = s.integer ? 1.0 : 0.0;
    const auto outside = [&](double bound, bool open, double away) {
      if (open) return bound;
      return s.integer ? bound + away * step : std::nextafter(bound, away * inf);
    };
    for (const double away : {-1.0, 1.0}) {
      const double bound = away < 0 ? p.range.lo : p.range.hi;
      const bool open = away < 0 ? p.range.lo_open : p.range.hi_open;
      if (std::isinf(bound) && !open) continue;  // +inf allowed: nothing beyond it
      const double value = outside(bound, open, away);
      const std::string text =
          s.integer ? fmt::format("{}", static_cast<long long>(value)) : fmt::format("{}", value);
      const auto error = case_error(case_with(s.table, p.name, text));
      ASSERT_TRUE(error.has_value()) << p.name << " = " << text << " accepted";
      EXPECT_NE(error->find(std::string(s.table) + "." + p.name + ": must be " + range), std::string::npos)
          << *error << "\n  should state " << range;
      if (!open && std::isfinite(bound)) {
        const std::string at =
            s.integer ? fmt::format("{}", static_cast<long long>(bound)) : fmt::format("{}", bound);
        EXPECT_FALSE(case_error(case_with(s.table, p.name, at)).has_value()) << p.name << " = " << at;
      }
    }
  }
}

TEST(RveFmu, TypicalMasterSequenceReachesTheTarget) {
  Instance c = started("typical");
  EXPECT_NEAR(c.get_real("sigma_zz_MPa"), 10.0, 0.1);
  EXPECT_GT(c.get_real("tangent_zz_MPa"), 0.0);
  EXPECT_EQ(c.get_integer("tangent_is_exact"), 0);  // a secant (of the probe, then of each step)
  EXPECT_EQ(c.get_integer("status"), 0);
  double t = 0.0;
  double previous = c.get_real("sigma_zz_MPa");
  for (int k = 1; k <= 3; ++k) {
    c.set_real("eps_zz", 2e-4 * k);
    ASSERT_EQ(c.do_step(t, 0.1), StepStatus::ok);
    t = 0.1 * k;  // communication points with round-off: 0.30000000000000004 is accepted
    EXPECT_NEAR(c.get_real("eps_zz_actual"), 2e-4 * k, 1e-12);  // the last DEM step lands on the target
    EXPECT_NEAR(c.get_real("eps_xx_actual"), 0.0, 1e-12);
    EXPECT_GT(c.get_real("sigma_zz_MPa"), previous);
    previous = c.get_real("sigma_zz_MPa");
    EXPECT_LT(c.get_real("unbalanced_ratio"), 1e-3);  // the equilibrium criterion
  }
}

// step_affine_flow (a Boolean parameter) reaches the strain steps: one fast, unramped step of 2e-4
// comes out stiffer with the flow than without, as RvePoint measures it (-1 % against -5 % of the
// slow control on this sample, test_rve_point.cpp), and the same as RvePoint's with the flow.
TEST(RveFmu, StepAffineFlowReachesTheStrainSteps) {
  EXPECT_EQ(fmu()->model_description().variable("step_affine_flow").start_value(),
            sscm::rve_fmu::PointSettings{}.step_affine_flow ? 1.0 : 0.0);
  const auto step = [](bool flow) {
    Instance c(fmu(), flow ? "flow" : "walls");
    small(c);
    c.set_boolean("step_affine_flow", flow);
    c.set_real("step_max_inertial_number", 3e-4);
    c.set_integer("wall_ramp_steps", 0);
    c.setup_experiment(0.0);
    c.enter_initialization_mode();
    c.exit_initialization_mode();
    const double s0 = c.get_real("sigma_zz_MPa");
    c.set_real("eps_zz", 2e-4);
    EXPECT_EQ(c.do_step(0.0, 0.1), StepStatus::ok);
    return c.get_real("sigma_zz_MPa") - s0;
  };
  const double with_flow = step(true), walls_only = step(false);
  EXPECT_GT(with_flow, 1.02 * walls_only);
  sscm::rve_fmu::PointSettings s;
  s.size_factor = 0.3;
  s.sigma_v0_MPa = 10.0;
  s.sigma_h0_MPa = 6.0;
  s.use_cache = false;
  s.step_affine_flow = true;
  s.step_max_inertial_number = 3e-4;
  s.wall_ramp_steps = 0;
  sscm::rve_fmu::RvePoint p(s);
  ASSERT_TRUE(p.initialize()) << p.reason();
  const double s0 = sscm::rve_fmu::to_MPa(p.outputs().sigma_Pa[2]);
  sscm::rve_fmu::PointTargets t;
  t.eps[2] = 2e-4;
  ASSERT_TRUE(p.step(t)) << p.reason();
  EXPECT_EQ(with_flow, sscm::rve_fmu::to_MPa(p.outputs().sigma_Pa[2]) - s0);
}

TEST(RveFmu, RestoredStateRepeatsAStepBitwise) {
  Instance c = started("rollback");
  c.set_real("eps_zz", 3e-4);
  ASSERT_EQ(c.do_step(0.0, 1.0), StepStatus::ok);
  const auto s = c.get_state();
  c.set_real("eps_zz", 7e-4);
  ASSERT_EQ(c.do_step(1.0, 1.0), StepStatus::ok);
  const auto a = outputs(c);
  // Go elsewhere, then back.
  c.set_state(s);
  c.set_real("eps_zz", 1e-4);
  ASSERT_EQ(c.do_step(1.0, 1.0), StepStatus::ok);
  c.set_state(s);
  c.set_real("eps_zz", 7e-4);
  ASSERT_EQ(c.do_step(1.0, 1.0), StepStatus::ok);
  EXPECT_TRUE(bitwise(a, outputs(c)));
}

// The state crosses a process boundary: this process serializes it to a file and runs the
// test binary again with SSCM_RVE_FMU_CONTINUE=<file>, which instantiates (only), deserializes,
// steps and writes its outputs as raw doubles.
TEST(RveFmu, SerializedStateContinuesInAnotherProcess) {
  Instance c = started("writer");
  c.set_real("eps_zz", 3e-4);
  ASSERT_EQ(c.do_step(0.0, 1.0), StepStatus::ok);
  const auto bytes = c.serialize(c.get_state());
  const std::string dir = ::testing::TempDir();
  const std::string state_file = dir + "/sscm_rve_state.bin", out_file = dir + "/sscm_rve_outputs.bin";
  std::ofstream(state_file, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  c.set_real("eps_zz", 6e-4);
  ASSERT_EQ(c.do_step(1.0, 1.0), StepStatus::ok);
  const auto here = outputs(c);
  std::remove(out_file.c_str());
  const std::string cmd =
      "SSCM_RVE_FMU_CONTINUE=" + state_file + " SSCM_RVE_FMU_OUT=" + out_file + " " + SSCM_TEST_BINARY +
      " --gtest_also_run_disabled_tests --gtest_filter=RveFmu.DISABLED_ContinueFromFile > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out_file, std::ios::binary);
  std::vector<double> there(here.size());
  in.read(reinterpret_cast<char*>(there.data()), there.size() * sizeof(double));
  ASSERT_TRUE(in) << "no outputs from the second process";
  EXPECT_TRUE(bitwise(here, there)) << "sigma_zz " << here[2] << " vs " << there[2];
}

// The serialized state holds the point's state as a sealed blob: the same size after one and
// after ten steps (no curve records), and a flipped byte in it is refused when the state is set,
// with the FMU's log naming the damaged point state (the glue's own framing, before it, is not
// flipped here).
TEST(RveFmu, SerializedStateKeepsItsSizeAndAFlippedByteIsRefused) {
  Instance c = started("sealed");
  c.set_real("eps_zz", 1e-4);
  ASSERT_EQ(c.do_step(0.0, 1.0), StepStatus::ok);
  const auto one = c.serialize(c.get_state());
  for (int k = 2; k <= 10; ++k) {
    c.set_real("eps_zz", 1e-4 + 1e-7 * k);
    ASSERT_EQ(c.do_step(k - 1.0, 1.0), StepStatus::ok);
  }
  const auto ten = c.serialize(c.get_state());
  EXPECT_EQ(one.size(), ten.size());
  // The point's blob is the last part of the serialized state (model bytes after the values).
  for (std::size_t k : {ten.size() - 1, ten.size() - 9, ten.size() / 2, ten.size() - ten.size() / 4}) {
    auto bad = ten;
    bad[k] ^= std::byte{0x04};
    Instance d(fmu(), "damaged");
    try {
      auto s = d.deserialize(bad);
      d.set_state(s);
      ADD_FAILURE() << "byte " << k << " of " << bad.size() << " flipped and accepted";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("damaged (checksum mismatch)"), std::string::npos) << e.what();
    }
  }
}

TEST(RveFmu, DISABLED_ContinueFromFile) {
  const char* state_file = std::getenv("SSCM_RVE_FMU_CONTINUE");
  ASSERT_NE(state_file, nullptr)
      << "run only as the second process of SerializedStateContinuesInAnotherProcess";
  std::ifstream in(state_file, std::ios::binary);
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(raw.size());
  std::memcpy(bytes.data(), raw.data(), raw.size());
  Instance c(fmu(), "reader");  // only instantiated: no SetupExperiment / initialisation
  {
    auto s = c.deserialize(bytes);
    c.set_state(s);
  }
  c.set_real("eps_zz", 6e-4);
  ASSERT_EQ(c.do_step(1.0, 1.0), StepStatus::ok);
  const auto v = outputs(c);
  std::ofstream(std::getenv("SSCM_RVE_FMU_OUT"), std::ios::binary)
      .write(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
}

TEST(RveFmu, InterleavedInstancesEqualEachAlone) {
  std::vector<double> alone;
  {
    Instance a = started("alone");
    for (int k = 1; k <= 2; ++k) {
      a.set_real("eps_zz", 3e-4 * k);
      ASSERT_EQ(a.do_step(k - 1.0, 1.0), StepStatus::ok);
    }
    alone = outputs(a);
  }
  Instance b = started("b");
  Instance c = started("c");
  for (int k = 1; k <= 2; ++k) {
    b.set_real("eps_zz", 3e-4 * k);
    c.set_real("eps_zz", 3e-4 * k);
    ASSERT_EQ(b.do_step(k - 1.0, 1.0), StepStatus::ok);
    ASSERT_EQ(c.do_step(k - 1.0, 1.0), StepStatus::ok);
  }
  EXPECT_TRUE(bitwise(alone, outputs(b)));
  EXPECT_TRUE(bitwise(alone, outputs(c)));
}

TEST(RveFmu, BreakdownIsADiscardAndRollbackRecovers) {
  Instance c(fmu(), "breakdown");
  small(c);
  c.set_real("K_IC_MPa_sqrt_m", 0.3);              // weak grains
  c.set_real("breakdown_removed_fraction", 1e-6);  // the first removed grain is a breakdown
  c.setup_experiment(0.0);
  c.enter_initialization_mode();
  c.exit_initialization_mode();
  const auto s = c.get_state();
  c.set_real("eps_zz", 2e-2);
  const auto before = c.log_count();
  ASSERT_EQ(c.do_step(0.0, 1.0), StepStatus::discard);
  bool said_why = false;
  for (const auto& line : c.log_since(before)) said_why |= line.find("breakdown") != std::string::npos;
  EXPECT_TRUE(said_why);
  EXPECT_EQ(c.last_successful_time(), 0.0);
  EXPECT_TRUE(c.terminated());
  EXPECT_EQ(c.get_integer("status"), 2);  // breakdown (schema::PointStatus::breakdown), kept in stepFailed
  c.set_state(s);
  EXPECT_FALSE(c.terminated());
  EXPECT_EQ(c.get_integer("status"), 0);  // restored with the state
  c.set_real("eps_zz", 1e-4);
  EXPECT_EQ(c.do_step(0.0, 1.0), StepStatus::ok);
}

TEST(RveFmu, BadParameterFailsInitialisationNamingIt) {
  Instance c(fmu(), "bad");
  small(c);
  c.set_real("d_min_um", 400.0);  // above d_max_um = 300
  c.setup_experiment(0.0);
  c.enter_initialization_mode();
  try {
    c.exit_initialization_mode();
    FAIL() << "d_min_um > d_max_um accepted";
  } catch (const sscm::importer::FmuError& e) {
    EXPECT_NE(std::string(e.what()).find("d_m"), std::string::npos) << e.what();
  }
}

// The FMU's parameters are the point's settings table (point_fields.hpp): one variable per entry,
// value reference 1 + its index, start the default, min and max the range (Real and Integer).
TEST(RveFmu, ParametersAreThePointTable) {
  const auto& md = fmu()->model_description();
  for (std::size_t i = 0; i < std::size(sscm::rve_fmu::kPointFields); ++i) {
    const auto& f = sscm::rve_fmu::kPointFields[i].field;
    SCOPED_TRACE(f.parameter->name);
    const auto* v = md.find(f.parameter->name);
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(v->value_reference, i + 1);
    ASSERT_TRUE(v->start_value());
    EXPECT_EQ(*v->start_value(), f.parameter->default_value);
    if (f.type() == dem::ValueType::boolean) continue;
    ASSERT_TRUE(v->min && v->max);
    // A derived default's sentinel (point_fields.hpp) is the start value: the declared min holds it.
    const double derived = sscm::rve_fmu::kPointFields[i].derived;
    EXPECT_EQ(*v->min,
              std::isnan(derived) ? f.parameter->range.lo : std::min(f.parameter->range.lo, derived));
    EXPECT_GE(*v->start_value(), *v->min);
    // fmi2Integer is 32 bits: a count whose range reaches past it ends at its largest value.
    const bool integer = f.type() == dem::ValueType::integer;
    EXPECT_EQ(*v->max, integer ? std::min(2147483647.0, f.parameter->range.hi) : f.parameter->range.hi);
  }
}

}  // namespace
