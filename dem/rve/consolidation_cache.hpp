// The consolidated-state cache of `sscm-rve run`: consolidation is paid once per distinct
// sample. A protocol's first stage brings the generated, force-free sample to the state
// its measurements start from (P_c, the in-situ stresses, the start of cycles); every case of one
// sample, law and numerics that starts from the same state can start from the same saved RVE.
//
// The key is everything the consolidated state depends on, written out as text: the sample (not
// its name), both contact laws (bytewise), the film retention, every numerics field, the stage
// and its name, and the code version (a rebuild from other sources is another version, so any
// change of the code invalidates every entry). A file holds its key and is used only when the key
// matches exactly; the file name is the key's FNV-1a hash. The file is a sealed blob
// (dem/common/binary.hpp, tag "SCMSCON2": key, state, checksum). Location: cache_directory().
#pragma once
#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dem/rve/run_spec.hpp"

namespace dem::rve {

/// The cache folder: $SSCM_RVE_CACHE_DIR if set, else $XDG_CACHE_HOME/sscm/<kind>, else
/// ~/.cache/sscm/<kind>, else <tmp>/sscm_<kind>_cache. kind: "rve_run" (sscm-rve run), "rve_fmu"
/// (the RVE material point of the FMU and the column).
std::filesystem::path cache_directory(std::string_view kind);

/// The key text of the state `rc` reaches at the end of the stage `stage` named `stage_name`.
std::string consolidation_key(const RunCase& rc, const TargetStage& stage, const std::string& stage_name);

/// The file of `key` in `directory`.
std::filesystem::path consolidation_file(const std::filesystem::path& directory, const std::string& key);

/// The saved RVE state of `key` in `file`; nullopt when there is none or the file holds another
/// key (a cache is never trusted further than its key). Throws std::runtime_error with a
/// one-line message naming the file when it is damaged (checksum mismatch), truncated, in an
/// older format or not a cache file: the caller says so and consolidates again.
std::optional<std::vector<std::byte>> load_consolidated(const std::filesystem::path& file,
                                                        const std::string& key);

/// Writes `state` under `key` to `file`, atomically (a temporary file renamed into place). Throws
/// std::runtime_error when it cannot be written.
void store_consolidated(const std::filesystem::path& file, const std::string& key,
                        std::span<const std::byte> state);

}  // namespace dem::rve
