// Tests of the DEM output library (dem/io): Series, CSV and HDF5 round trips,
// particle snapshots with their XDMF sidecar, HDF5 errors as exceptions, and the
// progress line format. Every test writes into its own fresh temporary directory.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dem/io/case_error.hpp"
#include "dem/io/csv.hpp"
#include "dem/io/h5.hpp"
#include "dem/io/progress.hpp"
#include "dem/io/series.hpp"
#include "dem/io/snapshot.hpp"

namespace dem::io {
namespace {

namespace fs = std::filesystem;

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device entropy;
    directory_ = fs::temp_directory_path() / ("sscm_io_" + std::string(info->name()) + "_" +
                                              std::to_string(getpid()) + "_" + std::to_string(entropy()));
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }

  fs::path directory_;
};

std::string read_text(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

std::size_t count_occurrences(const std::string& text, const std::string& pattern) {
  std::size_t count = 0;
  for (std::size_t at = text.find(pattern); at != std::string::npos; at = text.find(pattern, at + 1)) {
    ++count;
  }
  return count;
}

Series stress_history() {
  Series series;
  series.add_column("time_s", "s");
  series.add_column("mean_wall_stress_MPa", "MPa");
  series.add_column("porosity_1", "1");
  const std::vector<std::vector<double>> rows = {
      {0.0, 0.0, 0.4},
      {1.0 / 3.0, -2.5e10, 0.39999999999},
      {1e-300, 12.345678901234, 1e300},
      {7.0, std::numeric_limits<double>::min(), 0.123456789012345},
  };
  for (const auto& row : rows) {
    series.append_row(row);
  }
  return series;
}

// ---- Series -------------------------------------------------------------------

TEST(Series, AppendRowOfWrongSizeThrows) {
  Series series;
  series.add_column("time_s", "s");
  series.add_column("force_N", "N");
  const std::vector<double> short_row = {1.0};
  const std::vector<double> long_row = {1.0, 2.0, 3.0};
  EXPECT_THROW(series.append_row(short_row), std::invalid_argument);
  EXPECT_THROW(series.append_row(long_row), std::invalid_argument);
  EXPECT_EQ(series.rows(), 0u);
  const std::vector<double> row = {1.0, 2.0};
  series.append_row(row);
  EXPECT_EQ(series.rows(), 1u);
  EXPECT_EQ(series.column("force_N").at(0), 2.0);
}

TEST(Series, RejectsLateOrDuplicateColumnsAndUnknownNames) {
  Series series;
  series.add_column("time_s", "s");
  EXPECT_THROW(series.add_column("time_s", "s"), std::invalid_argument);
  const std::vector<double> row = {0.5};
  series.append_row(row);
  EXPECT_THROW(series.add_column("late_m", "m"), std::logic_error);
  EXPECT_THROW((void)series.column("missing"), std::out_of_range);
}

// ---- CSV ----------------------------------------------------------------------

TEST_F(IoTest, CsvRoundTrip) {
  const Series series = stress_history();
  const fs::path path = directory_ / "nested" / "dir" / "history.csv";  // parents created
  write_csv(path, series, {"case: uniaxial compaction", "two\nlines"});

  std::ifstream file(path);
  ASSERT_TRUE(file.is_open());
  std::string line;
  std::vector<std::string> comments;
  while (std::getline(file, line) && line.rfind("# ", 0) == 0) {
    comments.push_back(line.substr(2));
  }
  EXPECT_EQ(comments, (std::vector<std::string>{"case: uniaxial compaction", "two", "lines"}));
  EXPECT_EQ(line, "time_s,mean_wall_stress_MPa,porosity_1");

  std::size_t row = 0;
  while (std::getline(file, line)) {
    std::stringstream fields(line);
    std::string field;
    std::size_t column = 0;
    while (std::getline(fields, field, ',')) {
      ASSERT_LT(column, series.columns.size());
      const double expected = series.columns[column][row];
      const double parsed = std::stod(field);
      // %.10g keeps 10 significant digits: relative error <= 5e-11 < 1e-9.
      EXPECT_NEAR(parsed, expected, 1e-9 * std::abs(expected)) << "row " << row << " column " << column;
      ++column;
    }
    EXPECT_EQ(column, series.columns.size());
    ++row;
  }
  EXPECT_EQ(row, series.rows());
}

TEST_F(IoTest, CsvRejectsCommaInName) {
  Series series;
  series.add_column("a,b", "1");
  EXPECT_THROW(write_csv(directory_ / "bad.csv", series), std::invalid_argument);
}

// ---- HDF5 ---------------------------------------------------------------------

TEST_F(IoTest, H5SeriesRoundTripIsBitwiseWithUnits) {
  Series series = stress_history();
  const std::vector<double> special = {std::nan(""), -0.0, std::numeric_limits<double>::infinity()};
  series.append_row(special);
  const fs::path path = directory_ / "series.h5";
  {
    H5File file(path);
    file.write_series("/history", series);
    file.close();
  }
  const H5File file = H5File::open_read(path);
  for (std::size_t c = 0; c < series.names.size(); ++c) {
    const std::string dataset = "/history/" + series.names[c];
    const std::vector<double> values = file.read_doubles(dataset);
    ASSERT_EQ(values.size(), series.rows());
    for (std::size_t r = 0; r < values.size(); ++r) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(values[r]), std::bit_cast<std::uint64_t>(series.columns[c][r]))
          << dataset << " row " << r;
    }
    EXPECT_EQ(file.read_string_attribute(dataset, "unit"), series.units[c]);
    EXPECT_EQ(file.read_dims(dataset), (std::vector<std::size_t>{series.rows()}));
  }
}

