// The column checkpoint in HDF5; see checkpoint.hpp.
#include "reservoir/checkpoint.hpp"

#include <fmt/format.h>

#include <sstream>
#include <stdexcept>

#include "sscm_version.hpp"  // SSCM_VERSION

namespace sscm::reservoir {
namespace {

// The layout this build writes and reads: every dataset with its checksum, the root attributes
// with one over all of them, the input files' checksums.
constexpr std::int64_t kFormat = 3;

// A refusal of read_checkpoint, passed through as it is (its message is already the line).
struct Refusal : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The root attributes of a checkpoint, as written and read.
struct RootAttributes {
  std::int64_t format = kFormat;
  std::string case_text, version, input_files;
  std::int64_t steps_done = 0, next_planned = 0, newton_iterations = 0;
  double day_committed = 0.0, last_dp_Pa = 0.0, prev_dp_Pa = 0.0;

  [[nodiscard]] std::string checksum() const {
    return ContentHash()
        .add(format)
        .add(case_text)
        .add(version)
        .add(input_files)
        .add(steps_done)
        .add(next_planned)
        .add(newton_iterations)
        .add(day_committed)
        .add(last_dp_Pa)
        .add(prev_dp_Pa)
        .hex();
  }
};

// The input files as one attribute: a line "role<TAB>checksum<TAB>path" per file.
std::string input_files_text(const std::vector<InputFile>& inputs) {
  std::string text;
  for (const InputFile& in : inputs)
    text += fmt::format("{}\t{}\t{}\n", in.role, in.checksum, in.path.string());
  return text;
}

// The stored checksum of `role` ("" when the checkpoint names no such file).
std::string stored_input_checksum(const std::string& text, const std::string& role) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos || line.substr(0, tab) != role) continue;
    const auto tab2 = line.find('\t', tab + 1);
    return line.substr(tab + 1, tab2 == std::string::npos ? std::string::npos : tab2 - tab - 1);
  }
  return {};
}

Checkpoint read_checked(const dem::io::H5File& f, const ColumnCase& c, const std::vector<InputFile>& inputs,
                        std::size_t cells, std::size_t classes, const std::vector<int>& wanted_classes) {
  const std::string name = f.path().string();
  if (!f.exists("/") || !f.exists("/u"))
    throw Refusal(fmt::format("--restart: {} is not a column checkpoint", name));
  RootAttributes a;
  try {
    a.format = f.read_int64_attribute("/", "format");
  } catch (const std::exception&) {
    throw Refusal(
        fmt::format("--restart: {} has an older format (no checksums); run the case from its start", name));
  }
  if (a.format != kFormat)
    throw Refusal(
        fmt::format("--restart: {} has format {}; this build reads format {}", name, a.format, kFormat));
  a.case_text = f.read_string_attribute("/", "case_text");
  a.version = f.read_string_attribute("/", "version");
  a.input_files = f.read_string_attribute("/", "input_files");
  a.steps_done = f.read_int64_attribute("/", "steps_done");
  a.next_planned = f.read_int64_attribute("/", "next_planned");
  a.newton_iterations = f.read_int64_attribute("/", "newton_iterations");
  a.day_committed = f.read_double_attribute("/", "day_committed");
  a.last_dp_Pa = f.read_double_attribute("/", "last_dp_Pa");
  a.prev_dp_Pa = f.read_double_attribute("/", "prev_dp_Pa");
  if (const std::string stored = f.read_string_attribute("/", "attributes_fnv1a64"); stored != a.checksum())
    throw Refusal(
        fmt::format("--restart: {}: the root attributes do not match their checksum (stored {}, "
                    "content {}): the file is damaged",
                    name, stored, a.checksum()));
  if (a.case_text != c.text)
    throw Refusal(fmt::format("--restart: {} was written for another case file", name));
  for (const InputFile& in : inputs) {
    const std::string stored = stored_input_checksum(a.input_files, in.role);
    if (stored != in.checksum)
      throw Refusal(
          fmt::format("--restart: {}: the {} {} has changed since the checkpoint was written "
                      "(checksum {}, now {}); restore it or run the case from its start",
                      name, in.role, in.path.string(), stored.empty() ? "none" : stored, in.checksum));
  }
  Checkpoint k;
  k.state.steps_done = static_cast<int>(a.steps_done);
  k.state.next_planned = static_cast<std::size_t>(a.next_planned);
  k.state.day = a.day_committed;
  k.state.newton_iterations = static_cast<long>(a.newton_iterations);
  k.state.last_dp_Pa = a.last_dp_Pa;
  k.state.prev_dp_Pa = a.prev_dp_Pa;
  k.state.u_m = read_checked_doubles(f, "/u");
  k.state.du_last_m = read_checked_doubles(f, "/du_last");
  k.state.du_prev_m = read_checked_doubles(f, "/du_prev");
  k.classes.sigma0_Pa = read_checked_doubles(f, "/class_sigma0");
  k.classes.sigma_h0_Pa = read_checked_doubles(f, "/class_sigma_h0");
  k.classes.tangent_Pa = read_checked_doubles(f, "/class_tangent");
  k.classes.offset_tangent_Pa = read_checked_doubles(f, "/class_offset_tangent");
  // Checksums held, the case is the same: sizes that differ are a bug, but one line all the same.
  auto expect = [&](const char* what, std::size_t got, std::size_t want) {
    if (got != want)
      throw Refusal(fmt::format("--restart: {}: {} holds {} values; the case has {}", name, what, got, want));
  };
  expect("/u", k.state.u_m.size(), cells + 1);
  expect("/du_last", k.state.du_last_m.size(), cells + 1);
  expect("/du_prev", k.state.du_prev_m.size(), cells + 1);
  expect("/class_sigma0", k.classes.sigma0_Pa.size(), classes);
  expect("/class_sigma_h0", k.classes.sigma_h0_Pa.size(), classes);
  expect("/class_tangent", k.classes.tangent_Pa.size(), classes);
  expect("/class_offset_tangent", k.classes.offset_tangent_Pa.size(), classes);
  k.records = read_records(f, "/records", cells, classes);
  if (k.records.empty()) throw Refusal(fmt::format("--restart: {}: /records holds no step", name));
  for (int cls : wanted_classes)
    k.point_bytes.push_back(read_checked_bytes(f, fmt::format("/points/{:06d}", cls)));
  return k;
}

}  // namespace

