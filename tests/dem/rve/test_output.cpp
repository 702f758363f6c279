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
  result.results.add("example_MPa", 5.0);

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

  std::ifstream in(out / run_files::summary_json);
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary.at("case_file"), "small_case.toml");
  EXPECT_EQ(summary.at("status"), "ok");
  EXPECT_EQ(summary.at("steps").get<std::int64_t>(), rve.state().steps);
  EXPECT_EQ(summary.at("final_mean_stress_MPa").get<double>(), rve.state().mean_stress * 1e-6);
  EXPECT_EQ(summary.at("wall_seconds").get<double>(), 1.5);
  EXPECT_EQ(summary.at("results").at("example_MPa").get<double>(), 5.0);
  EXPECT_EQ(summary.at("stages").at("0"), "to 5 MPa");
  fs::remove_all(out);
}

}  // namespace
}  // namespace dem::rve