TEST_F(IoTest, H5AttributesOfEachType) {
  const fs::path path = directory_ / "attributes.h5";
  {
    H5File file(path);
    file.write_attribute("/", "code", "sscm");
    file.write_attribute("/run", "friction_coefficient_1", 0.35);
    file.write_attribute("/run", "seed", std::int64_t{-1234567890123});
    file.write_attribute("/run", "particle_count", std::size_t{4000});  // integral template
    file.write_attribute("/run", "empty_text", "");
    file.write_attribute("/run", "note", "grains: quartz \xC2\xB5m");  // UTF-8 kept as is
    file.write_attribute("/run", "replaced", 1.0);
    file.write_attribute("/run", "replaced", "now a string");  // replacing changes the type
    const std::vector<double> data = {1.0, 2.0};
    file.write_array("/run", "samples", data, {}, "m");
    file.write_attribute("/run/samples", "origin", "dataset attribute");  // on an existing dataset
    file.close();
  }
  const H5File file = H5File::open_read(path);
  EXPECT_EQ(file.read_string_attribute("/", "code"), "sscm");
  EXPECT_EQ(file.read_double_attribute("/run", "friction_coefficient_1"), 0.35);
  EXPECT_EQ(file.read_int64_attribute("/run", "seed"), -1234567890123);
  EXPECT_EQ(file.read_int64_attribute("/run", "particle_count"), 4000);
  EXPECT_EQ(file.read_double_attribute("/run", "particle_count"), 4000.0);  // converted by HDF5
  EXPECT_EQ(file.read_string_attribute("/run", "empty_text"), "");
  EXPECT_EQ(file.read_string_attribute("/run", "note"), "grains: quartz \xC2\xB5m");
  EXPECT_EQ(file.read_string_attribute("/run", "replaced"), "now a string");
  EXPECT_EQ(file.read_string_attribute("/run/samples", "origin"), "dataset attribute");
  EXPECT_EQ(file.read_string_attribute("/run/samples", "unit"), "m");
  EXPECT_THROW((void)file.read_string_attribute("/run", "seed"), std::runtime_error);  // wrong type
}

