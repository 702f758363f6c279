// Byte streams for checkpoints and FMU states: values written one field at a time (numbers,
// vectors of plain records, strings), in host byte order (a state restores on the same kind of
// machine: FMI 2.0 states are not portable across platforms either). The reader checks every
// length and throws std::runtime_error on a truncated or foreign stream, never reads past the end.
//
// A sealed blob (take_sealed / open_sealed) is what every state the project writes and reads
// back is: an 8-character tag naming the kind and its format version (the last character,
// "SCSMRVE3": an RVE state, version 3), the fields, and the FNV-1a-64 checksum of everything
// before it (dem/common/hash.hpp, fnv1a_words). open_sealed refuses, with a one-line message that names the
// blob, a stream of another kind, one in an older (or newer) format of the same kind, and one
// whose content does not match its checksum (a flipped byte, a truncated or spliced file).
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "dem/common/hash.hpp"

namespace dem::common {

class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* b = reinterpret_cast<const std::byte*>(&v);
    bytes_.insert(bytes_.end(), b, b + sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    const auto* b = reinterpret_cast<const std::byte*>(v.data());
    bytes_.insert(bytes_.end(), b, b + v.size() * sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    const auto* b = reinterpret_cast<const std::byte*>(s.data());
    bytes_.insert(bytes_.end(), b, b + s.size());
  }
  void put_bytes(std::span<const std::byte> b) {
    put<std::uint64_t>(b.size());
    bytes_.insert(bytes_.end(), b.begin(), b.end());
  }
  /// A 64-bit tag that the reader checks (catches a stream read in the wrong order).
  void tag(std::uint64_t t) { put(t); }
  std::vector<std::byte>& bytes() { return bytes_; }
  std::vector<std::byte> take() { return std::move(bytes_); }
  /// The bytes with the checksum of their content appended (open_sealed checks it). The stream
  /// must have begun with its kind's tag.
  std::vector<std::byte> take_sealed() {
    put(fnv1a_words(bytes_));
    return std::move(bytes_);
  }

 private:
  std::vector<std::byte> bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::byte> bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> get_vector() {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto n = get<std::uint64_t>();
    if (n > (bytes_.size() - pos_) / (sizeof(T) > 0 ? sizeof(T) : 1))
      throw std::runtime_error("state stream truncated (vector length beyond the end)");
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  std::span<const std::byte> get_bytes() {
    const auto n = get<std::uint64_t>();
    need(n);
    auto s = bytes_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  void expect_tag(std::uint64_t t, const char* what) {
    if (get<std::uint64_t>() != t) throw std::runtime_error(std::string("state stream: expected ") + what);
  }
  bool at_end() const { return pos_ == bytes_.size(); }
  std::size_t position() const { return pos_; }

 private:
  void need(std::size_t n) const {
    if (n > bytes_.size() - pos_) throw std::runtime_error("state stream truncated");
  }
  std::span<const std::byte> bytes_;
  std::size_t pos_ = 0;
};

/// The fields of a sealed blob of kind `tag` (take_sealed), after its tag and before its checksum.
/// `what` names the blob in the messages ("RVE state"). Throws std::runtime_error:
/// "<what>: not one (...)" for another kind, "<what>: an older format (version 2; this build
/// reads version 3)", "<what>: damaged (checksum mismatch)", "<what>: truncated". `older`: the
/// tags of this kind's formats that did not follow the naming rule (refused as older formats).
inline ByteReader open_sealed(std::span<const std::byte> bytes, std::uint64_t tag, const std::string& what,
                              std::initializer_list<std::uint64_t> older = {}) {
  constexpr std::size_t frame = 2 * sizeof(std::uint64_t);
  if (bytes.size() < frame)
    throw std::runtime_error(what + ": truncated (" + std::to_string(bytes.size()) + " bytes)");
  std::uint64_t found = 0, sum = 0;
  std::memcpy(&found, bytes.data(), sizeof found);
  std::memcpy(&sum, bytes.data() + bytes.size() - sizeof sum, sizeof sum);
  for (std::uint64_t old : older)
    if (found == old)
      throw std::runtime_error(what + ": an older format (without a checksum); this build reads version " +
                               std::string(1, static_cast<char>(tag & 0xff)));
  if (found != tag) {
    // The same kind (the first seven characters) in another version: the last character.
    if ((found >> 8) == (tag >> 8)) {
      const char was = static_cast<char>(found & 0xff), is = static_cast<char>(tag & 0xff);
      throw std::runtime_error(what + ": " + (was < is ? "an older" : "a newer") + " format (version " +
                               std::string(1, was) + "; this build reads version " + std::string(1, is) +
                               ")");
    }
    throw std::runtime_error(what + ": not one (its first bytes are another kind's tag)");
  }
  if (fnv1a_words(bytes.first(bytes.size() - sizeof sum)) != sum)
    throw std::runtime_error(what + ": damaged (checksum mismatch)");
  return ByteReader(bytes.subspan(sizeof found, bytes.size() - frame));
}

/// An 8-character tag as the 64-bit number ByteWriter::tag writes ("SCSMRVE3": the kind in the
/// first seven characters, the format version in the last).
constexpr std::uint64_t blob_tag(const char (&name)[9]) {
  std::uint64_t t = 0;
  for (int k = 0; k < 8; ++k) t = (t << 8) | static_cast<unsigned char>(name[k]);
  return t;
}

}  // namespace dem::common
