// Plot scripts of the apps (sscm-rve run, sscm-column), found beside the running executable, never
// in the source tree: the build copies them to <build>/share/sscm and `cmake --install` to
// <prefix>/share/sscm, so every executable in <...>/bin finds them at
//   <folder of /proc/self/exe>/../share/sscm/<script>,
// in the build tree, in an installed tree and in a copy of either moved elsewhere.
// The scripts run under Debian's /usr/bin/python3 (their shebang; matplotlib and h5py from Debian),
// or the python3 on PATH where that is absent, without a shell (no quoting of folder names).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace dem::io {

/// The folder of the data files of the running executable: <its folder>/../share/sscm (made
/// canonical where it exists). Throws std::runtime_error when /proc/self/exe cannot be read.
std::filesystem::path data_dir();

/// What a plot script's own output does on the terminal.
enum class ScriptOutput { shown, stdout_silenced, silenced };

/// Runs `script` (a file name in data_dir()) with `args` under python3 and waits for it.
/// Returns "" when it ran and exited 0, else one line saying why there is no figure: the script
/// (with its full path) is missing, no python3 is found, that python3 cannot import matplotlib,
/// or the script failed (with its exit status).
std::string run_plot_script(std::string_view script, const std::vector<std::string>& args,
                            ScriptOutput output);

}  // namespace dem::io