TEST_F(IoTest, H5NestedGroupsAreCreatedOnDemand) {
  const fs::path path = directory_ / "nested.h5";
  const std::vector<double> matrix = {1, 2, 3, 4, 5, 6};
  const std::vector<std::int64_t> ids = {7, 8, 9};
  {
    H5File file(path);
    EXPECT_FALSE(file.exists("/a/b"));
    file.write_array("a/b/c/", "matrix_Pa", matrix, {2, 3}, "Pa");
    file.write_array("/a/b", "ids", ids, {3}, "");
    file.write_attribute("/x/y/z", "depth_m", 3.0);  // an attribute creates groups too
    EXPECT_TRUE(file.exists("/a"));
    EXPECT_TRUE(file.exists("/a/b/c/matrix_Pa"));
    EXPECT_TRUE(file.exists("/x/y/z"));
    EXPECT_FALSE(file.exists("/a/q"));
    EXPECT_THROW(file.write_array("/a", "bad/name", matrix, {6}, ""), std::invalid_argument);
    EXPECT_THROW(file.write_array("/a", "wrong_dims", matrix, {4, 2}, ""), std::invalid_argument);
    file.close();
  }
  const H5File file = H5File::open_read(path);
  EXPECT_EQ(file.read_doubles("/a/b/c/matrix_Pa"), matrix);
  EXPECT_EQ(file.read_dims("/a/b/c/matrix_Pa"), (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(file.read_int64s("/a/b/ids"), ids);
  EXPECT_EQ(file.read_double_attribute("/x/y/z", "depth_m"), 3.0);
}

// Reads the storage layout and filter count of a dataset with the C API directly.
std::pair<H5D_layout_t, int> layout_of(const fs::path& path, const char* dataset_path) {
  H5FileHandle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  H5DatasetHandle dataset(H5Dopen2(file.get(), dataset_path, H5P_DEFAULT));
  H5PropertyListHandle creation(H5Dget_create_plist(dataset.get()));
  return {H5Pget_layout(creation.get()), H5Pget_nfilters(creation.get())};
}

TEST_F(IoTest, H5LargeDatasetsAreChunkedAndCompressed) {
  const fs::path path = directory_ / "large.h5";
  const std::size_t limit = 64 * 1024;
  std::vector<double> small(limit), large(3 * (limit + 1));
  for (std::size_t i = 0; i < large.size(); ++i) {
    large[i] = std::sin(static_cast<double>(i));
  }
  {
    H5File file(path);
    file.write_array("/", "small", small, {}, "");
    file.write_array("/", "large", large, {limit + 1, 3}, "m");
    file.close();
  }
  EXPECT_EQ(layout_of(path, "/small"), std::make_pair(H5D_CONTIGUOUS, 0));
  EXPECT_EQ(layout_of(path, "/large"), std::make_pair(H5D_CHUNKED, 1));
  EXPECT_EQ(H5File::open_read(path).read_doubles("/large"), large);  // gzip is lossless
}

TEST_F(IoTest, H5ErrorsBecomeRuntimeErrorsNamingFileAndObject) {
  const fs::path path = directory_ / "errors.h5";
  H5File file(path);
  const std::vector<double> data = {1.0};
  file.write_array("/g", "d", data, {}, "");
  try {
    (void)file.read_doubles("/g/missing_dataset");
    FAIL() << "reading a missing dataset did not throw";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find("/g/missing_dataset"), std::string::npos) << message;
  }
  EXPECT_THROW((void)file.read_double_attribute("/g", "no_such_attribute"), std::runtime_error);
  EXPECT_THROW(file.write_array("/g/d", "child", data, {}, ""), std::runtime_error);  // d is no group
  EXPECT_THROW((void)H5File::open_read(directory_ / "absent.h5"), std::runtime_error);
  file.close();
  EXPECT_THROW((void)file.read_doubles("/g/d"), std::runtime_error);  // closed file
}

// ---- Snapshots ----------------------------------------------------------------

ParticleSnapshot make_snapshot(double time_s, std::size_t count) {
  ParticleSnapshot snapshot;
  snapshot.time_s = time_s;
  for (std::size_t i = 0; i < count; ++i) {
    const double k = static_cast<double>(i);
    snapshot.id.push_back(static_cast<std::int64_t>(100 + i));
    snapshot.x.push_back(1e-3 * k);
    snapshot.y.push_back(2e-3 * k + time_s);
    snapshot.z.push_back(-3e-3 * k);
    snapshot.radius.push_back(1e-4 * (1.0 + k));
    snapshot.vx.push_back(0.1 * k);
    snapshot.vy.push_back(-0.2 * k);
    snapshot.vz.push_back(0.3);
    snapshot.force_magnitude.push_back(5.0 * k);
  }
  return snapshot;
}

TEST_F(IoTest, SnapshotWriterHandlesChangingParticleCount) {
  const fs::path h5_path = directory_ / "out" / "particles.h5";
  const ParticleSnapshot first = make_snapshot(0.0, 5);
  const ParticleSnapshot second = make_snapshot(2.5e-3, 3);  // two grains removed
  SnapshotWriter writer(h5_path);
  writer.append(first);
  writer.append(second);
  EXPECT_EQ(writer.snapshot_count(), 2u);
  EXPECT_EQ(writer.xdmf_path(), directory_ / "out" / "particles.xdmf");

  const H5File file = H5File::open_read(h5_path);
  for (const auto& [group, snapshot] : {std::pair{std::string("/snapshots/000000"), &first},
                                        std::pair{std::string("/snapshots/000001"), &second}}) {
    const std::size_t n = snapshot->id.size();
    const std::vector<double> position = file.read_doubles(group + "/position");
    ASSERT_EQ(position.size(), 3 * n);
    EXPECT_EQ(file.read_dims(group + "/position"), (std::vector<std::size_t>{n, 3}));
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(position[3 * i], snapshot->x[i]);
      EXPECT_EQ(position[3 * i + 1], snapshot->y[i]);
      EXPECT_EQ(position[3 * i + 2], snapshot->z[i]);
    }
    const std::vector<double> velocity = file.read_doubles(group + "/velocity");
    ASSERT_EQ(velocity.size(), 3 * n);
    EXPECT_EQ(velocity[3 * (n - 1) + 1], snapshot->vy[n - 1]);
    EXPECT_EQ(file.read_doubles(group + "/radius"), snapshot->radius);
    EXPECT_EQ(file.read_doubles(group + "/force_magnitude"), snapshot->force_magnitude);
    EXPECT_EQ(file.read_int64s(group + "/id"), snapshot->id);
    EXPECT_EQ(file.read_double_attribute(group, "time_s"), snapshot->time_s);
    EXPECT_EQ(file.read_string_attribute(group + "/position", "unit"), "m");
    EXPECT_EQ(file.read_string_attribute(group + "/velocity", "unit"), "m/s");
    EXPECT_EQ(file.read_string_attribute(group + "/force_magnitude", "unit"), "N");
  }
  EXPECT_EQ(file.read_int64s("/xdmf/vertex_index"), (std::vector<std::int64_t>{0, 1, 2, 3, 4}));

  const std::string xdmf = read_text(writer.xdmf_path());
  EXPECT_EQ(xdmf.rfind("<?xml", 0), 0u);
  EXPECT_EQ(count_occurrences(xdmf, "CollectionType=\"Temporal\""), 1u);
  EXPECT_EQ(count_occurrences(xdmf, "GridType=\"Uniform\""), 2u);
  EXPECT_EQ(count_occurrences(xdmf, "<Grid "), 3u);  // the collection and two snapshots
  EXPECT_EQ(count_occurrences(xdmf, "</Grid>"), 3u);
  EXPECT_EQ(count_occurrences(xdmf, "TopologyType=\"Polyvertex\" NumberOfElements=\"5\""), 1u);
  EXPECT_EQ(count_occurrences(xdmf, "TopologyType=\"Polyvertex\" NumberOfElements=\"3\""), 1u);
  EXPECT_EQ(count_occurrences(xdmf, "<Time Value=\"0.0025\"/>"), 1u);
  // The heavy data is named relative to the sidecar, so the pair can be moved.
  EXPECT_NE(xdmf.find(">particles.h5:/snapshots/000001/position<"), std::string::npos);
  EXPECT_EQ(xdmf.find(directory_.string()), std::string::npos);
  for (const char* name : {"\"radius\"", "\"velocity\"", "\"force_magnitude\"", "\"id\""}) {
    EXPECT_EQ(count_occurrences(xdmf, std::string("<Attribute Name=") + name), 2u) << name;
  }
}

