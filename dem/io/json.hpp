// An ordered JSON object for summary.json files, written by nlohmann-json: numbers, strings,
// booleans, arrays of numbers and nested objects, keys in the order they were added.
//   - Every finite double is written in a form that reads back to the same double, bitwise
//     (nlohmann's Grisu2: at most 17 significant digits, nearly always the shortest; 0.1 stays
//     0.1, -0.0 stays -0.0, denormals and the largest double survive).
//   - Non-finite doubles (NaN, +-inf) are written as null: JSON has no such numbers, and a reader
//     sees an absent value rather than an invalid file.
//   - Strings are escaped as JSON requires (quotes, backslash, every control character);
//     UTF-8 is written as is, and bytes that are not valid UTF-8 become U+FFFD, so the output is
//     always valid JSON.
// A key added twice keeps its first position and takes the last value.
#pragma once
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dem/io/atomic_file.hpp"

namespace dem::io {

class JsonObject {
 public:
  JsonObject& add(std::string_view key, double v) { return set(key, number(v)); }
  JsonObject& add(std::string_view key, std::int64_t v) { return set(key, v); }
  JsonObject& add(std::string_view key, int v) { return set(key, v); }
  JsonObject& add(std::string_view key, std::uint64_t v) { return set(key, v); }
  JsonObject& add(std::string_view key, bool v) { return set(key, v); }
  JsonObject& add(std::string_view key, const char* v) { return set(key, std::string(v)); }
  JsonObject& add(std::string_view key, const std::string& v) { return set(key, v); }
  JsonObject& add(std::string_view key, const std::vector<double>& v) {
    nlohmann::ordered_json array = nlohmann::ordered_json::array();
    for (double x : v) array.push_back(number(x));
    return set(key, std::move(array));
  }
  JsonObject& add(std::string_view key, const JsonObject& o) { return set(key, o.value_); }

  /// The object as JSON text, indented by two spaces per level, without a trailing newline.
  std::string str() const {
    return value_.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  }
  /// Writes str() and a newline to `path`, creating its folder, atomically and durably
  /// (atomic_file.hpp); throws std::runtime_error naming the file and the reason when it cannot
  /// be written.
  void write(const std::filesystem::path& path) const { write_file_atomically(path, str() + "\n"); }
  /// The object as nlohmann-json holds it (for readers and tests).
  const nlohmann::ordered_json& json() const { return value_; }

 private:
  // A double as JSON: the number itself, or null when it is not finite.
  static nlohmann::ordered_json number(double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  }
  JsonObject& set(std::string_view key, nlohmann::ordered_json v) {
    value_[std::string(key)] = std::move(v);
    return *this;
  }
  nlohmann::ordered_json value_ = nlohmann::ordered_json::object();
};

}  // namespace dem::io
