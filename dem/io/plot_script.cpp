// Plot scripts beside the executable; see plot_script.hpp.
#include "dem/io/plot_script.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <system_error>

extern char** environ;

namespace dem::io {
namespace {

namespace fs = std::filesystem;

// Where data files lie relative to the folder of the executables (bin/ -> share/sscm/).
constexpr std::string_view kDataFromExecutable = "../share/sscm";

bool executable(const fs::path& f) { return ::access(f.c_str(), X_OK) == 0 && !fs::is_directory(f); }

// Debian's interpreter first (the scripts' shebang), else the first python3 on PATH.
std::optional<fs::path> find_python() {
  const fs::path debian = "/usr/bin/python3";
  if (executable(debian)) return debian;
  const char* path = std::getenv("PATH");
  std::string_view dirs = path ? path : "";
  while (!dirs.empty()) {
    const std::size_t colon = dirs.find(':');
    const std::string_view dir = dirs.substr(0, colon);
    if (!dir.empty() && executable(fs::path(dir) / "python3")) return fs::path(dir) / "python3";
    dirs = colon == std::string_view::npos ? std::string_view{} : dirs.substr(colon + 1);
  }
  return std::nullopt;
}

// Runs `program` with `args` (argv[1...]) and waits; its exit status, or -1 when it could not be
// started or did not exit normally.
int run_program(const fs::path& program, const std::vector<std::string>& args, ScriptOutput output) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (output != ScriptOutput::shown)
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  if (output == ScriptOutput::silenced)
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  std::vector<std::string> words{program.string()};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

fs::path data_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot read /proc/self/exe: " + ec.message());
  const fs::path dir = exe.parent_path() / kDataFromExecutable;
  const fs::path canonical = fs::weakly_canonical(dir, ec);
  return ec ? dir.lexically_normal() : canonical;
}

std::string run_plot_script(std::string_view script, const std::vector<std::string>& args,
                            ScriptOutput output) {
  const fs::path file = data_dir() / script;
  if (!fs::is_regular_file(file)) return fmt::format("no figure: plot script {} not found", file.string());
  const std::optional<fs::path> python = find_python();
  if (!python) return "no figure: no python3 (neither /usr/bin/python3 nor one on PATH)";
  if (run_program(*python, {"-c", "import matplotlib"}, ScriptOutput::silenced) != 0)
    return fmt::format("no figure: {} cannot import matplotlib (Debian package python3-matplotlib)",
                       python->string());
  std::vector<std::string> words{file.string()};
  words.insert(words.end(), args.begin(), args.end());
  const int status = run_program(*python, words, output);
  if (status != 0)
    return fmt::format("no figure: {} {} failed (exit status {})", python->string(), file.string(), status);
  return {};
}

}  // namespace dem::io
