// Faults in the DEM output library (dem/io): atomic files (atomic_file.hpp) leave the previous
// file or the whole new one and never a temporary; a write error (a writer to /dev/full, a full
// disk on a small tmpfs) is one std::runtime_error line naming the file and the system's reason,
// for plain files, CSV, JSON and atomic HDF5 files alike, with no HDF5 identifier left open
// (an open one is what crashed HDF5's exit handler); and CSV reading takes a UTF-8 byte order
// mark and names a UTF-16 one. Every test writes into its own fresh temporary folder; the
// full-disk tests mount a 64 KiB tmpfs there and are skipped, with the reason, where mounting
// is not allowed (not root, or no CAP_SYS_ADMIN).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dem/io/atomic_file.hpp"
#include "dem/io/csv.hpp"
#include "dem/io/h5.hpp"
#include "dem/io/json.hpp"
#include "dem/io/series.hpp"
#include "dem/io/snapshot.hpp"

namespace dem::io {
namespace {

namespace fs = std::filesystem;

const std::string no_space = std::strerror(ENOSPC);  // "No space left on device"

class WriteFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device entropy;
    directory_ = fs::temp_directory_path() / ("sscm_faults_" + std::string(info->name()) + "_" +
                                              std::to_string(getpid()) + "_" + std::to_string(entropy()));
    fs::create_directories(directory_);
  }
  void TearDown() override {
    if (mounted_) ::umount2(directory_.c_str(), MNT_DETACH);
    fs::remove_all(directory_);
  }
  // Mounts a tmpfs of `bytes` on the test folder; "" on success, else why not.
  std::string mount_small_disk(std::size_t bytes) {
    const std::string options = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", directory_.c_str(), "tmpfs", 0, options.c_str()) != 0)
      return std::string("cannot mount a tmpfs (") + std::strerror(errno) + "): needs root or CAP_SYS_ADMIN";
    mounted_ = true;
    return {};
  }
  // The names in the test folder, sorted.
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(directory_)) names.push_back(entry.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path directory_;
  bool mounted_ = false;
};

std::string read_text(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

// The message of the std::runtime_error `body` throws ("" and a test failure if none).
template <class F>
std::string error_of(F&& body) {
  try {
    body();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error thrown";
  return {};
}

void expect_one_line_naming(const std::string& message, const std::string& file, const std::string& reason) {
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find(file), std::string::npos) << message;
  EXPECT_NE(message.find(reason), std::string::npos) << message;
}

Series ramp_series(std::size_t rows) {
  Series s;
  s.add_column("time_s", "s");
  s.add_column("stress_MPa", "MPa");
  for (std::size_t r = 0; r < rows; ++r) {
    const double row[] = {0.1 * static_cast<double>(r), 1.0 / (1.0 + static_cast<double>(r))};
    s.append_row(row);
  }
  return s;
}

// ---- atomic replacement -----------------------------------------------------------

TEST_F(WriteFaults, AtomicWriteReplacesTheWholeFileAndLeavesNoTemporary) {
  const fs::path file = directory_ / "a.txt";
  write_file_atomically(file, std::string_view("old content\n"));
  write_file_atomically(file, std::string_view("new"));
  EXPECT_EQ(read_text(file), "new");
  EXPECT_EQ(listing(), (std::vector<std::string>{"a.txt"}));
}

TEST_F(WriteFaults, WriterExceptionLeavesThePreviousFileAndNoTemporary) {
  const fs::path file = directory_ / "a.txt";
  write_file_atomically(file, std::string_view("previous"));
  EXPECT_THROW(write_file_atomically(file,
                                     [](AtomicFile& f) {
                                       f.write(std::string_view("half of a new"));
                                       EXPECT_TRUE(fs::exists(f.temporary_path()));
                                       throw std::logic_error("the writer gave up");
                                     }),
               std::logic_error);
  EXPECT_EQ(read_text(file), "previous");
  EXPECT_EQ(listing(), (std::vector<std::string>{"a.txt"}));
}

// A writer killed mid-file leaves its temporary; the next writer of the same file removes the
// temporaries of dead processes of this host, and leaves a live process's alone.
TEST_F(WriteFaults, OrphanedTemporariesOfDeadWritersAreRemoved) {
  const fs::path file = directory_ / "checkpoint.h5";
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  ASSERT_GT(dead, 0);
  ASSERT_EQ(waitpid(dead, nullptr, 0), dead);
  const std::string own = "." + std::to_string(getpid()) + ".";
  std::string name;
  {
    AtomicFile probe(file);  // its temporary's name: ".checkpoint.h5.tmp.HOST.PID.N"
    name = probe.temporary_path().filename().string();
  }
  const auto at = name.find(own);
  ASSERT_NE(at, std::string::npos) << name;
  auto with_pid = [&](pid_t pid) {
    std::string n = name;
    n.replace(at, own.size(), "." + std::to_string(pid) + ".");
    return n;
  };
  const std::string orphan = with_pid(dead), live = with_pid(getppid());
  write_file_atomically(directory_ / orphan, std::string_view("half a checkpoint"));
  write_file_atomically(directory_ / live, std::string_view("being written"));
  write_file_atomically(file, std::string_view("complete"));
  std::vector<std::string> expected{live, "checkpoint.h5"};
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(listing(), expected);
}

// /dev/full accepts the open and fails every write with ENOSPC: the error surfaces, and the
// device node is written in place, not replaced by a renamed temporary.
TEST_F(WriteFaults, DevFullIsAOneLineErrorForEveryWriter) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  expect_one_line_naming(error_of([] { write_file_atomically("/dev/full", std::string_view("x")); }),
                         "/dev/full", no_space);
  expect_one_line_naming(error_of([] { write_csv("/dev/full", ramp_series(3)); }), "/dev/full", no_space);
  JsonObject summary;
  summary.add("status", "ok");
  expect_one_line_naming(error_of([&] { summary.write("/dev/full"); }), "/dev/full", no_space);
  expect_one_line_naming(error_of([] {
                           H5File h5 = H5File::create_atomic("/dev/full");
                           h5.write_attribute("/", "status", "ok");
                           h5.close();
                         }),
                         "/dev/full", no_space);
  struct stat info {};
  ASSERT_EQ(::stat("/dev/full", &info), 0);
  EXPECT_TRUE(S_ISCHR(info.st_mode)) << "/dev/full is still the device";
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
}

