// The consolidated-state cache; see consolidation_cache.hpp.
#include "dem/rve/consolidation_cache.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <type_traits>

#include "dem/common/binary.hpp"
#include "dem/common/hash.hpp"
#include "dem/io/atomic_file.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION

namespace dem::rve {
namespace {

constexpr std::uint64_t kCacheTag = 0x314e4f43534d4353ull;  // "SCMSCON1"

std::string hex_bytes(const void* data, std::size_t n) {
  std::string text;
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < n; ++k) text += fmt::format("{:02x}", b[k]);
  return text;
}

}  // namespace

std::filesystem::path cache_directory(std::string_view kind) {
  if (const char* d = std::getenv("SSCM_RVE_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "sscm" / kind;
  if (const char* h = std::getenv("HOME"); h && *h)
    return std::filesystem::path(h) / ".cache" / "sscm" / kind;
  return std::filesystem::temp_directory_path() / fmt::format("sscm_{}_cache", kind);
}

std::string consolidation_key(const RunCase& rc, const TargetStage& stage, const std::string& stage_name) {
  // Every field of Numerics is below; a new field changes the size and stops the build here until
  // it is added to the key (a field left out would let two different controls share a state).
  static_assert(sizeof(Numerics) == 160, "Numerics changed: add the new field to consolidation_key");
  static_assert(std::is_trivially_copyable_v<SscmParams>);
  const Numerics& n = rc.numerics;
  const packing::SampleSpec& s = rc.sample;
  std::string key = fmt::format("sscm consolidated state\nversion {}\n", SSCM_VERSION);
  key += fmt::format(
      "sample porosity {:.17g} d_min {:.17g} d_max {:.17g} box {:.17g} {:.17g} {:.17g} seed {} density "
      "{:.17g} "
      "relax {:.17g} {}\n",
      s.porosity, s.d_min_m, s.d_max_m, s.box_m[0], s.box_m[1], s.box_m[2], s.seed, s.density_kg_m3,
      s.relax_tolerance, s.relax_max_steps);
  key += "particle law " + hex_bytes(&rc.particle_law, sizeof rc.particle_law) + "\n";
  key += "wall law " + hex_bytes(&rc.wall_law, sizeof rc.wall_law) + "\n";
  key += fmt::format("history retention {:.17g}\n", rc.history_retention);
  key += fmt::format(
      "numerics safety {:.17g} time_step {} density_scaling {:.17g} mass_scaling_max {:.17g} damping {:.17g} "
      "rate {:.17g} auto {} I {:.17g} "
      "floor {:.17g} unbalanced {:.17g} tolerance {:.17g} max_steps {} breakdown {:.17g} hold {} affine {} "
      "ramp {} skin {:.17g} "
      "threads {} output_every {} failure_check_every {}\n",
      n.time_step_safety, n.time_step ? fmt::format("{:.17g}", *n.time_step) : std::string("estimate"),
      n.density_scaling, n.mass_scaling_max, n.local_damping, n.strain_rate, n.auto_rate,
      n.max_inertial_number, n.auto_rate_stress_floor, n.equilibrium_unbalanced_ratio,
      n.equilibrium_stress_tolerance, n.max_steps_per_stage, n.breakdown_removed_fraction,
      n.hold_after_removal, n.affine_flow, n.wall_ramp_steps, n.skin_fraction, n.threads, n.output_every,
      n.failure_check_every);
  for (int k = 0; k < 3; ++k)
    key += fmt::format("stage axis {} kind {} value {:.17g}\n", k, static_cast<int>(stage.axis[k].kind),
                       stage.axis[k].value);
  key += "stage name " + stage_name + "\n";
  return key;
}

std::filesystem::path consolidation_file(const std::filesystem::path& directory, const std::string& key) {
  return directory / fmt::format("consolidated_run_{:016x}.bin", common::fnv1a(key));
}

std::optional<std::vector<std::byte>> load_consolidated(const std::filesystem::path& file,
                                                        const std::string& key) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) return std::nullopt;
  std::vector<std::byte> bytes(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size())))
    return std::nullopt;
  try {
    common::ByteReader r(bytes);
    r.expect_tag(kCacheTag, "an sscm consolidated-state file");
    if (r.get_string() != key) return std::nullopt;
    const auto state = r.get_bytes();
    r.expect_tag(kCacheTag, "the end of an sscm consolidated-state file");
    if (!r.at_end()) return std::nullopt;
    return std::vector<std::byte>(state.begin(), state.end());
  } catch (const std::runtime_error&) {
    return std::nullopt;  // truncated or foreign: consolidate again
  }
}

void store_consolidated(const std::filesystem::path& file, const std::string& key,
                        std::span<const std::byte> state) {
  common::ByteWriter w;
  w.tag(kCacheTag);
  w.put_string(key);
  w.put_bytes(state);
  w.tag(kCacheTag);
  // Atomic and checked (dem/io/atomic_file.hpp): a full disk leaves no half file or temporary.
  io::write_file_atomically(file, std::span<const std::byte>(w.bytes()));
}

}  // namespace dem::rve
