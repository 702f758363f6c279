// check_json_files ROOT...: every file called summary.json under the given folders must be
// valid JSON (RFC 8259, checked by nlohmann-json's strict parser: no raw control characters in
// strings, no NaN or Infinity, no comments, no trailing content). Prints one line per file;
// exits 1 when a file does not parse or when there is none at all (so the check cannot pass
// by looking at nothing), 0 otherwise. Run by CTest after the tests that write summary.json.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  int files = 0, invalid = 0;
  for (int a = 1; a < argc; ++a) {
    std::error_code ec;
    for (fs::recursive_directory_iterator it(argv[a], fs::directory_options::skip_permission_denied, ec), end;
         !ec && it != end; it.increment(ec)) {
      if (!it->is_regular_file() || it->path().filename() != "summary.json") continue;
      ++files;
      std::ifstream in(it->path(), std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      try {
        const nlohmann::json j = nlohmann::json::parse(text.str());
        if (!j.is_object()) throw std::runtime_error("the top level is not an object");
        std::printf("ok: %s\n", it->path().c_str());
      } catch (const std::exception& e) {
        ++invalid;
        std::printf("INVALID: %s: %s\n", it->path().c_str(), e.what());
      }
    }
    if (ec) std::printf("cannot list %s: %s\n", argv[a], ec.message().c_str());
  }
  std::printf("%d summary.json file(s), %d invalid\n", files, invalid);
  return (files == 0 || invalid > 0) ? 1 : 0;
}