// ---- atomic HDF5 files -----------------------------------------------------------------

TEST_F(WriteFaults, AtomicH5FileReachesTheDiskOnlyWhenClosed) {
  const fs::path file = directory_ / "r.h5";
  const std::vector<double> values = {1.0, -0.0, 5e-324, 1.7976931348623157e308};
  {
    H5File h5 = H5File::create_atomic(file);
    h5.write_array("/g", "v", values, {}, "Pa");
    EXPECT_FALSE(fs::exists(file)) << "nothing on disk before close";
    h5.close();
  }
  EXPECT_EQ(H5File::open_read(file).read_doubles("/g/v"), values);  // EXPECT_EQ: bitwise for these
  {
    H5File h5 = H5File::open_atomic(file);
    h5.write_attribute("/g", "note", "second");
    // Dropped without close(): the change never reaches the disk.
  }
  EXPECT_THROW((void)H5File::open_read(file).read_string_attribute("/g", "note"), std::runtime_error);
  {
    H5File h5 = H5File::open_atomic(file);
    h5.write_attribute("/g", "note", "third");
    h5.close();
  }
  const H5File reread = H5File::open_read(file);
  EXPECT_EQ(reread.read_string_attribute("/g", "note"), "third");
  EXPECT_EQ(reread.read_doubles("/g/v"), values);
  EXPECT_EQ(listing(), (std::vector<std::string>{"r.h5"}));
}

TEST_F(WriteFaults, H5ErrorMessagesAreOneLine) {
  // HDF5's file-driver messages hold line breaks; the exception does not.
  const std::string message = error_of([&] { (void)H5File::open_read(directory_ / "absent.h5"); });
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find("absent.h5"), std::string::npos) << message;
}

// ---- a full disk -------------------------------------------------------------------------

// 64 KiB of disk and a 200 KB file: the write fails with ENOSPC, the previous file is intact,
// the temporary is gone, and its space is free again (a 40 KB file fits afterwards).
TEST_F(WriteFaults, FullDiskKeepsThePreviousFileAndFreesTheTemporary) {
  if (const std::string why = mount_small_disk(64 * 1024); !why.empty()) GTEST_SKIP() << why;
  const fs::path file = directory_ / "curves.csv";
  write_csv(file, ramp_series(10));
  const std::string previous = read_text(file);
  expect_one_line_naming(error_of([&] { write_csv(file, ramp_series(10000)); }), file.string(), no_space);
  EXPECT_EQ(read_text(file), previous);
  EXPECT_EQ(listing(), (std::vector<std::string>{"curves.csv"}));
  write_file_atomically(directory_ / "after.txt", std::string(40000, 'x'));
  EXPECT_EQ(fs::file_size(directory_ / "after.txt"), 40000u);
}