TEST_F(IoTest, SnapshotWriterRejectsRaggedSnapshots) {
  SnapshotWriter writer(directory_ / "ragged.h5");
  ParticleSnapshot snapshot = make_snapshot(0.0, 4);
  snapshot.vz.pop_back();
  EXPECT_THROW(writer.append(snapshot), std::invalid_argument);
  EXPECT_EQ(writer.snapshot_count(), 0u);
}

TEST_F(IoTest, NoHdf5IdentifierOutlivesItsOwner) {
  {
    SnapshotWriter writer(directory_ / "leak.h5");
    writer.append(make_snapshot(0.0, 3));
    H5File file = H5File::open_read(writer.h5_path());
    (void)file.read_string_attribute("/snapshots/000000/id", "unit");
    EXPECT_THROW((void)file.read_doubles("/missing"), std::runtime_error);
  }
  // Every file, group, dataset and attribute identifier was closed by its RAII owner.
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
}

// ---- Progress -----------------------------------------------------------------

TEST(Progress, LineFormat) {
  // 42 of 100 units in 12 s: 3.5 /s, and 58 / 3.5 = 16.6 s left, shown rounded.
  EXPECT_EQ(Progress::format_line("fill", 42.0, 100.0, 12.0),
            "[fill] 42.0 %  3.50e+00 /s  elapsed 0:00:12  left 0:00:17");
  EXPECT_EQ(Progress::format_line("load", 0.0, 10.0, 3725.0),
            "[load] 0.0 %  0.00e+00 /s  elapsed 1:02:05  left -:--:--");
}

