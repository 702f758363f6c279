// Errors in a case file (the TOML input of a run).
//
// Parameters are validated once, where they are built from the case file;
// every rejection is a CaseError whose message states the physical constraint and the value
// given, so that a user can fix the input without reading the code. what() is always one line:
//
//   <file>: <table.key>: <message>
//   cases/lab/phi215/sample.toml: sample.porosity: must be in (0, 0.476); got 0.62
//
// Errors that belong to no key (TOML syntax, unreadable file) leave the key empty and read
// "<file>: <message>".
//
// In dem/io beside the other input readers, so that every layer that reads a case file (the
// lab's dem/config, the column's reservoir/, the point kinds' coupling/points) can; the namespace
// is the case layer's, dem::config.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace dem::config {

class CaseError : public std::runtime_error {
 public:
  // file: the case file as the user named it; key: dotted "table.key" (may be empty);
  // message: what is wrong, with the value given. Line breaks in message are replaced by spaces.
  CaseError(std::string file, std::string key, std::string message)
      : std::runtime_error(compose(file, key, one_line(message))),
        file_(std::move(file)),
        key_(std::move(key)),
        message_(one_line(std::move(message))) {}

  // The case file the error is in.
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  // Dotted key ("sample.porosity"); empty for errors not tied to a key.
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  // The message without the "<file>: <key>: " prefix.
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  static std::string one_line(std::string text) {
    for (char& c : text) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    return text;
  }
  static std::string compose(const std::string& file, const std::string& key, const std::string& message) {
    std::string out = one_line(file);
    out += ": ";
    if (!key.empty()) {
      out += one_line(key);
      out += ": ";
    }
    out += message;
    return out;
  }

  std::string file_;
  std::string key_;
  std::string message_;
};

}  // namespace dem::config
