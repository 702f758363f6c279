// The output folder of one RVE run (dem/rve/output.hpp), on the small sample after one
// hydrostatic stage: the four files are written; the curve table gives every column the unit its
// name ends with (_MPa: MPa, _s: s, else 1); curves.csv and results.h5 /curves hold the RVE's
// curves exactly (CSV to its 10 printed digits, HDF5 bitwise, with the units); summary.json names
// the case file and its final state is the RVE's, bitwise (JSON numbers round-trip).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "dem/io/csv.hpp"
#include "dem/io/h5.hpp"
#include "dem/rve/output.hpp"
#include "small_case.hpp"

namespace dem::rve {
namespace {

namespace fs = std::filesystem;

TEST(RveOutput, RunFolderHoldsTheCurvesWithUnitsAndTheSummary) {
  RunCase rc = small_case(3, 1.0);
  rc.file = "small_case.toml";
  Rve rve(rc);
  rve.record(true);
  TargetStage to_5_MPa;
  for (auto& a : to_5_MPa.axis) a = {AxisTarget::Kind::stress, 5e6};
  ProtocolResult result;
  result.status = rve.drive(to_5_MPa, "to 5 MPa");
  ASSERT_EQ(result.status, Status::ok);
  result.results = TargetsResult{1};
  result.broken_grains = 0;

  const fs::path out = fs::temp_directory_path() / ("sscm_rve_output_" + std::to_string(getpid()));
  fs::remove_all(out);
  write_run_outputs(out, rve, result, {"test_output", 1.5});
  for (const char* f :
       {run_files::curves_csv, run_files::results_h5, run_files::final_particles_h5, run_files::summary_json})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;

  const io::Series& curves = rve.curves();
  ASSERT_GE(curves.rows(), 2u);
  for (std::size_t c = 0; c < curves.names.size(); ++c) {
    const std::string& name = curves.names[c];
    const std::string unit = name.ends_with("_MPa") ? "MPa" : name.ends_with("_s") ? "s" : "1";
    EXPECT_EQ(curves.units[c], unit) << name;
  }

  const io::CsvTable csv = io::read_csv(out / run_files::curves_csv);
  EXPECT_EQ(csv.header, curves.names);
  ASSERT_EQ(csv.rows.size(), curves.rows());
  for (std::size_t r = 0; r < curves.rows(); ++r)
    for (std::size_t c = 0; c < curves.names.size(); ++c) {
      // %.10g: within half a unit of the tenth significant digit.
      const double v = curves.columns[c][r];
      EXPECT_NEAR(std::stod(csv.rows[r].fields[c]), v, 5e-10 * std::abs(v)) << curves.names[c];
    }

  const io::H5File h5 = io::H5File::open_read(out / run_files::results_h5);
  for (std::size_t c = 0; c < curves.names.size(); ++c) {
    EXPECT_EQ(h5.read_doubles("/curves/" + curves.names[c]), curves.columns[c]) << curves.names[c];
    EXPECT_EQ(h5.read_string_attribute("/curves/" + curves.names[c], "unit"), curves.units[c]);
  }
  EXPECT_EQ(h5.read_string_attribute("/curves", "stage_names"), "to 5 MPa");
  EXPECT_EQ(h5.read_string_attribute("/", "status"), "ok");
  // The final contacts: one row per touching grain pair. Each carries a normal force that is
  // compressive or zero (the law carries no tension) and no larger than the largest it has
  // carried (F_max; within 1e-10: F_max is F_clay at the film's compaction, solved to 1e-15 in
  // dT, which F_clay's exponential amplifies by dT / its scale), a crack shorter than the indented
  // grain's radius (none broke here), and sits inside the final box.
  const auto fn = h5.read_doubles("/final_contacts/normal_force");
  const auto fmax = h5.read_doubles("/final_contacts/max_normal_force");
  const auto crack = h5.read_doubles("/final_contacts/crack_length");
  const auto radius = h5.read_doubles("/final_contacts/indented_radius");
  const auto point = h5.read_doubles("/final_contacts/contact_point");
  const auto lo = h5.read_doubles("/final_box/lo"), hi = h5.read_doubles("/final_box/hi");
  ASSERT_EQ(static_cast<std::int64_t>(fn.size()), rve.engine().touching_pairs());
  ASSERT_GT(fn.size(), 0u);
  ASSERT_EQ(point.size(), 3 * fn.size());
  EXPECT_EQ(h5.read_string_attribute("/final_contacts/normal_force", "unit"), "N");
  for (std::size_t k = 0; k < fn.size(); ++k) {
    EXPECT_GE(fn[k], 0.0) << k;
    EXPECT_LE(fn[k], fmax[k] * (1.0 + 1e-10)) << k;
    EXPECT_LT(crack[k], radius[k]) << k;
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(point[3 * k + a], lo[a]) << k;
      EXPECT_LT(point[3 * k + a], hi[a]) << k;
    }
  }

