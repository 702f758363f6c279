// The column checkpoint in HDF5; see checkpoint.hpp.
#include "reservoir/checkpoint.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <stdexcept>

#include "sscm_version.hpp"  // SSCM_VERSION

namespace sscm::reservoir {

void write_checkpoint(const std::filesystem::path& folder, int rank, const ColumnCase& c,
                      const ColumnState& state, const ClassStates& classes,
                      const std::vector<StepRecord>& records,
                      const std::vector<std::vector<std::byte>>& point_bytes) {
  if (rank != 0) return;
  const auto path = folder / "checkpoint.h5";
  const auto tmp = folder / fmt::format("checkpoint.h5.tmp{}", ::getpid());
  {
    dem::io::H5File f(tmp);
    f.write_attribute("/", "case_text", c.text);
    f.write_attribute("/", "version", std::string_view(SSCM_VERSION));
    f.write_attribute("/", "steps_done", static_cast<std::int64_t>(state.steps_done));
    f.write_attribute("/", "next_planned", static_cast<std::int64_t>(state.next_planned));
    f.write_attribute("/", "day_committed", state.day);
    f.write_attribute("/", "newton_iterations", static_cast<std::int64_t>(state.newton_iterations));
    f.write_array("/", "u", state.u_m, {}, "m");
    f.write_array("/", "du_last",
                  state.du_last_m.empty() ? std::vector<double>(state.u_m.size(), 0.0) : state.du_last_m, {},
                  "m");
    f.write_attribute("/", "last_dp_Pa", state.last_dp_Pa);
    f.write_array("/", "class_sigma0", classes.sigma0_Pa, {}, "Pa");
    f.write_array("/", "class_sigma_h0", classes.sigma_h0_Pa, {}, "Pa");
    f.write_array("/", "class_tangent", classes.tangent_Pa, {}, "Pa");
    f.write_array("/", "class_offset_tangent", classes.offset_tangent_Pa, {}, "Pa");
    const std::size_t cells = state.u_m.size() - 1;
    write_records(f, "/records", records, cells, classes.sigma0_Pa.size());
    for (std::size_t k = 0; k < point_bytes.size(); ++k)
      f.write_bytes("/points", fmt::format("{:06d}", k), point_bytes[k]);
    f.close();
  }
  std::filesystem::rename(tmp, path);
}

Checkpoint read_checkpoint(const std::filesystem::path& path, const ColumnCase& c, std::size_t cells,
                           std::size_t classes, const std::vector<int>& wanted_classes) {
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error(fmt::format("--restart: no checkpoint at {}", path.string()));
  const auto f = dem::io::H5File::open_read(path);
  if (f.read_string_attribute("/", "case_text") != c.text)
    throw std::runtime_error(fmt::format("--restart: {} was written for another case file", path.string()));
  Checkpoint k;
  k.state.steps_done = static_cast<int>(f.read_int64_attribute("/", "steps_done"));
  k.state.next_planned = static_cast<std::size_t>(f.read_int64_attribute("/", "next_planned"));
  k.state.day = f.read_double_attribute("/", "day_committed");
  k.state.newton_iterations = static_cast<long>(f.read_int64_attribute("/", "newton_iterations"));
  k.state.u_m = f.read_doubles("/u");
  k.state.du_last_m = f.read_doubles("/du_last");
  k.state.last_dp_Pa = f.read_double_attribute("/", "last_dp_Pa");
  k.classes.sigma0_Pa = f.read_doubles("/class_sigma0");
  k.classes.sigma_h0_Pa = f.read_doubles("/class_sigma_h0");
  k.classes.tangent_Pa = f.read_doubles("/class_tangent");
  if (!f.exists("/class_offset_tangent"))
    throw std::runtime_error(
        fmt::format("--restart: {} has an older format (no /class_offset_tangent, the fixed tangent of a "
                    "class's offsets); run the case from its start",
                    path.string()));
  k.classes.offset_tangent_Pa = f.read_doubles("/class_offset_tangent");
  k.records = read_records(f, "/records", cells, classes);
  for (int cls : wanted_classes) k.point_bytes.push_back(f.read_bytes(fmt::format("/points/{:06d}", cls)));
  return k;
}

}  // namespace sscm::reservoir
