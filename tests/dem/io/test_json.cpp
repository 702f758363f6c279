// Tests of the summary.json writer (dem/io/json.hpp, nlohmann-json underneath): strings with
// control characters, quotes, backslashes and non-ASCII UTF-8 come back unchanged; doubles come
// back bitwise equal (shortest round-trip form); non-finite doubles become null; the output is
// always valid JSON (parsed by nlohmann's strict RFC 8259 parser, and scanned for raw control
// bytes, which JSON forbids inside strings).
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "dem/io/json.hpp"

namespace dem::io {
namespace {

namespace fs = std::filesystem;

// Writes `o` with write() into a fresh file and returns the text.
std::string written(const JsonObject& o, const std::string& name) {
  const fs::path file =
      fs::temp_directory_path() / ("sscm_json_" + name + "_" + std::to_string(::getpid())) / "summary.json";
  o.write(file);
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  fs::remove_all(file.parent_path());
  return text.str();
}

// The key of the k-th value ("s3", "v12"); appended rather than written "s" + to_string(k),
// which trips GCC 12's false -Wrestrict warning.
std::string key(const char* prefix, std::size_t k) {
  std::string name = prefix;
  name += std::to_string(k);
  return name;
}

// JSON allows no byte below 0x20 inside a string; outside strings the writer's only ones are
// the newlines of the indentation. So any such byte other than '\n' means an invalid file.
void expect_no_raw_control_bytes(const std::string& text) {
  for (std::size_t k = 0; k < text.size(); ++k) {
    const auto byte = static_cast<unsigned char>(text[k]);
    EXPECT_FALSE(byte < 0x20 && byte != '\n') << "raw byte " << int(byte) << " at offset " << k;
  }
}

TEST(Json, ControlCharactersQuotesAndUtf8RoundTrip) {
  const std::vector<std::string> strings = {"tab\there",
                                            "carriage\rreturn",
                                            "line\nfeed",
                                            std::string("nul\0byte", 8),
                                            "\x01",
                                            "\x1f",
                                            "\b\f",
                                            "del\x7f",
                                            "\"quoted\"",
                                            "back\\slash",
                                            "\\\"\\n literal",
                                            "/solidus/",
                                            "caf\xC3\xA9",
                                            "\xE2\x82\xAC 12",
                                            "\xF0\x9D\x84\x9E",
                                            "\xE2\x80\xB0 per mille",
                                            "",
                                            "plain"};
  JsonObject o;
  for (std::size_t k = 0; k < strings.size(); ++k) o.add(key("s", k), strings[k]);
  o.add(std::string_view("key\twith\x01 controls \"and\" \\ caf\xC3\xA9"), "value");
  o.add("c_string", "a\tb");

  const std::string text = written(o, "strings");
  expect_no_raw_control_bytes(text);
  const nlohmann::json back = nlohmann::json::parse(text);  // throws on invalid JSON
  for (std::size_t k = 0; k < strings.size(); ++k)
    EXPECT_EQ(back.at(key("s", k)).get<std::string>(), strings[k]) << "string " << k;
  EXPECT_EQ(back.at("key\twith\x01 controls \"and\" \\ caf\xC3\xA9").get<std::string>(), "value");
  EXPECT_EQ(back.at("c_string").get<std::string>(), "a\tb");
}

// Bytes that are not UTF-8 (a path from a Latin-1 file system, say) are replaced by U+FFFD
// rather than making the file invalid or throwing.
TEST(Json, InvalidUtf8BecomesTheReplacementCharacter) {
  JsonObject o;
  o.add("case_file", std::string("/data/caf\xE9.toml"));
  const std::string text = written(o, "invalid_utf8");
  const nlohmann::json back = nlohmann::json::parse(text);
  EXPECT_EQ(back.at("case_file").get<std::string>(), "/data/caf\xEF\xBF\xBD.toml");
}

// Doubles that a fixed number of significant digits would lose (1/3, 0.1, 0.1 + 0.2), the
// extremes (largest, smallest normal, smallest denormal), a denormal, -0.0 (sign bit only)
// and integers beyond 2^53: each written and read back is the same 64-bit pattern, alone and
// inside an array.
TEST(Json, DoublesRoundTripBitwise) {
  const std::vector<double> values = {1.0 / 3.0,
                                      0.1,
                                      0.1 + 0.2,
                                      1e-300,
                                      std::numeric_limits<double>::denorm_min(),
                                      2.5e-310,
                                      std::numeric_limits<double>::min(),
                                      std::numeric_limits<double>::max(),
                                      std::numeric_limits<double>::lowest(),
                                      -0.0,
                                      0.0,
                                      1.0,
                                      9007199254740993.0,
                                      1e22,
                                      3.141592653589793,
                                      -2.718281828459045e-7,
                                      35.000000000000007};
  JsonObject o;
  for (std::size_t k = 0; k < values.size(); ++k) o.add(key("v", k), values[k]);
  o.add("array", values);

  const nlohmann::json back = nlohmann::json::parse(written(o, "doubles"));
  const std::vector<double> array = back.at("array").get<std::vector<double>>();
  ASSERT_EQ(array.size(), values.size());
  for (std::size_t k = 0; k < values.size(); ++k) {
    const auto bits = std::bit_cast<std::uint64_t>(values[k]);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.at(key("v", k)).get<double>()), bits)
        << "value " << k << " = " << values[k];
    EXPECT_EQ(std::bit_cast<std::uint64_t>(array[k]), bits) << "array element " << k;
  }
  EXPECT_TRUE(std::signbit(back.at("v9").get<double>()));  // -0.0 kept its sign
}

