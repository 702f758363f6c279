// Atomic, durable file output: a reader of `path` sees either the previous file or the whole new
// one, never a part, and a full disk or any other write error is an exception naming the file and
// the system's reason, with nothing left behind.
//
// How (POSIX): the content goes to a temporary file in the same folder (".NAME.tmp.HOST.PID.N",
// so the rename cannot cross file systems), every write(2) and the close(2) are checked, the
// file is fsync'ed, renamed over `path`, and the folder is fsync'ed so that the rename itself
// survives a power cut. On any error the temporary is removed and `path` is untouched. A process
// killed while writing leaves its temporary; the next AtomicFile for the same `path` removes the
// temporaries of processes of this host that no longer run.
//
// A target that exists and is not a regular file (a device such as /dev/full or /dev/stdout, a
// FIFO) is written in place, with every write checked: renaming over it would replace the device
// node. There is then nothing atomic to promise, but write errors are still reported.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace dem::io {

// What every AtomicFile failure throws: "cannot write 'PATH': WHAT failed: REASON", one line.
// A std::runtime_error, so callers that do not care which error it was need not know the type.
struct WriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One file being written. Bytes go to the temporary file as they are written; commit() makes
// them the content of `path`. Destroying an AtomicFile that was not committed (an exception on
// the way) removes the temporary, so an interrupted writer leaves the old file as it was.
// Missing parent folders of `path` are created. Move-only. Every method throws WriteError on
// failure, after which the AtomicFile is closed (a later write or commit throws again).
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&&) = delete;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  void write(std::span<const std::byte> bytes);
  void write(std::string_view text);
  // fsync, close, rename into place, fsync the folder. Any later write or commit throws.
  void commit();

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  // The temporary file being written ("" when writing a non-regular target in place).
  [[nodiscard]] const std::filesystem::path& temporary_path() const noexcept { return temporary_; }

 private:
  [[noreturn]] void fail(std::string_view what, int error_number);
  void discard() noexcept;

  std::filesystem::path path_;
  std::filesystem::path temporary_;  // empty: writing `path_` itself (not a regular file)
  int descriptor_ = -1;
  bool committed_ = false;
};

// `content` as the whole of `path`, atomically and durably (AtomicFile).
void write_file_atomically(const std::filesystem::path& path, std::string_view content);
void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> content);
// `writer` fills an AtomicFile, which is then committed; an exception from `writer` leaves
// `path` untouched and propagates.
void write_file_atomically(const std::filesystem::path& path, const std::function<void(AtomicFile&)>& writer);

}  // namespace dem::io
