// A minimal ordered JSON object writer for summary.json files: numbers, strings, booleans,
// and nested objects/arrays of numbers. Non-finite numbers are written as null (JSON has no
// NaN), so a reader never sees an invalid file.
#pragma once
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dem::io {

class JsonObject {
 public:
  JsonObject& add(std::string_view key, double v) { return raw(key, number(v)); }
  JsonObject& add(std::string_view key, std::int64_t v) { return raw(key, std::to_string(v)); }
  JsonObject& add(std::string_view key, int v) { return raw(key, std::to_string(v)); }
  JsonObject& add(std::string_view key, std::uint64_t v) { return raw(key, std::to_string(v)); }
  JsonObject& add(std::string_view key, bool v) { return raw(key, v ? "true" : "false"); }
  JsonObject& add(std::string_view key, const char* v) { return raw(key, quote(v)); }
  JsonObject& add(std::string_view key, const std::string& v) { return raw(key, quote(v)); }
  JsonObject& add(std::string_view key, const std::vector<double>& v) {
    std::string s = "[";
    for (std::size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + number(v[k]);
    return raw(key, s + "]");
  }
  JsonObject& add(std::string_view key, const JsonObject& o) { return raw(key, o.str(1)); }

  std::string str(int indent = 0) const {
    const std::string pad(2 * (indent + 1), ' '), end_pad(2 * indent, ' ');
    std::string s = "{\n";
    for (std::size_t k = 0; k < items_.size(); ++k)
      s += pad + quote(items_[k].first) + ": " + items_[k].second + (k + 1 < items_.size() ? ",\n" : "\n");
    return s + end_pad + "}";
  }
  void write(const std::filesystem::path& path) const {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    std::ofstream f(path);
    f << str() << "\n";
    if (!f) throw std::runtime_error("cannot write " + path.string());
  }

  static std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream o;
    o.precision(12);
    o << v;
    return o.str();
  }
  static std::string quote(std::string_view s) {
    std::string q = "\"";
    for (char ch : s) {
      if (ch == '"' || ch == '\\') q += '\\';
      if (ch == '\n') { q += "\\n"; continue; }
      q += ch;
    }
    return q + "\"";
  }

 private:
  JsonObject& raw(std::string_view key, std::string value) {
    items_.emplace_back(std::string(key), std::move(value));
    return *this;
  }
  std::vector<std::pair<std::string, std::string>> items_;
};

}  // namespace dem::io
