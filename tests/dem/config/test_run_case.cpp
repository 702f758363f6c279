// Tests of the run case-file layer (dem/config/run_case.hpp): every case of cases/lab loads, the
// Table 1 units of Mehranpour et al. (2021) and the MPa of the protocols reach RunCase in SI,
// `correlated = true` takes the Fig. 9 correlations (section 4.2) and honours overrides, and every
// bad input is a one-line CaseError naming the key and the value given.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "dem/common/parameter.hpp"
#include "dem/config/run_case.hpp"
#include "dem/contact/correlations.hpp"
#include "dem/contact/sscm.hpp"
#include "dem/io/case_error.hpp"

#ifndef SSCM_SOURCE_DIR
#error "SSCM_SOURCE_DIR (the repository root) must be defined by the build"
#endif

namespace {

using dem::config::CaseError;
using dem::rve::default_auto_rate_stress_floor;
using dem::rve::Protocol;
using dem::rve::ProtocolType;
using dem::rve::RunCase;

const std::filesystem::path kLab = std::filesystem::path(SSCM_SOURCE_DIR) / "cases" / "lab";
constexpr std::string_view kFile = "cases/lab/test/run.toml";

// A valid case: phi215's sample and Table 1 row inline, a monotonic triaxial test.
constexpr std::string_view kValid = R"(
[sample]
porosity = 0.215
d_min_um = 110.0
d_max_um = 300.0
box_mm = [2.5, 2.5, 6.25]

[material]
E_g_GPa = 90.0
R_r = 0.16
C_el = 7.0
delta_c_um = 0.55
k_r = 2.5
gamma = 0.06
T_c_um = 5.2
K_IC_MPa_sqrt_m = 1.0
kappa = 0.11
mu = 0.30

[protocol]
type = "triaxial"
confining_MPa = 20.0
)";

// kValid with `from` replaced by `to`.
std::string replaced(std::string_view from, std::string_view to, std::string text = std::string(kValid)) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' not in the case";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

// kValid with its [protocol] table replaced by `protocol`.
std::string with_protocol(std::string_view protocol) {
  std::string text(kValid);
  text.erase(text.find("[protocol]"));
  return text + std::string(protocol);
}

RunCase parse(const std::string& text) {
  return dem::config::parse_run_case_text(text, std::filesystem::path(kFile));
}

CaseError rejection(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const CaseError& error) {
    return error;
  }
  ADD_FAILURE() << "no CaseError for:\n" << text;
  return CaseError("", "", "");
}

// One line, "<file>: <key>: ...", with the value given somewhere in the message.
void expect_one_line_naming(const CaseError& error, std::string_view key, std::string_view value_text) {
  const std::string what = error.what();
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  EXPECT_EQ(error.file(), kFile);
  EXPECT_EQ(error.key(), key) << what;
  EXPECT_EQ(what.rfind(std::string(kFile) + ": " + std::string(key) + ": ", 0), 0U) << what;
  EXPECT_NE(what.find(value_text), std::string::npos) << what << "\n  should contain: " << value_text;
}

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Restores the working directory at the end of a test that changes it.
class WorkingDirectory {
 public:
  explicit WorkingDirectory(const std::filesystem::path& path) : previous_(std::filesystem::current_path()) {
    std::filesystem::current_path(path);
  }
  ~WorkingDirectory() { std::filesystem::current_path(previous_); }
  WorkingDirectory(const WorkingDirectory&) = delete;
  WorkingDirectory& operator=(const WorkingDirectory&) = delete;

 private:
  std::filesystem::path previous_;
};

// Conversions are one multiplication by a power of ten, so results agree with the SI literals
// to rounding: EXPECT_DOUBLE_EQ's 4 ulp is the right tolerance throughout.

// --- The case files ---

TEST(RunCaseFiles, EveryLabCaseLoads) {
  std::vector<std::filesystem::path> cases;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kLab)) {
    const auto& path = entry.path();
    if (entry.is_regular_file() && path.extension() == ".toml" && path.filename() != "sample.toml")
      cases.push_back(path);
  }
  // 6 per calibrated sample, the size-effect case, the seven of the porosity sweep.
  EXPECT_GE(cases.size(), 3U * 6U + 1U + 7U);
  for (const auto& path : cases) {
    SCOPED_TRACE(path.string());
    try {
      const RunCase run = dem::config::load_run_case(path);
      EXPECT_EQ(run.name, path.stem().string());
      EXPECT_EQ(run.file, path);
      EXPECT_EQ(run.text, file_text(path));
    } catch (const CaseError& error) {
      ADD_FAILURE() << error.what();
    }
  }
}