// NaN and infinities have no JSON form: they are written as null, alone and in arrays, and the
// file stays valid.
TEST(Json, NonFiniteDoublesBecomeNull) {
  JsonObject o;
  o.add("nan", std::nan(""))
      .add("inf", std::numeric_limits<double>::infinity())
      .add("minus_inf", -std::numeric_limits<double>::infinity())
      .add("array", std::vector<double>{1.5, std::nan(""), -std::numeric_limits<double>::infinity()});
  const nlohmann::json back = nlohmann::json::parse(written(o, "non_finite"));
  EXPECT_TRUE(back.at("nan").is_null());
  EXPECT_TRUE(back.at("inf").is_null());
  EXPECT_TRUE(back.at("minus_inf").is_null());
  ASSERT_EQ(back.at("array").size(), 3u);
  EXPECT_EQ(back.at("array")[0].get<double>(), 1.5);
  EXPECT_TRUE(back.at("array")[1].is_null());
  EXPECT_TRUE(back.at("array")[2].is_null());
}

// Integers keep their exact value (no detour through double), booleans and nested objects
// their form, keys the order they were added in; a key added twice keeps its place and takes
// the last value. The layout stays the old writer's ("key": value, one space), which a shell
// one-liner may grep for.
TEST(Json, IntegersNestingAndKeyOrder) {
  JsonObject inner;
  inner.add("z", 1).add("a", 2);
  JsonObject o;
  o.add("ranks", 2)
      .add("int64_min", std::numeric_limits<std::int64_t>::min())
      .add("int64_max", std::numeric_limits<std::int64_t>::max())
      .add("uint64_max", std::numeric_limits<std::uint64_t>::max())
      .add("flag", true)
      .add("inner", inner)
      .add("ranks", 3);
  const std::string text = o.str();
  EXPECT_NE(text.find("\"ranks\": 3"), std::string::npos) << text;
  const nlohmann::ordered_json back = nlohmann::ordered_json::parse(text);
  EXPECT_EQ(back.at("int64_min").get<std::int64_t>(), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(back.at("int64_max").get<std::int64_t>(), std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(back.at("uint64_max").get<std::uint64_t>(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(back.at("flag").get<bool>(), true);
  std::vector<std::string> keys, inner_keys;
  for (const auto& [key, value] : back.items()) keys.push_back(key);
  for (const auto& [key, value] : back.at("inner").items()) inner_keys.push_back(key);
  EXPECT_EQ(keys,
            (std::vector<std::string>{"ranks", "int64_min", "int64_max", "uint64_max", "flag", "inner"}));
  EXPECT_EQ(inner_keys, (std::vector<std::string>{"z", "a"}));
  EXPECT_EQ(back.at("ranks").get<int>(), 3);
}

}  // namespace
}  // namespace dem::io