  std::ifstream in(out / run_files::summary_json);
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary.at("case_file"), "small_case.toml");
  EXPECT_EQ(summary.at("status"), "ok");
  EXPECT_EQ(summary.at("steps").get<std::int64_t>(), rve.state().steps);
  EXPECT_EQ(summary.at("final_mean_stress_MPa").get<double>(), rve.state().mean_stress * 1e-6);
  EXPECT_EQ(summary.at("wall_seconds").get<double>(), 1.5);
  // Not restored from a cache: everything on the path was computed here, and the speed is over it.
  EXPECT_FALSE(summary.at("consolidation_from_cache").get<bool>());
  EXPECT_EQ(summary.at("particle_steps_computed").get<std::int64_t>(), rve.particle_steps());
  EXPECT_DOUBLE_EQ(summary.at("particle_steps_per_second").get<double>(),
                   static_cast<double>(rve.particle_steps()) / 1.5);
  EXPECT_EQ(summary.at("results").at("stages_completed").get<std::int64_t>(), 1);
  EXPECT_EQ(summary.at("results").at("broken_grains").get<std::int64_t>(), 0);
  EXPECT_EQ(summary.at("stages").at("0"), "to 5 MPa");
  fs::remove_all(out);
}

// The typed results become summary.json's "results" at the edge: a triaxial result's peak and
// breakdown keys appear only when it has them, every value read back bitwise, and a protocol
// that stopped in its consolidation (no result) writes only broken_grains.
TEST(RveOutput, TypedResultsBecomeTheSummaryKeys) {
  TriaxialResult t;
  t.consolidation = {2, 1};
  t.confining_MPa = 40.0;
  t.max_differential_stress_MPa = 52.8;
  t.axial_strain_at_max = 0.0123;
  t.past_peak = false;
  ProtocolResult result;
  result.results = t;
  result.broken_grains = 7;
  nlohmann::json j = protocol_results_json(result).json();
  EXPECT_EQ(j.at("confining_MPa").get<double>(), 40.0);
  EXPECT_EQ(j.at("axial_strain_at_max").get<double>(), 0.0123);
  EXPECT_EQ(j.at("grains_failed_in_consolidation").get<std::int64_t>(), 1);
  EXPECT_EQ(j.at("broken_grains").get<std::int64_t>(), 7);
  EXPECT_FALSE(j.contains("peak_differential_stress_MPa"));
  EXPECT_FALSE(j.contains("breakdown_differential_stress_MPa"));

  t.past_peak = true;
  t.peak = TriaxialResult::Peak{52.8, 0.0123};
  t.breakdown = TriaxialResult::Breakdown{31.5, 0.02, 0.051, 0.05};
  result.results = t;
  j = protocol_results_json(result).json();
  EXPECT_EQ(j.at("peak_differential_stress_MPa").get<double>(), 52.8);
  EXPECT_EQ(j.at("removed_fraction_at_breakdown").get<double>(), 0.051);
  EXPECT_EQ(j.at("breakdown_removed_fraction").get<double>(), 0.05);

  result.results = std::monostate{};
  j = protocol_results_json(result).json();
  EXPECT_EQ(j.size(), 1u);
  EXPECT_TRUE(j.contains("broken_grains"));
}

}  // namespace
}  // namespace dem::rve