TEST(Progress, QuietOrSscmQuietDisablesOutput) {
  EXPECT_FALSE(Progress::enabled(true));
  const char* previous = std::getenv("SSCM_QUIET");
  const std::string saved = previous != nullptr ? previous : "";
  setenv("SSCM_QUIET", "1", 1);
  EXPECT_FALSE(Progress::enabled(false));
  if (previous != nullptr) {
    setenv("SSCM_QUIET", saved.c_str(), 1);
  } else {
    unsetenv("SSCM_QUIET");
  }
  Progress progress("steps", 1e6, true);
  for (int step = 1; step <= 1000000; ++step) {
    progress.update(step);
  }
  progress.finish();
  progress.finish();  // idempotent
}

}  // namespace
}  // namespace dem::io

// A CSV field read as a number is the whole field and finite; anything else is a CaseError that
// names the file, the line, the column and the text found.
TEST(Csv, NumberFieldTakesOnlyAWholeFiniteNumber) {
  const dem::io::CsvTable::Row row{7, {"0.215", "1e-4", "0.2x", "", "nan", "inf", " 3"}};
  EXPECT_EQ(dem::io::number_field(row, 0, "log.csv", "porosity"), 0.215);
  EXPECT_EQ(dem::io::number_field(row, 1, "log.csv", "C_m_per_MPa"), 1e-4);
  for (int col = 2; col < 7; ++col) {
    try {
      (void)dem::io::number_field(row, col, "log.csv", "porosity");
      ADD_FAILURE() << "accepted '" << row.fields[static_cast<std::size_t>(col)] << "'";
    } catch (const dem::config::CaseError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("log.csv"), std::string::npos) << what;
      EXPECT_NE(what.find("line 7: porosity"), std::string::npos) << what;
      EXPECT_NE(what.find("not a number: '" + row.fields[static_cast<std::size_t>(col)] + "'"),
                std::string::npos)
          << what;
    }
  }
}
