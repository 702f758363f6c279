// Tests of the common library (dem/common/): the content hash, the byte streams behind every
// checkpoint and FMU state, and the number form of every parameter message.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/common/binary.hpp"
#include "dem/common/hash.hpp"
#include "dem/common/parameter.hpp"

namespace dem::common {
namespace {

// FNV-1a 64 against the published test vectors of the FNV reference page (Fowler, Noll, Vo), and
// the basis parameter chaining two pieces as one.
TEST(Hash, Fnv1aMatchesTheReferenceVectors) {
  static_assert(fnv1a("") == 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a("foobar"), 0x85944171f73967e8ull);
  EXPECT_EQ(fnv1a("bar", fnv1a("foo")), fnv1a("foobar"));
}

// Everything written reads back bitwise, in order, and the reader ends exactly at the end.
TEST(ByteStream, RoundTripIsBitwise) {
  const double tiny = std::numeric_limits<double>::denorm_min();
  const std::vector<double> values{0.1, -0.0, tiny, std::numeric_limits<double>::infinity(), 1e308};
  ByteWriter w;
  w.tag(0x5353434dull);
  w.put<std::int32_t>(-7);
  w.put_vector(values);
  w.put_string(std::string("a\0b", 3));
  const std::vector<std::byte> blob{std::byte{1}, std::byte{255}};
  w.put_bytes(blob);
  const std::vector<std::byte> bytes = w.take();

  ByteReader r(bytes);
  r.expect_tag(0x5353434dull, "the test tag");
  EXPECT_EQ(r.get<std::int32_t>(), -7);
  const std::vector<double> back = r.get_vector<double>();
  ASSERT_EQ(back.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back[i]), std::bit_cast<std::uint64_t>(values[i])) << i;
  EXPECT_EQ(r.get_string(), std::string("a\0b", 3));
  const auto b = r.get_bytes();
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[1], std::byte{255});
  EXPECT_TRUE(r.at_end());
}

// Every truncation of a stream, and a wrong tag, throws; none reads past the end.
TEST(ByteStream, TruncatedOrForeignStreamsThrow) {
  ByteWriter w;
  w.tag(42);
  w.put_vector(std::vector<double>{1.0, 2.0, 3.0});
  w.put_string("checkpoint");
  const std::vector<std::byte> bytes = w.take();
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    ByteReader r(std::span<const std::byte>(bytes.data(), n));
    EXPECT_THROW(
        {
          r.expect_tag(42, "tag");
          (void)r.get_vector<double>();
          (void)r.get_string();
        },
        std::runtime_error)
        << "length " << n;
  }
  ByteReader foreign(bytes);
  EXPECT_THROW(foreign.expect_tag(43, "another tag"), std::runtime_error);
  // A vector length far beyond the stream is refused before anything is allocated.
  ByteWriter huge;
  huge.put<std::uint64_t>(std::uint64_t{1} << 60);
  const std::vector<std::byte> h = huge.take();
  ByteReader hr(h);
  EXPECT_THROW((void)hr.get_vector<double>(), std::runtime_error);
}

