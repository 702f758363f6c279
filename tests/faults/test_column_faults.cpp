// Faults of the column solver (reservoir/), in process: a damaged checkpoint and an input edited
// between a stop and a restart are refused with one line naming the file and what is wrong; a
// full disk at any output is one line naming the file, with no temporary, no summary.json and
// the last good checkpoint left; a rate window without a pressure change is named in a warning.
//
// The column: four 7 m blocks from a porosity log, RTiCM points from a parameter table, two
// points shared by porosity class (0.15 and 0.25) with a class scaling table, through a four-point gas
// history, so the case names every kind of input file and its checkpoint holds every kind of dataset (the
// state, the classes' in-situ values, the records, the points' blobs). It runs in about 0.1 s. Each test
// works in its own fresh temporary folder; the full-disk tests mount a tmpfs there and are
// skipped, with the reason, where mounting is not allowed.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <petscsys.h>
#include <sys/mount.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dem/io/csv.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/solver.hpp"

namespace sscm::reservoir {
namespace {

namespace fs = std::filesystem;

const std::string no_space = std::strerror(ENOSPC);  // "No space left on device"

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// A CSV without its comment lines (they hold the status line and the version).
std::string body(const fs::path& p) {
  std::istringstream in(read_text(p));
  std::string line, out;
  while (std::getline(in, line))
    if (line.empty() || line[0] != '#') out += line + "\n";
  return out;
}

RunOptions quiet(const fs::path& out) {
  RunOptions o;
  o.out = out;
  o.quiet = true;
  o.plot = false;
  o.threads = 1;
  return o;
}

// The message of the exception `body` throws ("" and a test failure if none).
std::string error_of(const std::function<void()>& body) {
  try {
    body();
  } catch (const std::exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return {};
}

const char* kCaseText =
    "[column]\nporosity_log = \"porosity.csv\"\n\n"
    "[stress]\nsigma_v_eff_MPa = 35.0\nsigma_h_eff_MPa = 22.0\n\n"
    "[pressure]\nhistory = \"history.csv\"\nfluid = \"gas\"\nfluid_density_kg_m3 = 200\nmax_step_bar = 10\n\n"
    "[material]\nkind = \"rticm\"\nparameter_table = \"parameters.csv\"\nclass_porosity_width = 0.05\n"
    "class_stress_tolerance_MPa = 10\nclass_scaling_table = \"scaling.csv\"\n\n"
    // A checkpoint after every step: the faults below fill the disk and damage it step by step.
    "[solver]\ncheckpoint_interval_s = 0\n";

class ColumnFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device entropy;
    dir_ = fs::temp_directory_path() / ("sscm_column_faults_" + std::string(info->name()) + "_" +
                                        std::to_string(getpid()) + "_" + std::to_string(entropy()));
    fs::create_directories(dir_);
    write(dir_ / "history.csv",
          "date,pressure_bar\n1965-01-01,350\n1980-06-01,300\n2000-01-01,180\n2015-01-01,100\n");
    write(dir_ / "porosity.csv",
          "block,depth_top_m,depth_bottom_m,porosity\n1,2940,2947,0.14\n2,2947,2954,0.16\n3,2954,2961,0.24\n"
          "4,2961,2968,0.26\n");
    write(dir_ / "parameters.csv", "porosity,C_m_per_MPa\n0.10,5e-5\n0.30,1.5e-4\n");
    write(dir_ / "scaling.csv", "porosity,C_m_per_MPa\n0.10,5e-5\n0.30,1.5e-4\n");
  }
  void TearDown() override {
    if (mounted_) ::umount2(disk_.c_str(), MNT_DETACH);
    fs::remove_all(dir_);
  }

  ColumnCase column_case() const {
    return parse_column_case(kCaseText, (dir_ / "column.toml").string(), dir_);
  }

  // The whole run into `out`; its converged steps.
  int run_full(const fs::path& out) const {
    ColumnSolver s(column_case(), PETSC_COMM_WORLD, quiet(out));
    const RunSummary r = s.run();
    EXPECT_EQ(r.status, "ok") << r.message;
    return r.steps;
  }
  // A run into `out` stopped after `steps` converged steps (its checkpoint is the restart's).
  void run_part(const fs::path& out, int steps) const {
    RunOptions o = quiet(out);
    o.stop_after_steps = steps;
    ColumnSolver s(column_case(), PETSC_COMM_WORLD, o);
    const RunSummary r = s.run();
    ASSERT_EQ(r.status, "stopped") << r.message;
  }
  // A restart in `folder` from its checkpoint, with the case as it is read now.
  RunSummary restart(const fs::path& folder) const {
    RunOptions o = quiet(folder);
    o.restart = folder;
    ColumnSolver s(column_case(), PETSC_COMM_WORLD, o);
    return s.run();
  }

