// The one exception type of the FMI importer. Everything that goes wrong on the importer side
// (a corrupt archive, a bad modelDescription.xml, a missing FMI function, an FMU call that
// returns fmi2Error) throws FmuError; when an FMU instance was involved, the error carries the
// instance's last log lines so that the reason the FMU gave is not lost.
#pragma once
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sscm::importer {

class FmuError : public std::runtime_error {
 public:
  /// `message` says what failed; `log` holds the FMU's last log lines (oldest first), which
  /// what() appends after the message.
  explicit FmuError(const std::string& message, std::vector<std::string> log = {})
      : std::runtime_error(compose(message, log)), message_(message), log_(std::move(log)) {}

  /// The message without the log lines.
  const std::string& message() const noexcept { return message_; }
  /// The FMU's last log lines at the time of the error (may be empty).
  const std::vector<std::string>& log() const noexcept { return log_; }

 private:
  static std::string compose(const std::string& message, const std::vector<std::string>& log) {
    if (log.empty()) return message;
    std::string s = message + "\nlast FMU log lines:";
    for (const auto& line : log) s += "\n  " + line;
    return s;
  }
  std::string message_;
  std::vector<std::string> log_;
};

/// A malformed or unsupported .zip archive (an .fmu is a zip).
class ZipError : public FmuError {
 public:
  using FmuError::FmuError;
};

/// A malformed XML document or a modelDescription.xml that breaks the FMI 2.0 rules.
class ModelDescriptionError : public FmuError {
 public:
  using FmuError::FmuError;
};

}  // namespace sscm::importer