// The sealed blob: it opens to its fields; every single flipped bit of a 61-byte blob (a partial
// last word included) is refused, as damage past the tag; every truncation is refused; the tag
// of the same kind in an earlier version is an older format, a listed legacy tag too, and any
// other tag another kind. Each message is one line and starts with the blob's name.
TEST(SealedBlob, OpensToItsFieldsAndRefusesDamageAndOtherFormats) {
  constexpr std::uint64_t tag = blob_tag("TESTBLB3");
  static_assert(tag == 0x54455354424c4233ull);
  ByteWriter w;
  w.tag(tag);
  w.put<std::int32_t>(-7);
  w.put_string(std::string(41, 's'));  // 8 + 4 + 8 + 41 = 61 bytes before the checksum
  const std::vector<std::byte> bytes = w.take_sealed();
  ASSERT_EQ(bytes.size(), 69u);  // a partial last word before the checksum
  {
    ByteReader r = open_sealed(bytes, tag, "test blob");
    EXPECT_EQ(r.get<std::int32_t>(), -7);
    (void)r.get_string();
    EXPECT_TRUE(r.at_end());
  }
  const auto refusal = [&](const std::vector<std::byte>& b, std::initializer_list<std::uint64_t> older = {}) {
    try {
      (void)open_sealed(b, tag, "test blob", older);
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("test blob: ", 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      return what;
    }
    return std::string("accepted");
  };
  for (std::size_t k = 8; k < bytes.size(); ++k)
    for (int bit = 0; bit < 8; ++bit) {
      auto bad = bytes;
      bad[k] ^= std::byte(1u << bit);
      EXPECT_EQ(refusal(bad), "test blob: damaged (checksum mismatch)") << "byte " << k << " bit " << bit;
    }
  for (std::size_t n = 0; n < bytes.size(); ++n)
    EXPECT_NE(refusal(std::vector<std::byte>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n))),
              "accepted")
        << n << " bytes";
  auto older = bytes;
  const std::uint64_t v2 = blob_tag("TESTBLB2");
  std::memcpy(older.data(), &v2, 8);
  EXPECT_EQ(refusal(older), "test blob: an older format (version 2; this build reads version 3)");
  auto legacy = bytes;
  const std::uint64_t old = 0x1234;
  std::memcpy(legacy.data(), &old, 8);
  EXPECT_NE(refusal(legacy, {old}).find("an older format"), std::string::npos);
  EXPECT_NE(refusal(legacy).find("not one"), std::string::npos);
}

// format_number is the shortest text that reads back as the same double, written as fmt's "{}"
// writes it but with the exponent unpadded; checked on 200,000 random bit patterns and on the
// boundaries of the fixed range (1e-4 and 1e16).
TEST(FormatNumber, ShortestRoundTripInFmtsFormWithAnUnpaddedExponent) {
  auto fmt_form = [](double v) {
    std::string text = fmt::format("{}", v);
    const std::size_t e = text.find('e');
    if (e == std::string::npos) return text;
    std::size_t d = e + 1;
    if (text[d] == '+') text.erase(d, 1);
    if (text[d] == '-') ++d;
    while (d + 1 < text.size() && text[d] == '0') text.erase(d, 1);
    return text;
  };
  std::mt19937_64 rng(7);
  std::vector<double> values{0.0,
                             -0.0,
                             1.0,
                             0.62,
                             -5.0,
                             1e-7,
                             1.5e20,
                             1e-4,
                             9.999e-5,
                             1e15,
                             1e16,
                             9999999999999998.0,
                             123456.0,
                             2147483647.0,
                             2.65,
                             25000.0,
                             std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity()};
  for (int i = 0; i < 200000; ++i) {
    const double v = std::bit_cast<double>(rng());
    if (std::isfinite(v)) values.push_back(v);
    values.push_back(std::ldexp(static_cast<double>(rng() % 100000), static_cast<int>(rng() % 80) - 40));
  }
  for (double v : values) {
    const std::string text = dem::format_number(v);
    ASSERT_EQ(text, fmt_form(v)) << "bits " << std::bit_cast<std::uint64_t>(v);
    if (std::isfinite(v)) {
      double back = 0.0;
      std::from_chars(text.data(), text.data() + text.size(), back);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(v)) << text;
    }
  }
  EXPECT_EQ(dem::format_number(1e-7), "1e-7");
  EXPECT_EQ(dem::format_number(1.5e20), "1.5e20");
  EXPECT_EQ(dem::format_number(0.62), "0.62");
  EXPECT_EQ(dem::describe(Interval{500.0, 25000.0, false, false}), "in [500, 25000]");
  EXPECT_EQ(dem::describe(kPositive), "> 0");
}

}  // namespace
}  // namespace dem::common