// The same for HDF5: an atomic file too large for the disk fails in close() with one line, the
// previous file stays readable, and no HDF5 identifier is left open, so the process goes on
// (and ends) normally.
TEST_F(WriteFaults, FullDiskH5FileIsAnErrorNotACrash) {
  if (const std::string why = mount_small_disk(64 * 1024); !why.empty()) GTEST_SKIP() << why;
  const fs::path file = directory_ / "results.h5";
  {
    H5File h5 = H5File::create_atomic(file);
    h5.write_attribute("/", "status", "ok");
    h5.close();
  }
  std::vector<double> incompressible(20000);  // 160 KB, contiguous (below 64 Ki values)
  std::mt19937_64 random(7);
  for (double& x : incompressible) x = std::uniform_real_distribution<double>(0.0, 1.0)(random);
  expect_one_line_naming(error_of([&] {
                           H5File h5 = H5File::create_atomic(file);
                           h5.write_array("/", "noise", incompressible, {}, "1");
                           h5.close();
                         }),
                         file.string(), no_space);
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
  EXPECT_EQ(H5File::open_read(file).read_string_attribute("/", "status"), "ok");
  EXPECT_EQ(listing(), (std::vector<std::string>{"results.h5"}));
}

// A snapshot series on a disk that fills: the append that does not fit throws, and the file
// on disk is the last complete one (every earlier snapshot readable) with its sidecar.
TEST_F(WriteFaults, FullDiskSnapshotLeavesTheLastCompleteFile) {
  if (const std::string why = mount_small_disk(64 * 1024); !why.empty()) GTEST_SKIP() << why;
  const fs::path file = directory_ / "particles.h5";
  auto snapshot = [](double time_s, std::size_t n) {
    ParticleSnapshot s;
    s.time_s = time_s;
    std::mt19937_64 random(n);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t k = 0; k < n; ++k) {
      s.id.push_back(static_cast<std::int64_t>(k));
      for (auto* v : {&s.x, &s.y, &s.z, &s.radius, &s.vx, &s.vy, &s.vz, &s.force_magnitude})
        v->push_back(u(random));
    }
    return s;
  };
  SnapshotWriter writer(file);
  writer.append(snapshot(0.0, 50));
  expect_one_line_naming(error_of([&] { writer.append(snapshot(1.0, 2000)); }), file.string(), no_space);
  const H5File reread = H5File::open_read(file);
  EXPECT_EQ(reread.read_doubles("/snapshots/000000/radius").size(), 50u);
  EXPECT_FALSE(reread.exists("/snapshots/000001"));
  EXPECT_EQ(listing(), (std::vector<std::string>{"particles.h5", "particles.xdmf"}));
}

// ---- CSV input ----------------------------------------------------------------------------

TEST_F(WriteFaults, CsvReadsAUtf8ByteOrderMark) {
  const fs::path file = directory_ / "history.csv";
  write_file_atomically(file, std::string_view("\xEF\xBB\xBF"
                                               "date,pressure_bar\r\n1963-01-01,347\r\n"));
  const CsvTable table = read_csv(file);
  EXPECT_EQ(table.column("date"), 0);
  EXPECT_EQ(table.column("pressure_bar"), 1);
  ASSERT_EQ(table.rows.size(), 1u);
  EXPECT_EQ(table.rows[0].fields[1], "347");
  EXPECT_EQ(table.rows[0].line, 2);
}

TEST_F(WriteFaults, CsvNamesAUtf16ByteOrderMark) {
  const fs::path file = directory_ / "history.csv";
  write_file_atomically(file, std::string_view("\xFF\xFE"
                                               "d\0a\0t\0e\0",
                                               10));
  const std::string message = error_of([&] { (void)read_csv(file); });
  EXPECT_NE(message.find("UTF-16"), std::string::npos) << message;
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
}

}  // namespace
}  // namespace dem::io