  // Mounts a tmpfs of `bytes` on dir_/disk; "" on success, else why not.
  std::string mount_small_disk(std::size_t bytes) {
    disk_ = dir_ / "disk";
    fs::create_directories(disk_);
    const std::string options = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", disk_.c_str(), "tmpfs", 0, options.c_str()) != 0)
      return std::string("cannot mount a tmpfs (") + std::strerror(errno) + "): needs root or CAP_SYS_ADMIN";
    mounted_ = true;
    return {};
  }
  void unmount() {
    if (mounted_) ::umount2(disk_.c_str(), MNT_DETACH);
    mounted_ = false;
  }

  fs::path dir_, disk_;
  bool mounted_ = false;
};

// Every dataset of an HDF5 file with its raw data's place in the file (contiguous ones only:
// the column's arrays are all below the 64 Ki elements where chunking and compression start).
struct DatasetBytes {
  std::string name;
  haddr_t offset;
  hsize_t size;
};
std::vector<DatasetBytes> contiguous_datasets(const fs::path& file) {
  std::vector<DatasetBytes> found;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  if (f < 0) return found;
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->push_back(std::string("/") + name);
    return 0;
  };
  H5Lvisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, collect, &names);
  for (const std::string& name : names) {
    const hid_t object = H5Oopen(f, name.c_str(), H5P_DEFAULT);
    if (H5Iget_type(object) == H5I_DATASET) {
      const haddr_t offset = H5Dget_offset(object);
      const hsize_t size = H5Dget_storage_size(object);
      if (offset != HADDR_UNDEF && size > 0) found.push_back({name, offset, size});
    }
    H5Oclose(object);
  }
  H5Fclose(f);
  return found;
}

void flip_byte(const fs::path& file, std::uint64_t at) {
  std::string bytes = read_text(file);
  ASSERT_LT(at, bytes.size());
  bytes[at] = static_cast<char>(bytes[at] ^ 0x10);
  write(file, bytes);
}

// A copy of the folder `from` as `to` (a fresh one).
void copy_folder(const fs::path& from, const fs::path& to) {
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
}