TEST(RunCaseFiles, UnitsOfTable1AndProtocol) {
  const RunCase run = dem::config::load_run_case(kLab / "phi215" / "uniaxial_depletion.toml");
  EXPECT_EQ(run.name, "uniaxial_depletion");
  EXPECT_EQ(run.sample.name, "phi215");
  EXPECT_DOUBLE_EQ(run.sample.porosity, 0.215);
  EXPECT_DOUBLE_EQ(run.sample.d_min_m, 110e-6);
  EXPECT_FALSE(run.correlated_material);
  const dem::SscmParams& p = run.particle_law;
  EXPECT_DOUBLE_EQ(p.E_g, 90e9);
  EXPECT_DOUBLE_EQ(p.R_r, 0.16);
  EXPECT_DOUBLE_EQ(p.C_el, 0.007);  // Table 1's 7 is x 1e-3 m
  EXPECT_DOUBLE_EQ(p.delta_c, 0.55e-6);
  EXPECT_DOUBLE_EQ(p.k_r, 2.5);
  EXPECT_DOUBLE_EQ(p.gamma, 0.06);
  EXPECT_DOUBLE_EQ(p.T_c, 5.2e-6);
  EXPECT_DOUBLE_EQ(p.K_IC, 1e6);  // 1 MPa sqrt(m)
  EXPECT_DOUBLE_EQ(p.kappa, 0.11);
  EXPECT_DOUBLE_EQ(p.mu, 0.30);
  EXPECT_DOUBLE_EQ(p.clay_reference_stress, 1e6);
  // Walls: the particle law's elastic part, no friction (no [walls]), no clay, no failure.
  EXPECT_DOUBLE_EQ(run.wall_law.E_g, 90e9);
  EXPECT_DOUBLE_EQ(run.wall_law.C_el, 0.007);
  EXPECT_EQ(run.wall_law.mu, 0.0);
  EXPECT_EQ(run.wall_law.T_c, 0.0);
  EXPECT_TRUE(std::isinf(run.wall_law.K_IC));

  const dem::rve::Protocol& protocol = run.protocol;
  EXPECT_EQ(protocol.type, ProtocolType::uniaxial_depletion);
  EXPECT_DOUBLE_EQ(protocol.initial_axial, 3.5e7);
  EXPECT_DOUBLE_EQ(protocol.initial_lateral, 2.2e7);
  EXPECT_DOUBLE_EQ(protocol.final_axial, 6.7e7);
  EXPECT_DOUBLE_EQ(protocol.increment, 1e6);
}

TEST(RunCaseFiles, ElasticCaseHasNoClayAndNoFailure) {
  const RunCase run = dem::config::load_run_case(kLab / "phi134" / "elastic.toml");
  EXPECT_EQ(run.particle_law.T_c, 0.0);
  EXPECT_TRUE(std::isinf(run.particle_law.K_IC));
  EXPECT_GT(run.particle_law.K_IC, 0.0);
  EXPECT_DOUBLE_EQ(run.particle_law.C_el, 0.018);
  EXPECT_EQ(run.protocol.type, ProtocolType::hydrostatic_cycles);
  EXPECT_DOUBLE_EQ(run.protocol.start, 5e6);
  EXPECT_DOUBLE_EQ(run.protocol.unload_to, 5e6);
  ASSERT_EQ(run.protocol.peaks.size(), 4U);
  EXPECT_DOUBLE_EQ(run.protocol.peaks[0], 10e6);
  EXPECT_DOUBLE_EQ(run.protocol.peaks[3], 40e6);
}

TEST(RunCaseFiles, CyclicTriaxialAndSizeEffect) {
  const RunCase cyclic = dem::config::load_run_case(kLab / "phi264" / "triaxial_pc40_cyclic.toml");
  EXPECT_EQ(cyclic.protocol.type, ProtocolType::triaxial);
  EXPECT_DOUBLE_EQ(cyclic.protocol.confining, 40e6);
  EXPECT_TRUE(cyclic.protocol.cyclic);
  EXPECT_DOUBLE_EQ(cyclic.protocol.cycle_increment, 10e6);
  EXPECT_EQ(cyclic.protocol.stop, dem::rve::Protocol::Stop::past_peak);

  const RunCase large = dem::config::load_run_case(kLab / "phi264" / "size_1p5.toml");
  const RunCase small = dem::config::load_run_case(kLab / "phi264" / "triaxial_pc20.toml");
  EXPECT_DOUBLE_EQ(large.sample.porosity, small.sample.porosity);
  EXPECT_DOUBLE_EQ(large.sample.d_max_m, small.sample.d_max_m);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(large.sample.box_m[i], 1.5 * small.sample.box_m[i]);
  EXPECT_NE(large.sample.name, small.sample.name);  // distinct packings
  EXPECT_DOUBLE_EQ(large.protocol.confining, small.protocol.confining);
}

