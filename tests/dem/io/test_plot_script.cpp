// Plot scripts are found beside the executable (dem/io/plot_script.hpp), never in the source
// tree: the build copies them to <build>/share/sscm, which every executable in <build>/bin (this
// test's too) reaches as bin/../share/sscm; a script that is not there gives one line naming
// the path it was looked for at, not a crash or a silent nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "dem/io/plot_script.hpp"

#ifndef SSCM_BINARY_DIR
#error "SSCM_BINARY_DIR (the build folder) must be defined by the build"
#endif

namespace dem::io {
namespace {

namespace fs = std::filesystem;

TEST(PlotScript, DataFolderIsBesideTheExecutableAndHoldsTheScripts) {
  const fs::path expected = fs::canonical(fs::path(SSCM_BINARY_DIR) / "share" / "sscm");
  EXPECT_EQ(data_dir(), expected);
  // The scripts of sscm-rve run and sscm-column, copied by the build.
  EXPECT_TRUE(fs::is_regular_file(data_dir() / "plot_run.py"));
  EXPECT_TRUE(fs::is_regular_file(data_dir() / "plot_column.py"));
}

TEST(PlotScript, MissingScriptGivesOneLineNamingItsPath) {
  const std::string why_not = run_plot_script("no_such_plot.py", {"/nonexistent"}, ScriptOutput::silenced);
  EXPECT_NE(why_not.find("not found"), std::string::npos) << why_not;
  EXPECT_NE(why_not.find((data_dir() / "no_such_plot.py").string()), std::string::npos) << why_not;
  EXPECT_EQ(why_not.find('\n'), std::string::npos) << why_not;
}

}  // namespace
}  // namespace dem::io
