// AtomicFile: write aside, check every call, fsync, rename; see atomic_file.hpp.
#include "dem/io/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace dem::io {

namespace {

std::atomic<unsigned> temporary_counter{0};

std::filesystem::path folder_of(const std::filesystem::path& path) {
  return path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
}

// True when `path` exists and is not a regular file (or a link to one): a device, FIFO, socket.
bool is_special_target(const std::filesystem::path& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return false;
  return !S_ISREG(info.st_mode) && !S_ISDIR(info.st_mode);
}

// This host's name, for temporary file names: a process id means something only on its host
// (a folder may be shared between the nodes of a cluster).
std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "host";
  std::string host(name);
  for (char& c : host)
    if (c == '/' || c == '.') c = '_';
  return host;
}

// Removes temporaries of `path` that a killed writer on this host left (".NAME.tmp.HOST.PID.N"
// whose PID no longer runs): they would fill the disk run after run. Errors are ignored: this is
// housekeeping, never a reason to fail a write.
void remove_orphaned_temporaries(const std::filesystem::path& path, const std::string& host) {
  const std::string prefix = fmt::format(".{}.tmp.{}.", path.filename().string(), host);
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder_of(path), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());  // "PID.N"
    const auto dot = rest.find('.');
    if (dot == std::string::npos || dot == 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(rest.c_str(), &end, 10);
    if (end != rest.c_str() + dot || pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) std::filesystem::remove(entry.path(), ec);
  }
}

// fsync(2) of a device or pipe may fail with EINVAL/ENOTSUP: nothing to make durable there.
bool fsync_not_applicable(int error_number) {
  return error_number == EINVAL || error_number == ENOTSUP || error_number == EROFS;
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  if (path_.empty()) throw WriteError("cannot write '': empty file name");
  if (is_special_target(path_)) {
    descriptor_ = ::open(path_.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (descriptor_ < 0) fail("open", errno);
    return;
  }
  std::error_code ec;
  if (path_.has_parent_path()) {
    std::filesystem::create_directories(path_.parent_path(), ec);
    if (ec) {
      throw WriteError(
          fmt::format("cannot write '{}': cannot create its folder ({})", path_.string(), ec.message()));
    }
  }
  const std::string host = host_name();
  remove_orphaned_temporaries(path_, host);
  temporary_ = folder_of(path_) / fmt::format(".{}.tmp.{}.{}.{}", path_.filename().string(), host, ::getpid(),
                                              temporary_counter.fetch_add(1));
  descriptor_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (descriptor_ < 0) {
    const int error_number = errno;
    temporary_.clear();  // not ours: never remove it
    fail("create a temporary file beside it", error_number);
  }
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : path_(std::move(other.path_)),
      temporary_(std::move(other.temporary_)),
      descriptor_(std::exchange(other.descriptor_, -1)),
      committed_(std::exchange(other.committed_, true)) {
  other.temporary_.clear();
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (descriptor_ >= 0) ::close(descriptor_);
  descriptor_ = -1;
  if (!temporary_.empty()) ::unlink(temporary_.c_str());
  temporary_.clear();
  committed_ = true;  // nothing more to do, nothing more allowed
}

void AtomicFile::fail(std::string_view what, int error_number) {
  discard();
  throw WriteError(
      fmt::format("cannot write '{}': {} failed: {}", path_.string(), what, std::strerror(error_number)));
}

void AtomicFile::write(std::span<const std::byte> bytes) {
  if (descriptor_ < 0) throw WriteError(fmt::format("cannot write '{}': file is closed", path_.string()));
  const auto* data = reinterpret_cast<const char*>(bytes.data());
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t written = ::write(descriptor_, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      fail("write", errno);
    }
    if (written == 0) fail("write", ENOSPC);  // no progress and no error: treat as a full device
    data += written;
    left -= static_cast<std::size_t>(written);
  }
}

void AtomicFile::write(std::string_view text) {
  write(std::span(reinterpret_cast<const std::byte*>(text.data()), text.size()));
}

void AtomicFile::commit() {
  if (descriptor_ < 0) throw WriteError(fmt::format("cannot write '{}': file is closed", path_.string()));
  if (::fsync(descriptor_) != 0 && !(temporary_.empty() && fsync_not_applicable(errno))) fail("fsync", errno);
  const int descriptor = std::exchange(descriptor_, -1);
  if (::close(descriptor) != 0) fail("close", errno);
  if (temporary_.empty()) {  // written in place
    committed_ = true;
    return;
  }
  if (::rename(temporary_.c_str(), path_.c_str()) != 0) fail("rename of the temporary file", errno);
  temporary_.clear();
  committed_ = true;
  // The rename is durable once the folder's entry is on disk.
  const int folder = ::open(folder_of(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (folder < 0) {
    throw WriteError(fmt::format("cannot write '{}': open of its folder failed: {}", path_.string(),
                                 std::strerror(errno)));
  }
  const bool synced = ::fsync(folder) == 0 || fsync_not_applicable(errno);
  const int sync_error = errno;
  ::close(folder);
  if (!synced) {
    throw WriteError(fmt::format("cannot write '{}': fsync of its folder failed: {}", path_.string(),
                                 std::strerror(sync_error)));
  }
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  AtomicFile file(path);
  file.write(content);
  file.commit();
}

void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> content) {
  AtomicFile file(path);
  file.write(content);
  file.commit();
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(AtomicFile&)>& writer) {
  AtomicFile file(path);
  writer(file);
  file.commit();
}

}  // namespace dem::io