// The seven sweep cases take their sizes from grain_size_group and parameters from the
// correlations at their porosity; the values written into the files must be the function's.
TEST(RunCaseFiles, UniaxialSweepFollowsCorrelations) {
  for (const char* name : {"phi10", "phi13", "phi16", "phi20", "phi235", "phi265", "phi30"}) {
    SCOPED_TRACE(name);
    const RunCase run = dem::config::load_run_case(kLab / "uniaxial_sweep" / (std::string(name) + ".toml"));
    EXPECT_EQ(run.sample.name, name);
    EXPECT_TRUE(run.correlated_material);
    const auto group = dem::contact::grain_size_group(run.sample.porosity);
    EXPECT_DOUBLE_EQ(run.sample.d_min_m, group.d_min_um * 1e-6);
    EXPECT_DOUBLE_EQ(run.sample.d_max_m, group.d_max_um * 1e-6);
    const auto paper = dem::contact::correlated_params(run.sample.porosity);
    EXPECT_DOUBLE_EQ(run.particle_law.C_el, paper.C_el_table * 1e-3);
    EXPECT_DOUBLE_EQ(run.particle_law.T_c, paper.T_c_um * 1e-6);
    EXPECT_DOUBLE_EQ(run.particle_law.mu, paper.mu);
    EXPECT_EQ(run.protocol.type, ProtocolType::uniaxial_depletion);
    EXPECT_DOUBLE_EQ(run.protocol.final_axial, 67e6);
  }
}

// The sample file is found beside the case file whatever the working directory.
TEST(RunCaseFiles, SampleFileFromAnyWorkingDirectory) {
  {
    const WorkingDirectory cwd(std::filesystem::temp_directory_path());
    EXPECT_EQ(dem::config::load_run_case(kLab / "phi215" / "cycles.toml").sample.name, "phi215");
  }
  {
    const WorkingDirectory cwd(kLab / "phi215");
    EXPECT_EQ(dem::config::load_run_case("cycles.toml").sample.name, "phi215");
  }
  {
    const WorkingDirectory cwd(kLab);
    const RunCase run = dem::config::load_run_case("phi134/cycles.toml");
    EXPECT_EQ(run.sample.name, "phi134");
    EXPECT_DOUBLE_EQ(run.sample.porosity, 0.134);
  }
}

// --- Valid inputs ---

TEST(RunCaseParse, DefaultsAndInlineSampleName) {
  const RunCase run = parse(std::string(kValid));
  EXPECT_EQ(run.name, "run");
  EXPECT_EQ(run.sample.name, "run");  // an inline sample is named after the case
  const dem::rve::Numerics defaults;
  EXPECT_EQ(run.numerics.time_step_safety, defaults.time_step_safety);
  EXPECT_FALSE(run.numerics.time_step.has_value());
  EXPECT_EQ(run.numerics.threads, defaults.threads);
  EXPECT_EQ(run.numerics.max_steps_per_stage, defaults.max_steps_per_stage);
  EXPECT_EQ(run.protocol.stop, dem::rve::Protocol::Stop::past_peak);
  EXPECT_DOUBLE_EQ(run.protocol.confining, 20e6);
  EXPECT_EQ(run.protocol.max_axial_strain, dem::rve::Protocol{}.max_axial_strain);
  EXPECT_FALSE(run.protocol.cyclic);
}

// The loading-rate default follows the protocol (the study: strength needs a slower load than
// compaction); a value in [numerics] always wins.
TEST(RunCaseParse, MaxInertialNumberDefaultFollowsTheProtocol) {
  const RunCase triaxial = parse(std::string(kValid));
  ASSERT_EQ(triaxial.protocol.type, dem::rve::ProtocolType::triaxial);
  EXPECT_DOUBLE_EQ(triaxial.numerics.max_inertial_number, 1e-4);
  const RunCase given = parse(replaced("[protocol]", "[numerics]\nmax_inertial_number = 5e-4\n[protocol]"));
  EXPECT_DOUBLE_EQ(given.numerics.max_inertial_number, 5e-4);
  const RunCase other_key = parse(replaced("[protocol]", "[numerics]\nthreads = 2\n[protocol]"));
  EXPECT_DOUBLE_EQ(other_key.numerics.max_inertial_number, 1e-4);
  for (const char* c : {"uniaxial_depletion.toml", "cycles.toml", "elastic.toml"}) {
    const RunCase run = dem::config::load_run_case(kLab / "phi215" / c);
    EXPECT_DOUBLE_EQ(run.numerics.max_inertial_number, 3e-4) << c;
    EXPECT_DOUBLE_EQ(run.numerics.max_inertial_number, dem::rve::Numerics{}.max_inertial_number) << c;
  }
  EXPECT_DOUBLE_EQ(
      dem::config::load_run_case(kLab / "phi215" / "triaxial_pc40_cyclic.toml").numerics.max_inertial_number,
      1e-4);
}

