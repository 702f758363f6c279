// 64-bit FNV-1a over bytes: the content hash behind cache file names and FMU guids; and its
// form over 64-bit words, the checksum inside every state blob (dem/common/binary.hpp,
// ByteWriter::take_sealed), eight times faster on the 0.1-1 MB states of a sample (one multiply
// per word: 0.06 ms for the 140 kB state of a 190-grain sample, where the bytewise form takes
// 0.47 ms). Not cryptographic: they catch damage (a flipped byte, a truncated or spliced file),
// not tampering; where a hash names a file, the full key text is stored beside it and compared.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>

namespace dem::common {

inline constexpr std::uint64_t fnv1a_offset_basis = 0xcbf29ce484222325ull;
inline constexpr std::uint64_t fnv1a_prime = 0x100000001b3ull;

/// FNV-1a of s, starting from basis h (the standard offset basis by default).
constexpr std::uint64_t fnv1a(std::string_view s, std::uint64_t h = fnv1a_offset_basis) {
  for (unsigned char c : s) h = (h ^ c) * fnv1a_prime;
  return h;
}

/// FNV-1a of raw bytes, starting from basis h.
inline std::uint64_t fnv1a(std::span<const std::byte> bytes, std::uint64_t h = fnv1a_offset_basis) {
  for (std::byte b : bytes) h = (h ^ static_cast<std::uint64_t>(b)) * fnv1a_prime;
  return h;
}

/// FNV-1a over the 64-bit words of `bytes` (host order), the last partial word zero-padded, and
/// the length mixed in last: any single flipped bit changes the result.
inline std::uint64_t fnv1a_words(std::span<const std::byte> bytes) {
  std::uint64_t h = fnv1a_offset_basis;
  const std::size_t whole = bytes.size() / 8 * 8;
  for (std::size_t k = 0; k < whole; k += 8) {
    std::uint64_t w;
    std::memcpy(&w, bytes.data() + k, 8);
    h = (h ^ w) * fnv1a_prime;
  }
  if (whole < bytes.size()) {
    std::uint64_t w = 0;
    std::memcpy(&w, bytes.data() + whole, bytes.size() - whole);
    h = (h ^ w) * fnv1a_prime;
  }
  return (h ^ static_cast<std::uint64_t>(bytes.size())) * fnv1a_prime;
}

}  // namespace dem::common