// A flipped byte in any dataset of the checkpoint: the state, the classes' in-situ stresses and
// tangents (/class_sigma0, ...), every record array and every point's blob. Each is refused
// naming the file and the dataset; the undamaged copy restarts and equals the uninterrupted run.
TEST_F(ColumnFaults, AFlippedByteInAnyCheckpointDatasetIsRefused) {
  run_full(dir_ / "full");
  run_part(dir_ / "part", 5);
  const auto datasets = contiguous_datasets(dir_ / "part" / "checkpoint.h5");
  EXPECT_EQ(datasets.size(), 26u);  // u, du_last, du_prev, 4 of the classes, 17 records, 2 points
  std::vector<std::string> names;
  for (const auto& d : datasets) names.push_back(d.name);
  for (const char* expected :
       {"/u", "/du_last", "/du_prev", "/class_sigma0", "/class_sigma_h0", "/class_tangent",
        "/class_offset_tangent", "/records/day", "/records/strain", "/records/point_porosity",
        "/records/largest_stress_error", "/points/000000", "/points/000001"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected << " not in the file";
  for (const auto& d : datasets) {
    const fs::path damaged = dir_ / "damaged";
    copy_folder(dir_ / "part", damaged);
    flip_byte(damaged / "checkpoint.h5", d.offset + d.size / 2);
    const std::string e = error_of([&] { (void)restart(damaged); });
    EXPECT_NE(e.find((damaged / "checkpoint.h5").string()), std::string::npos) << e;
    EXPECT_NE(e.find("dataset " + d.name + " does not match its checksum"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  const RunSummary r = restart(dir_ / "part");
  ASSERT_EQ(r.status, "ok") << r.message;
  EXPECT_EQ(body(dir_ / "full" / "compaction_log.csv"), body(dir_ / "part" / "compaction_log.csv"));
}

// The root attributes (the committed day, the step counts, the case text) carry one checksum; a
// checksum removed, an older file without checksums, and a file cut short are refused too.
TEST_F(ColumnFaults, ChangedAttributesMissingChecksumsAndACutFileAreRefused) {
  run_part(dir_ / "part", 5);
  const fs::path damaged = dir_ / "damaged";
  const fs::path file = damaged / "checkpoint.h5";
  auto rewrite = [&](const std::function<void(hid_t)>& change) {
    copy_folder(dir_ / "part", damaged);
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    change(f);
    H5Fclose(f);
  };
  auto set_int64 = [](hid_t f, const char* name, std::int64_t value) {
    const hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT64, &value);
    H5Aclose(a);
  };
  rewrite([&](hid_t f) { set_int64(f, "steps_done", 4); });
  EXPECT_NE(error_of([&] { (void)restart(damaged); }).find("the root attributes do not match their checksum"),
            std::string::npos);
  rewrite([&](hid_t f) {
    double day = 0.0;
    const hid_t a = H5Aopen(f, "day_committed", H5P_DEFAULT);
    H5Aread(a, H5T_NATIVE_DOUBLE, &day);
    day = std::nextafter(day, 1e9);  // the last bit of the committed day
    H5Awrite(a, H5T_NATIVE_DOUBLE, &day);
    H5Aclose(a);
  });
  EXPECT_NE(error_of([&] { (void)restart(damaged); }).find("the root attributes do not match their checksum"),
            std::string::npos);
  rewrite([&](hid_t f) {
    const hid_t d = H5Dopen(f, "/points/000001", H5P_DEFAULT);
    H5Adelete(d, "fnv1a64");
    H5Dclose(d);
  });
  EXPECT_NE(error_of([&] { (void)restart(damaged); }).find("dataset /points/000001 has no readable checksum"),
            std::string::npos);
  rewrite([&](hid_t f) { H5Adelete(f, "format"); });
  EXPECT_NE(error_of([&] { (void)restart(damaged); }).find("has an older format (no checksums)"),
            std::string::npos);
  copy_folder(dir_ / "part", damaged);
  fs::resize_file(file, fs::file_size(file) / 2);
  const std::string cut = error_of([&] { (void)restart(damaged); });
  EXPECT_NE(cut.find(file.string() + " cannot be read (the file is damaged)"), std::string::npos) << cut;
  EXPECT_EQ(cut.find('\n'), std::string::npos) << cut;
}

// Every file the case names is part of what the checkpoint depends on: the pressure history,
// the porosity log, the parameter table and the class scaling table, each edited (a value
// changed, the file still valid) between the stop and the restart, is refused naming it, and
// the folder is left as it was; put back, the restart goes on.
// A porosity log whose block numbers repeat, skip or do not start at 1, whose depths leave a gap
// or overlap, or whose top lies above the surface is refused with one line naming the file, the
// line (and block) and what is wrong; the same log without the block column is checked for its
// depths alike.
TEST_F(ColumnFaults, ADamagedPorosityLogIsRefusedWithItsLine) {
  const std::string header = "block,depth_top_m,depth_bottom_m,porosity\n";
  struct Log {
    const char* what;
    const char* rows;
    const char* message;  // after "<file>: "
  };
  const Log logs[] = {
      {"a block number repeated", "1,2940,2947,0.14\n2,2947,2954,0.16\n2,2954,2961,0.24\n",
       "line 4: block: block 2 again or out of order (the block above is 2); the block numbers run 1, 2, "
       "3, ... top to bottom"},
      {"a block number skipped", "1,2940,2947,0.14\n2,2947,2954,0.16\n4,2954,2961,0.24\n",
       "line 4: block: block 4 follows block 2: block 3 is missing"},
      {"the first block not 1", "0,2940,2947,0.14\n1,2947,2954,0.16\n",
       "line 2: block: a block number is a whole number >= 1; got 0"},
      {"the first block 2", "2,2940,2947,0.14\n3,2947,2954,0.16\n",
       "line 2: block: the first block is 2; the block numbers run 1, 2, 3, ... top to bottom"},
      {"a fractional block number", "1,2940,2947,0.14\n2.5,2947,2954,0.16\n",
       "line 3: block: a block number is a whole number >= 1; got 2.5"},
      {"a gap", "1,2940,2947,0.14\n2,2948,2954,0.16\n",
       "line 3 (block 2): depth_top_m: blocks must be contiguous and increasing in depth: this block starts "
       "at 2948 m, the one above ends at 2947 m (a gap of 1 m)"},
      {"an overlap", "1,2940,2947,0.14\n2,2946.5,2954,0.16\n",
       "line 3 (block 2): depth_top_m: blocks must be contiguous and increasing in depth: this block starts "
       "at 2946.5 m, the one above ends at 2947 m (an overlap of 0.5 m)"},
      {"a top above the surface", "1,-5,2,0.14\n2,2,9,0.16\n",
       "line 2 (block 1): depth_top_m: must be >= 0 (depths are positive down from the surface); got -5"},
      {"a block upside down", "1,2940,2947,0.14\n2,2947,2940,0.16\n",
       "line 3 (block 2): depth_bottom_m: must be > depth_top_m (2947); got 2940"},
  };
  const std::string file = (dir_ / "porosity.csv").string();
  for (const Log& log : logs) {
    SCOPED_TRACE(log.what);
    write(dir_ / "porosity.csv", header + log.rows);
    EXPECT_EQ(error_of([&] { column_case(); }), file + ": " + log.message);
  }
  // Without the block column the blocks are numbered by their row; the depths are checked alike.
  write(dir_ / "porosity.csv", "depth_top_m,depth_bottom_m,porosity\n2940,2947,0.14\n2948,2954,0.16\n");
  EXPECT_EQ(error_of([&] { column_case(); }),
            file +
                ": line 3 (block 2): depth_top_m: blocks must be contiguous and increasing in depth: this "
                "block starts at 2948 m, the one above ends at 2947 m (a gap of 1 m)");
  // A good log (the fixture's, with a top at the surface) is read as given.
  write(dir_ / "porosity.csv", header + "1,0,7,0.14\n2,7,14,0.16\n");
  const ColumnCase c = column_case();
  ASSERT_EQ(c.blocks.size(), 2u);
  EXPECT_EQ(c.blocks[1].id, 2);
  EXPECT_EQ(c.blocks[1].top_m, 7.0);
}

TEST_F(ColumnFaults, AnInputEditedBeforeTheRestartIsRefused) {
  run_part(dir_ / "part", 5);
  struct Edit {
    const char* file;
    const char* role;
    const char* from;
    const char* to;
  };
  const Edit edits[] = {{"history.csv", "pressure history", "2015-01-01,100", "2015-01-01,90"},
                        {"porosity.csv", "porosity log", "2961,2968,0.26", "2961,2968,0.27"},
                        {"parameters.csv", "parameter table", "0.30,1.5e-4", "0.30,1.6e-4"},
                        {"scaling.csv", "class scaling table", "0.30,1.5e-4", "0.30,1.4e-4"}};
  for (const Edit& edit : edits) {
    const fs::path input = dir_ / edit.file;
    const std::string original = read_text(input);
    std::string changed = original;
    ASSERT_NE(changed.find(edit.from), std::string::npos) << edit.file;
    changed.replace(changed.find(edit.from), std::strlen(edit.from), edit.to);
    write(input, changed);
    const fs::path folder = dir_ / "edited";
    copy_folder(dir_ / "part", folder);
    const std::string e = error_of([&] { (void)restart(folder); });
    EXPECT_TRUE(fs::exists(folder / "summary.json")) << "a refused restart removed the stopped run's outputs";
    EXPECT_NE(
        e.find(std::string("the ") + edit.role + " " + input.string() + " has changed since the checkpoint"),
        std::string::npos)
        << e;
    write(input, original);
  }
  const RunSummary r = restart(dir_ / "part");
  EXPECT_EQ(r.status, "ok") << r.message;
}

// The steps_done attribute of a checkpoint.
std::int64_t steps_done(const fs::path& file) {
  std::int64_t steps = -1;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t a = H5Aopen(f, "steps_done", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_INT64, &steps);
  H5Aclose(a);
  H5Fclose(f);
  return steps;
}

// The size of a file in tmpfs pages.
std::size_t pages(const fs::path& p) { return (fs::file_size(p) + 4095) / 4096; }

// A disk that fills at each output in turn: the checkpoint, column.h5, time_series.csv,
// compaction_log.csv, summary.json (the order the run writes them in; summary.json last). Each
// is one error naming the file and the full disk; no temporary is left, no summary.json is
// there, and the checkpoint on the disk restarts, on a disk with room, to the uninterrupted run.
TEST_F(ColumnFaults, AFullDiskAtEachOutputIsOneErrorAndKeepsTheCheckpoint) {
  run_part(dir_ / "sizes", 1);  // the files of a one-step run, to size the disks by
  const std::vector<std::string> outputs = {"checkpoint.h5", "column.h5", "time_series.csv",
                                            "compaction_log.csv", "summary.json"};
  run_full(dir_ / "full");
  std::size_t before = 0;  // pages of the outputs written before the one that fails
  for (const std::string& output : outputs) {
    const std::size_t size = std::max<std::size_t>(1, before + pages(dir_ / "sizes" / output) / 2);
    if (const std::string why = mount_small_disk(size * 4096); !why.empty()) GTEST_SKIP() << why;
    const fs::path out = disk_ / "run";
    RunOptions o = quiet(out);
    o.stop_after_steps = 1;
    const std::string e = error_of([&] {
      ColumnSolver s(column_case(), PETSC_COMM_WORLD, o);
      (void)s.run();
    });
    EXPECT_NE(e.find("cannot write '" + (out / output).string() + "'"), std::string::npos)
        << output << ": " << e;
    EXPECT_NE(e.find(no_space), std::string::npos) << e;
    EXPECT_FALSE(fs::exists(out / "summary.json")) << output;
    for (const auto& entry : fs::directory_iterator(out))
      EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos)
          << output << ": " << entry.path() << " left behind";
    if (output != "checkpoint.h5") {
      const fs::path kept = dir_ / "kept";
      copy_folder(out, kept);
      unmount();
      const RunSummary r = restart(kept);
      ASSERT_EQ(r.status, "ok") << r.message;
      EXPECT_EQ(body(dir_ / "full" / "compaction_log.csv"), body(kept / "compaction_log.csv")) << output;
    }
    unmount();
    before += pages(dir_ / "sizes" / output);
  }
}

// A disk that fills while the checkpoint grows, step after step: the run stops with one line at
// the step whose checkpoint does not fit, and the one before it, still in place, restarts (on a
// disk with room) to the uninterrupted run.
TEST_F(ColumnFaults, AFullDiskInTheMiddleOfARunLeavesTheLastGoodCheckpoint) {
  const int steps = run_full(dir_ / "full");
  // The temporary and the previous checkpoint coexist: room for twice the final checkpoint's
  // half fails somewhere in the middle.
  const std::size_t size = pages(dir_ / "full" / "checkpoint.h5");
  if (const std::string why = mount_small_disk(size * 4096); !why.empty()) GTEST_SKIP() << why;
  const fs::path out = disk_ / "run";
  const std::string e = error_of([&] {
    ColumnSolver s(column_case(), PETSC_COMM_WORLD, quiet(out));
    (void)s.run();
  });
  EXPECT_NE(e.find("cannot write '" + (out / "checkpoint.h5").string() + "'"), std::string::npos) << e;
  EXPECT_NE(e.find(no_space), std::string::npos) << e;
  const fs::path kept = dir_ / "kept";
  copy_folder(out, kept);
  unmount();
  ASSERT_TRUE(fs::exists(kept / "checkpoint.h5")) << "no checkpoint left";
  const std::int64_t kept_steps = steps_done(kept / "checkpoint.h5");
  EXPECT_GT(kept_steps, 0);
  EXPECT_LT(kept_steps, steps);  // it stopped in the middle
  const RunSummary r = restart(kept);
  ASSERT_EQ(r.status, "ok") << r.message;
  EXPECT_EQ(body(dir_ / "full" / "compaction_log.csv"), body(kept / "compaction_log.csv"));
  EXPECT_EQ(body(dir_ / "full" / "time_series.csv"), body(kept / "time_series.csv"));
}

// With checkpoints far apart in time (checkpoint_interval_s) a run still leaves its last
// committed state: a run stopped after 5 steps holds 5, a whole run all of them, and the stopped
// one continues to the uninterrupted run.
TEST_F(ColumnFaults, TheLastStepIsCheckpointedWhateverTheInterval) {
  std::string text = kCaseText;
  text.replace(text.find("checkpoint_interval_s = 0"), std::string("checkpoint_interval_s = 0").size(),
               "checkpoint_interval_s = 1e6");
  const ColumnCase c = parse_column_case(text, (dir_ / "column.toml").string(), dir_);
  ColumnSolver whole(c, PETSC_COMM_WORLD, quiet(dir_ / "whole"));
  const RunSummary r = whole.run();
  ASSERT_EQ(r.status, "ok") << r.message;
  EXPECT_EQ(steps_done(dir_ / "whole" / "checkpoint.h5"), r.steps);
  RunOptions o = quiet(dir_ / "part");
  o.stop_after_steps = 5;
  ColumnSolver part(c, PETSC_COMM_WORLD, o);
  ASSERT_EQ(part.run().status, "stopped");
  EXPECT_EQ(steps_done(dir_ / "part" / "checkpoint.h5"), 5);
  RunOptions again = quiet(dir_ / "part");
  again.restart = dir_ / "part";
  ColumnSolver rest(c, PETSC_COMM_WORLD, again);
  ASSERT_EQ(rest.run().status, "ok");
  EXPECT_EQ(body(dir_ / "whole" / "compaction_log.csv"), body(dir_ / "part" / "compaction_log.csv"));
  EXPECT_EQ(body(dir_ / "whole" / "time_series.csv"), body(dir_ / "part" / "time_series.csv"));
}

// An earlier run's outputs in the folder go before a run starts: a run that stops at its first
// step leaves no summary.json and no compaction log of the earlier run.
TEST_F(ColumnFaults, AnEarlierRunsOutputsAreRemovedAtTheStart) {
  const fs::path out = dir_ / "out";
  run_full(out);
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  write(out / "checkpoint.h5.tmp12345", "a temporary of a killed run");
  // A point that cannot be made stops the run after the folder is cleaned.
  RunOptions o = quiet(out);
  ColumnSolver s(column_case(), PETSC_COMM_WORLD, o,
                 [](const coupling::PointSpec&) -> std::unique_ptr<coupling::MaterialPoint> {
                   throw std::runtime_error("no point today");
                 });
  const std::string e = error_of([&] { (void)s.run(); });
  EXPECT_NE(e.find("no point today"), std::string::npos) << e;
  for (const char* stale : {"summary.json", "compaction_log.csv", "time_series.csv", "column.h5",
                            "checkpoint.h5", "checkpoint.h5.tmp12345"})
    EXPECT_FALSE(fs::exists(out / stale)) << stale << " of the earlier run is still there";
}

// A rate window over which the pressure does not change: strain_per_bar stays NaN, with a
// warning on stderr naming the window and a line in compaction_log.csv's header.
TEST_F(ColumnFaults, ARateWindowWithoutAPressureChangeIsNamed) {
  write(dir_ / "flat.csv",
        "date,pressure_bar\n1965-01-01,350\n1975-01-01,300\n1985-01-01,300\n2015-01-01,100\n");
  std::string text = kCaseText;
  text.replace(text.find("history.csv"), 11, "flat.csv");
  text.insert(text.find("max_step_bar"), "rate_window = [\"1976-01-01\", \"1984-01-01\"]\n");
  const ColumnCase c = parse_column_case(text, (dir_ / "column.toml").string(), dir_);
  ::testing::internal::CaptureStderr();
  RunSummary r;
  {
    ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir_ / "out"));
    r = s.run();
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(r.status, "ok") << r.message;
  EXPECT_NE(err.find("warning: the rate window 1976-01-01 to 1984-01-01 has no pressure change"),
            std::string::npos)
      << err;
  const std::string log = read_text(dir_ / "out" / "compaction_log.csv");
  EXPECT_NE(
      log.find("# warning: strain_per_bar is NaN for all of 4 blocks: their pore pressure does not change "
               "over the rate window 1976-01-01 to 1984-01-01"),
      std::string::npos)
      << log;
  const dem::io::CsvTable t = dem::io::read_csv(dir_ / "out" / "compaction_log.csv");
  const int rate = t.column("strain_per_bar"), strain = t.column("cumulative_strain");
  ASSERT_GE(rate, 0);
  ASSERT_EQ(t.rows.size(), 4u);
  for (const auto& row : t.rows) {
    EXPECT_TRUE(std::isnan(std::stod(row.fields[rate]))) << row.fields[rate];
    EXPECT_GT(std::stod(row.fields[strain]), 0.0);
  }
}

}  // namespace
}  // namespace sscm::reservoir