// The removed-grain limit and the quasi-static removal variant are case keys; the
// monotonic 40 MPa cases are monotonic triaxial tests at 40 MPa.
TEST(RunCaseParse, BreakdownLimitAndRemovalHold) {
  const RunCase defaults = parse(std::string(kValid));
  EXPECT_FALSE(defaults.numerics.hold_after_removal);
  EXPECT_DOUBLE_EQ(defaults.numerics.breakdown_removed_fraction, 0.05);
  const RunCase held = parse(replaced(
      "[protocol]", "[numerics]\nhold_after_removal = true\nbreakdown_removed_fraction = 0.2\n[protocol]"));
  EXPECT_TRUE(held.numerics.hold_after_removal);
  EXPECT_DOUBLE_EQ(held.numerics.breakdown_removed_fraction, 0.2);
  for (const char* sample : {"phi134", "phi215", "phi264"}) {
    const RunCase pc40 = dem::config::load_run_case(kLab / sample / "triaxial_pc40.toml");
    EXPECT_EQ(pc40.protocol.type, dem::rve::ProtocolType::triaxial) << sample;
    EXPECT_DOUBLE_EQ(pc40.protocol.confining, 40e6) << sample;
    EXPECT_FALSE(pc40.protocol.cyclic) << sample;
  }
  const RunCase strength = dem::config::load_run_case(kLab / "strength" / "pc40_hold.toml");
  EXPECT_TRUE(strength.numerics.hold_after_removal);
  EXPECT_EQ(strength.sample.name, "phi215");
}

// The wall ramp of strain-controlled stages is a case key, off by default, and a
// negative count is refused naming the key.
TEST(RunCaseParse, WallRampSteps) {
  EXPECT_EQ(parse(std::string(kValid)).numerics.wall_ramp_steps, 0);
  EXPECT_EQ(
      parse(replaced("[protocol]", "[numerics]\nwall_ramp_steps = 200\n[protocol]")).numerics.wall_ramp_steps,
      200);
  expect_one_line_naming(rejection(replaced("[protocol]", "[numerics]\nwall_ramp_steps = -5\n[protocol]")),
                         "numerics.wall_ramp_steps", "-5");
}

// Per-grain mass scaling: 1.3 by default, within [1, 4].
TEST(RunCaseParse, MassScalingMax) {
  EXPECT_EQ(parse(std::string(kValid)).numerics.mass_scaling_max, 1.3);
  EXPECT_EQ(
      parse(replaced("[protocol]", "[numerics]\nmass_scaling_max = 1\n[protocol]")).numerics.mass_scaling_max,
      1.0);
  expect_one_line_naming(rejection(replaced("[protocol]", "[numerics]\nmass_scaling_max = 5\n[protocol]")),
                         "numerics.mass_scaling_max", "5");
  expect_one_line_naming(rejection(replaced("[protocol]", "[numerics]\nmass_scaling_max = 0.9\n[protocol]")),
                         "numerics.mass_scaling_max", "0.9");
}

// The wall-speed rule's stress floor: 0.5 MPa by default, in Pa inside; a floor of zero would give
// an unloaded sample no speed at all, and is refused.
TEST(RunCaseParse, AutoRateStressFloor) {
  // The default follows the protocol: half the mean stress of its first measured state, at most
  // 10 MPa; 0.5 MPa for targets (rve::default_auto_rate_stress_floor).
  Protocol p;
  p.type = ProtocolType::hydrostatic_cycles;
  p.start = 5e6;
  EXPECT_DOUBLE_EQ(default_auto_rate_stress_floor(p), 2.5e6);
  p.type = ProtocolType::triaxial;
  p.confining = 40e6;
  EXPECT_DOUBLE_EQ(default_auto_rate_stress_floor(p), 10e6);
  p.confining = 10e6;
  EXPECT_DOUBLE_EQ(default_auto_rate_stress_floor(p), 5e6);
  p.type = ProtocolType::uniaxial_depletion;
  EXPECT_DOUBLE_EQ(default_auto_rate_stress_floor(p), 10e6);  // (35 + 2 x 22) / 3 / 2 = 13.2 MPa, capped
  // With the affine flow: the whole in-situ mean stress, uncapped.
  EXPECT_DOUBLE_EQ(default_auto_rate_stress_floor(p, true), (35e6 + 2.0 * 22e6) / 3.0);
  p.type = ProtocolType::targets;
  EXPECT_DOUBLE_EQ(default_auto_rate_stress_floor(p), 0.5e6);
  const RunCase parsed = parse(std::string(kValid));
  EXPECT_DOUBLE_EQ(parsed.numerics.auto_rate_stress_floor,
                   default_auto_rate_stress_floor(parsed.protocol, parsed.numerics.affine_flow));
  EXPECT_DOUBLE_EQ(parse(replaced("[protocol]", "[numerics]\nauto_rate_stress_floor_MPa = 10\n[protocol]"))
                       .numerics.auto_rate_stress_floor,
                   10e6);
  expect_one_line_naming(
      rejection(replaced("[protocol]", "[numerics]\nauto_rate_stress_floor_MPa = 0\n[protocol]")),
      "numerics.auto_rate_stress_floor_MPa", "must be in (0, 1000)");
}

