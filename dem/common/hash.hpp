// 64-bit FNV-1a over bytes: the content hash behind cache file names and FMU guids. Not
// cryptographic; collisions are harmless there because the full key text is stored and compared.
#pragma once
#include <cstdint>
#include <string_view>

namespace dem::common {

inline constexpr std::uint64_t fnv1a_offset_basis = 0xcbf29ce484222325ull;

/// FNV-1a of s, starting from basis h (the standard offset basis by default).
constexpr std::uint64_t fnv1a(std::string_view s, std::uint64_t h = fnv1a_offset_basis) {
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

}  // namespace dem::common