void write_checkpoint(const std::filesystem::path& folder, const ColumnCase& c,
                      const std::vector<InputFile>& inputs, const ColumnState& state,
                      const ClassStates& classes, const std::vector<StepRecord>& records,
                      const std::vector<std::vector<std::byte>>& point_bytes) {
  auto f = dem::io::H5File::create_atomic(folder / "checkpoint.h5");
  RootAttributes a;
  a.case_text = c.text;
  a.version = SSCM_VERSION;
  a.input_files = input_files_text(inputs);
  a.steps_done = state.steps_done;
  a.next_planned = static_cast<std::int64_t>(state.next_planned);
  a.newton_iterations = state.newton_iterations;
  a.day_committed = state.day;
  a.last_dp_Pa = state.last_dp_Pa;
  a.prev_dp_Pa = state.prev_dp_Pa;
  f.write_attribute("/", "format", a.format);
  f.write_attribute("/", "case_text", a.case_text);
  f.write_attribute("/", "version", a.version);
  f.write_attribute("/", "input_files", a.input_files);
  f.write_attribute("/", "steps_done", a.steps_done);
  f.write_attribute("/", "next_planned", a.next_planned);
  f.write_attribute("/", "newton_iterations", a.newton_iterations);
  f.write_attribute("/", "day_committed", a.day_committed);
  f.write_attribute("/", "last_dp_Pa", a.last_dp_Pa);
  f.write_attribute("/", "prev_dp_Pa", a.prev_dp_Pa);
  f.write_attribute("/", "attributes_fnv1a64", a.checksum());
  write_checked(f, "/", "u", state.u_m, {}, "m");
  write_checked(f, "/", "du_last",
                state.du_last_m.empty() ? std::vector<double>(state.u_m.size(), 0.0) : state.du_last_m, {},
                "m");
  write_checked(f, "/", "du_prev",
                state.du_prev_m.empty() ? std::vector<double>(state.u_m.size(), 0.0) : state.du_prev_m, {},
                "m");
  write_checked(f, "/", "class_sigma0", classes.sigma0_Pa, {}, "Pa");
  write_checked(f, "/", "class_sigma_h0", classes.sigma_h0_Pa, {}, "Pa");
  write_checked(f, "/", "class_tangent", classes.tangent_Pa, {}, "Pa");
  write_checked(f, "/", "class_offset_tangent", classes.offset_tangent_Pa, {}, "Pa");
  const std::size_t cells = state.u_m.size() - 1;
  write_records(f, "/records", records, cells, classes.sigma0_Pa.size());
  for (std::size_t k = 0; k < point_bytes.size(); ++k)
    write_checked(f, "/points", fmt::format("{:06d}", k), point_bytes[k]);
  f.close();
}

Checkpoint read_checkpoint(const std::filesystem::path& path, const ColumnCase& c,
                           const std::vector<InputFile>& inputs, std::size_t cells, std::size_t classes,
                           const std::vector<int>& wanted_classes) {
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error(fmt::format("--restart: no checkpoint at {}", path.string()));
  try {
    const auto f = dem::io::H5File::open_read(path);
    return read_checked(f, c, inputs, cells, classes, wanted_classes);
  } catch (const Refusal&) {
    throw;
  } catch (const DamagedFile& e) {
    throw std::runtime_error(fmt::format("--restart: {}", e.what()));
  } catch (const std::exception& e) {
    // HDF5 could not read its own structure (a damaged header, a compressed chunk that does not
    // inflate): one line all the same.
    throw std::runtime_error(
        fmt::format("--restart: {} cannot be read (the file is damaged): {}", path.string(), e.what()));
  }
}

}  // namespace sscm::reservoir