// The affine flow: on by default for uniaxial depletion only, a case key either way;
// turning it off there brings the floor back to half the in-situ mean stress, capped at 10 MPa.
TEST(RunCaseParse, AffineFlowFollowsTheProtocol) {
  EXPECT_TRUE(dem::rve::default_affine_flow(ProtocolType::uniaxial_depletion));
  for (ProtocolType t : {ProtocolType::triaxial, ProtocolType::hydrostatic_cycles, ProtocolType::targets})
    EXPECT_FALSE(dem::rve::default_affine_flow(t));
  EXPECT_FALSE(dem::rve::Numerics{}.affine_flow);
  const RunCase triaxial = parse(std::string(kValid));
  EXPECT_FALSE(triaxial.numerics.affine_flow);
  EXPECT_TRUE(
      parse(replaced("[protocol]", "[numerics]\naffine_flow = true\n[protocol]")).numerics.affine_flow);
  const std::string depletion =
      "[protocol]\ntype = \"uniaxial_depletion\"\ninitial_axial_MPa = 35.0\n"
      "initial_lateral_MPa = 22.0\nfinal_axial_MPa = 67.0\nincrement_MPa = 1.0\n";
  const auto with_protocol = [&](const std::string& numerics) {
    std::string text(kValid);
    text = text.substr(0, text.find("[protocol]")) + numerics + depletion;
    return parse(text);
  };
  const RunCase on = with_protocol("");
  EXPECT_TRUE(on.numerics.affine_flow);
  EXPECT_DOUBLE_EQ(on.numerics.auto_rate_stress_floor, (35e6 + 2.0 * 22e6) / 3.0);
  const RunCase off = with_protocol("[numerics]\naffine_flow = false\n");
  EXPECT_FALSE(off.numerics.affine_flow);
  EXPECT_DOUBLE_EQ(off.numerics.auto_rate_stress_floor, 10e6);
  expect_one_line_naming(rejection(replaced("[protocol]", "[numerics]\naffine_flow = 1\n[protocol]")),
                         "numerics.affine_flow", "must be true or false");
}

TEST(RunCaseParse, NumericsWallsAndClayReference) {
  const RunCase run = parse(replaced("[protocol]", R"([walls]
friction = 0.2
[numerics]
time_step_s = 1e-8
threads = 4
output_every_steps = 100
local_damping = 0.5
[protocol])"));
  EXPECT_DOUBLE_EQ(run.wall_law.mu, 0.2);
  EXPECT_DOUBLE_EQ(run.particle_law.mu, 0.30);
  ASSERT_TRUE(run.numerics.time_step.has_value());
  EXPECT_DOUBLE_EQ(*run.numerics.time_step, 1e-8);
  EXPECT_EQ(run.numerics.threads, 4);
  EXPECT_EQ(run.numerics.output_every, 100);
  EXPECT_DOUBLE_EQ(run.numerics.local_damping, 0.5);

  const RunCase clay = parse(replaced("mu = 0.30", "mu = 0.30\nclay_reference_stress_MPa = 2.0"));
  EXPECT_DOUBLE_EQ(clay.particle_law.clay_reference_stress, 2e6);
}

TEST(RunCaseParse, CorrelatedWithOverride) {
  const std::string text = replaced(
      "E_g_GPa = 90.0\nR_r = 0.16\nC_el = 7.0\ndelta_c_um = 0.55\nk_r = 2.5\ngamma = 0.06\n"
      "T_c_um = 5.2\nK_IC_MPa_sqrt_m = 1.0\nkappa = 0.11\nmu = 0.30\n",
      "correlated = true\n");
  const RunCase run = parse(text);
  EXPECT_TRUE(run.correlated_material);
  const auto paper = dem::contact::correlated_params(0.215);
  const dem::SscmParams expected = dem::SscmParams::from_paper_units(paper);
  EXPECT_DOUBLE_EQ(run.particle_law.E_g, expected.E_g);
  EXPECT_DOUBLE_EQ(run.particle_law.R_r, expected.R_r);
  EXPECT_DOUBLE_EQ(run.particle_law.C_el, expected.C_el);
  EXPECT_DOUBLE_EQ(run.particle_law.delta_c, expected.delta_c);
  EXPECT_DOUBLE_EQ(run.particle_law.T_c, expected.T_c);
  EXPECT_DOUBLE_EQ(run.particle_law.K_IC, expected.K_IC);
  EXPECT_DOUBLE_EQ(run.particle_law.kappa, expected.kappa);
  EXPECT_DOUBLE_EQ(run.particle_law.mu, expected.mu);

  // One key alongside overrides that value only: the clay film off.
  const RunCase clay_off = parse(replaced("correlated = true", "correlated = true\nT_c_um = 0", text));
  EXPECT_EQ(clay_off.particle_law.T_c, 0.0);
  EXPECT_DOUBLE_EQ(clay_off.particle_law.C_el, expected.C_el);
  EXPECT_DOUBLE_EQ(clay_off.particle_law.kappa, expected.kappa);
}

TEST(RunCaseParse, ProtocolTypes) {
  const RunCase hydro = parse(with_protocol(R"([protocol]
type = "hydrostatic_cycles"
start_MPa = 5
peaks_MPa = [10, 15.5]
)"));
  EXPECT_EQ(hydro.protocol.type, ProtocolType::hydrostatic_cycles);
  ASSERT_EQ(hydro.protocol.peaks.size(), 2U);
  EXPECT_DOUBLE_EQ(hydro.protocol.peaks[1], 15.5e6);
  EXPECT_DOUBLE_EQ(hydro.protocol.unload_to, 5e6);  // default: the start stress

  const RunCase stress_stop = parse(with_protocol(R"([protocol]
type = "triaxial"
confining_MPa = 40
stop = "stress"
stop_differential_MPa = 55
)"));
  EXPECT_EQ(stress_stop.protocol.stop, dem::rve::Protocol::Stop::stress);
  EXPECT_DOUBLE_EQ(stress_stop.protocol.stop_differential, 55e6);

  const RunCase targets = parse(with_protocol(R"([protocol]
type = "targets"
[[protocol.stage]]
x = {stress_MPa = 10}
y = {stress_MPa = 10}
z = {stress_MPa = 10}
[[protocol.stage]]
x = {fixed = true}
y = {fixed = true}
z = {strain = 0.01}
)"));
  EXPECT_EQ(targets.protocol.type, ProtocolType::targets);
  ASSERT_EQ(targets.protocol.stages.size(), 2U);
  using Kind = dem::rve::AxisTarget::Kind;
  EXPECT_EQ(targets.protocol.stages[0].axis[1].kind, Kind::stress);
  EXPECT_DOUBLE_EQ(targets.protocol.stages[0].axis[1].value, 10e6);
  EXPECT_EQ(targets.protocol.stages[1].axis[0].kind, Kind::fixed);
  EXPECT_EQ(targets.protocol.stages[1].axis[2].kind, Kind::strain);
  EXPECT_DOUBLE_EQ(targets.protocol.stages[1].axis[2].value, 0.01);
}

// --- Rejections: one line naming the key and the value ---

TEST(RunCaseReject, BothSampleFileAndTable) {
  const CaseError error = rejection("sample = \"sample.toml\"\n" + std::string(kValid));
  expect_one_line_naming(error, "sample", "\"sample.toml\"");
}

TEST(RunCaseReject, NeitherSampleFileNorTable) {
  std::string text(kValid);
  text.erase(0, text.find("[material]"));
  expect_one_line_naming(rejection(text), "sample", "[sample]");
}

TEST(RunCaseReject, MissingSampleFile) {
  std::string text(kValid);
  text.replace(0, text.find("[material]"), "sample = \"no_such_sample.toml\"\n");
  expect_one_line_naming(rejection(text), "sample", "no_such_sample.toml");
}

TEST(RunCaseReject, MissingMaterialKey) {
  expect_one_line_naming(rejection(replaced("kappa = 0.11\n", "")), "material.kappa", "missing required key");
}

TEST(RunCaseReject, NegativeClayThickness) {
  expect_one_line_naming(rejection(replaced("T_c_um = 5.2", "T_c_um = -1.5")), "material.T_c_um", "-1.5");
}

TEST(RunCaseReject, MaterialUnitTypo) {
  expect_one_line_naming(rejection(replaced("E_g_GPa = 90.0", "E_g_MPa = 90000.0")), "material.E_g_MPa",
                         "did you mean E_g_GPa?");
}

TEST(RunCaseReject, UnknownProtocolType) {
  expect_one_line_naming(rejection(replaced("type = \"triaxial\"", "type = \"triaxal\"")), "protocol.type",
                         "\"triaxal\"");
}

TEST(RunCaseReject, PeaksNotIncreasing) {
  const CaseError error = rejection(with_protocol(R"([protocol]
type = "hydrostatic_cycles"
peaks_MPa = [10, 20, 15]
)"));
  expect_one_line_naming(error, "protocol.peaks_MPa", "[10, 20, 15]");
  EXPECT_NE(std::string(error.what()).find("increasing"), std::string::npos) << error.what();
}

TEST(RunCaseReject, KeyOfAnotherProtocolType) {
  expect_one_line_naming(
      rejection(replaced("confining_MPa = 20.0", "confining_MPa = 20.0\npeaks_MPa = [10, 20]")),
      "protocol.peaks_MPa", "not a key of protocol type triaxial");
}

TEST(RunCaseReject, StressStopWithoutDifferential) {
  expect_one_line_naming(
      rejection(replaced("confining_MPa = 20.0", "confining_MPa = 20.0\nstop = \"stress\"")),
      "protocol.stop_differential_MPa", "stop = \"stress\"");
}

TEST(RunCaseReject, BadStageValue) {
  const CaseError error = rejection(with_protocol(R"([protocol]
type = "targets"
[[protocol.stage]]
x = {stress_MPa = "x"}
y = {fixed = true}
z = {fixed = true}
)"));
  expect_one_line_naming(error, "protocol.stage[0].x.stress_MPa", "\"x\"");
}

TEST(RunCaseReject, StageAxisWithTwoForms) {
  const CaseError error = rejection(with_protocol(R"([protocol]
type = "targets"
[[protocol.stage]]
x = {fixed = true}
y = {fixed = true}
z = {stress_MPa = 10, strain = 0.01}
)"));
  expect_one_line_naming(error, "protocol.stage[0].z", "stress_MPa and strain");
}

TEST(RunCaseReject, ZeroThreads) {
  expect_one_line_naming(rejection(replaced("[protocol]", "[numerics]\nthreads = 0\n[protocol]")),
                         "numerics.threads", "got 0");
}

TEST(RunCaseReject, CorrelatedPorosityOutOfRange) {
  const std::string text = replaced(
      "E_g_GPa = 90.0\nR_r = 0.16\nC_el = 7.0\ndelta_c_um = 0.55\nk_r = 2.5\ngamma = 0.06\n"
      "T_c_um = 5.2\nK_IC_MPa_sqrt_m = 1.0\nkappa = 0.11\nmu = 0.30\n",
      "correlated = true\n");
  expect_one_line_naming(rejection(replaced("porosity = 0.215", "porosity = 0.35", text)),
                         "material.correlated", "0.35");
}

TEST(RunCaseReject, UnknownTable) {
  expect_one_line_naming(rejection(replaced("[protocol]", "[numeric]\nthreads = 2\n[protocol]")), "numeric",
                         "unknown table");
}

TEST(RunCaseReject, CycleKeysWithoutCyclic) {
  expect_one_line_naming(
      rejection(replaced("confining_MPa = 20.0", "confining_MPa = 20.0\ncycle_increment_MPa = 5")),
      "protocol.cycle_increment_MPa", "cyclic = false");
}

// A step size sets how many stages a protocol plans, and so (with max_steps_per_stage, the most
// steps a stage may take) how long the run can be: a uniaxial depletion's increment_MPa, a cyclic
// triaxial test's cycle_increment_MPa (two stages a cycle up to stop_differential_MPa, or up to the
// 1 GPa ceiling of a peak) and max_steps_per_stage over all stages are refused, with the estimate,
// beyond dem::rve::kMaxPlannedStages stages or kMaxPlannedSteps steps; just inside, accepted.
TEST(RunCaseReject, StepSizesThatPlanAnEndlessRun) {
  const auto depletion = [](double increment_MPa) {
    return with_protocol(
        fmt::format("[protocol]\ntype = \"uniaxial_depletion\"\ninitial_axial_MPa = 35.0\n"
                    "initial_lateral_MPa = 22.0\nfinal_axial_MPa = 67.0\nincrement_MPa = {}\n",
                    dem::format_number(increment_MPa)));
  };
  expect_one_line_naming(rejection(depletion(1e-9)), "protocol.increment_MPa",
                         "1e-9 MPa from initial_axial_MPa = 35 to final_axial_MPa = 67 plans 3200000000");
  expect_one_line_naming(rejection(depletion(1e-9)), "protocol.increment_MPa", "stages, more than 10000");
  // (67 - 35) / 10001 MPa: 1 + 10001 stages; (67 - 35) / 9998 MPa: 1 + 9998 stages.
  expect_one_line_naming(rejection(depletion(32.0 / 10001)), "protocol.increment_MPa", "plans 10002 stages");
  EXPECT_EQ(dem::rve::planned_stages(parse(depletion(32.0 / 9998)).protocol), 9999.0);

  const auto cyclic = [](std::string_view keys) {
    return with_protocol("[protocol]\ntype = \"triaxial\"\nconfining_MPa = 20.0\ncyclic = true\n" +
                         std::string(keys));
  };
  // Past the peak: cycles up to 1000 MPa, two stages each: 1 + 2 x 1e12 stages.
  expect_one_line_naming(rejection(cyclic("cycle_increment_MPa = 1e-9\ncycle_unload_to_MPa = 0\n")),
                         "protocol.cycle_increment_MPa", "MPa plans 200000000000");
  expect_one_line_naming(rejection(cyclic("cycle_increment_MPa = 1e-9\ncycle_unload_to_MPa = 0\n")),
                         "protocol.cycle_increment_MPa", "up to q = 1000 MPa, above any sandstone's peak");
  // stop = "stress" at 100 MPa: 0.01 MPa is 1 + 2 x 10000 stages, 0.1 MPa 1 + 2 x 1000.
  const std::string stop = "stop = \"stress\"\nstop_differential_MPa = 100.0\ncycle_unload_to_MPa = 0\n";
  expect_one_line_naming(rejection(cyclic(stop + "cycle_increment_MPa = 0.01\n")),
                         "protocol.cycle_increment_MPa",
                         "plans 20001 stages (a loading and an unloading every 0.01 MPa up to q = 100 MPa, "
                         "stop_differential_MPa), more than 10000");
  EXPECT_EQ(dem::rve::planned_stages(parse(cyclic(stop + "cycle_increment_MPa = 0.1\n")).protocol), 2001.0);
  // The lab's 10 MPa cycles past the peak: 201 stages.
  EXPECT_EQ(dem::rve::planned_stages(parse(cyclic("")).protocol), 201.0);

  // max_steps_per_stage: the monotonic triaxial test's 2 stages at 6e10 steps each are 1.2e11.
  expect_one_line_naming(
      rejection(replaced("[protocol]", "[numerics]\nmax_steps_per_stage = 60000000000\n[protocol]")),
      "numerics.max_steps_per_stage",
      "60000000000 steps a stage for the protocol's 2 stages plan up to 120000000000 time steps, more than "
      "100000000000; give at most 50000000000");
  EXPECT_EQ(parse(replaced("[protocol]", "[numerics]\nmax_steps_per_stage = 50000000000\n[protocol]"))
                .numerics.max_steps_per_stage,
            50000000000);
  // The largest 64-bit integer would wrap on its way through a double: refused by the key's range.
  expect_one_line_naming(
      rejection(replaced("[protocol]", "[numerics]\nmax_steps_per_stage = 9223372036854775807\n[protocol]")),
      "numerics.max_steps_per_stage", "must be in [1, 1000000000000]");
}

TEST(RunCaseReject, TomlSyntaxError) {
  const CaseError error = rejection(replaced("mu = 0.30", "mu = = 0.30"));
  EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos);
  EXPECT_EQ(error.file(), kFile);
  EXPECT_NE(std::string(error.what()).find("line "), std::string::npos) << error.what();
}

// The shear form, the history retention distance and clay at the walls.
// Defaults (cases/lab/README.md, "Interpretation choices"): incremental shear, the film kept within T_c
// of an opening, no film at the walls; history_retention_um = 0 is the reset on opening.
TEST(RunCaseFidelity, ShearRetentionAndWallClayKeys) {
  const RunCase plain = parse(std::string(kValid));
  EXPECT_EQ(plain.particle_law.shear_form, dem::ShearForm::incremental);
  EXPECT_EQ(plain.history_retention, plain.particle_law.T_c);
  EXPECT_EQ(plain.wall_law.T_c, 0.0);
  EXPECT_EQ(parse(replaced("mu = 0.30", "mu = 0.30\nhistory_retention_um = 0")).history_retention, 0.0);
  const RunCase set =
      parse(replaced("mu = 0.30", "mu = 0.30\nshear = \"total\"\nhistory_retention_um = 5.2") +
            "\n[walls]\nclay_film = true\n");
  EXPECT_EQ(set.particle_law.shear_form, dem::ShearForm::total);
  EXPECT_NEAR(set.history_retention, 5.2e-6, 1e-21);
  EXPECT_NEAR(set.wall_law.T_c, 5.2e-6, 1e-21);
  EXPECT_EQ(set.wall_law.K_IC, std::numeric_limits<double>::infinity());  // walls never crack grains
  EXPECT_EQ(parse(replaced("mu = 0.30", "mu = 0.30\nshear = \"incremental_scaled\"")).particle_law.shear_form,
            dem::ShearForm::incremental_scaled);
}

TEST(RunCaseReject, UnknownShearForm) {
  expect_one_line_naming(rejection(replaced("mu = 0.30", "mu = 0.30\nshear = \"pfc\"")), "material.shear",
                         "pfc");
}

TEST(RunCaseReject, NegativeRetention) {
  expect_one_line_naming(rejection(replaced("mu = 0.30", "mu = 0.30\nhistory_retention_um = -1")),
                         "material.history_retention_um", "-1");
}

// skin_fraction x d_min / 2 = 0.05 x 55 um = 2.75 um < 5.2 um: refused; the default 0.2 (11 um) holds.
TEST(RunCaseReject, SkinBelowTheRetentionDistance) {
  const std::string text = replaced("mu = 0.30", "mu = 0.30\nhistory_retention_um = 5.2");
  expect_one_line_naming(
      rejection(replaced("[protocol]", "[numerics]\nskin_fraction = 0.05\n[protocol]", text)),
      "numerics.skin_fraction", "0.05");
  EXPECT_NO_THROW((void)parse(text));
}

TEST(RunCaseReject, MissingCaseFile) {
  try {
    (void)dem::config::load_run_case(kLab / "phi215" / "no_such_case.toml");
    ADD_FAILURE() << "no CaseError";
  } catch (const CaseError& error) {
    EXPECT_NE(std::string(error.what()).find("does not exist"), std::string::npos);
  }
}

}  // namespace
