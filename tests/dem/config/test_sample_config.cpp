// Tests of the sample case-file layer (dem/config/sample.hpp): the paper's three samples
// (Mehranpour et al. 2021, section 3.1) parse to SI values, and every bad input is rejected
// with a one-line CaseError naming the key and the value given.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <filesystem>
#include <string>
#include <string_view>

#include "dem/config/sample.hpp"
#include "dem/io/case_error.hpp"
#include "dem/io/case_reader.hpp"
#include "dem/packing/parameters.hpp"

#ifndef SSCM_SOURCE_DIR
#error "SSCM_SOURCE_DIR (the repository root) must be defined by the build"
#endif

namespace {

using dem::config::CaseError;
using dem::config::SampleSpec;

constexpr std::string_view kFile = "cases/lab/test/sample.toml";

// A valid case: phi215 with every optional key given.
constexpr std::string_view kValid = R"(
[sample]
porosity = 0.215
d_min_um = 110.0
d_max_um = 300.0
box_mm = [2.5, 2.5, 6.25]
size_factor = 1.0
seed = 1
density_kg_m3 = 2650.0
[generation]
relax_tolerance = 1e-3
relax_max_steps = 20000
)";

// kValid with the line `from` replaced by `to` (`to` may hold several lines or be empty).
std::string replaced(std::string_view from, std::string_view to) {
  std::string text(kValid);
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' not in the valid case";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

SampleSpec parse(std::string_view text) {
  const toml::table root = toml::parse(text, std::string(kFile));
  return dem::config::parse_sample(root, std::string(kFile));
}

// Parses `text`, which must be rejected; returns the error (or a placeholder after a failure).
CaseError rejection(std::string_view text) {
  try {
    (void)parse(text);
  } catch (const CaseError& error) {
    return error;
  }
  ADD_FAILURE() << "no CaseError for:\n" << text;
  return CaseError("", "", "");
}

// The checks every rejection must pass: one line, "<file>: <key>: ...", naming key and value.
void expect_one_line_naming(const CaseError& error, std::string_view key, std::string_view value_text) {
  const std::string what = error.what();
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  EXPECT_EQ(error.file(), kFile);
  EXPECT_EQ(error.key(), key);
  EXPECT_EQ(what.rfind(std::string(kFile) + ": " + std::string(key) + ": ", 0), 0U) << what;
  EXPECT_NE(what.find(value_text), std::string::npos) << what << "\n  should contain: " << value_text;
}

std::filesystem::path case_file(std::string_view name) {
  return std::filesystem::path(SSCM_SOURCE_DIR) / "cases" / "lab" / name / "sample.toml";
}

// Unit conversion (um -> m, mm -> m) is one multiplication, so results agree with the SI
// literals to within rounding: EXPECT_DOUBLE_EQ's 4 ulp is the right tolerance.
void expect_paper_sample(const SampleSpec& spec, std::string_view name, double porosity, double d_min_m,
                         double d_max_m) {
  EXPECT_EQ(spec.name, name);
  EXPECT_DOUBLE_EQ(spec.porosity, porosity);
  EXPECT_DOUBLE_EQ(spec.d_min_m, d_min_m);
  EXPECT_DOUBLE_EQ(spec.d_max_m, d_max_m);
  EXPECT_DOUBLE_EQ(spec.box_m[0], 2.5e-3);
  EXPECT_DOUBLE_EQ(spec.box_m[1], 2.5e-3);
  EXPECT_DOUBLE_EQ(spec.box_m[2], 6.25e-3);
  EXPECT_EQ(spec.seed, 1U);
  EXPECT_DOUBLE_EQ(spec.density_kg_m3, 2650.0);
  EXPECT_DOUBLE_EQ(spec.relax_tolerance, 1e-2);
  EXPECT_EQ(spec.relax_max_steps, 30000);
}

// --- The paper's samples (values of cases/lab/paper_samples.csv) ---

TEST(SampleCaseFiles, Phi134) {
  expect_paper_sample(dem::config::load_sample(case_file("phi134")), "phi134", 0.134, 130e-6, 330e-6);
}

TEST(SampleCaseFiles, Phi215) {
  expect_paper_sample(dem::config::load_sample(case_file("phi215")), "phi215", 0.215, 110e-6, 300e-6);
}

TEST(SampleCaseFiles, Phi264) {
  expect_paper_sample(dem::config::load_sample(case_file("phi264")), "phi264", 0.264, 150e-6, 390e-6);
}

// --- Valid inputs ---

TEST(SampleSpecParse, DefaultsAndNameFromFolder) {
  const SampleSpec spec = parse(R"(
[sample]
porosity = 0.2
d_min_um = 100
d_max_um = 200
box_mm = [2, 2, 5]
)");
  EXPECT_EQ(spec.name, "test");  // folder of cases/lab/test/sample.toml
  EXPECT_EQ(spec.seed, 1U);
  EXPECT_DOUBLE_EQ(spec.density_kg_m3, 2650.0);
  EXPECT_DOUBLE_EQ(spec.relax_tolerance, 1e-2);
  EXPECT_EQ(spec.relax_max_steps, 30000);
  EXPECT_DOUBLE_EQ(spec.d_min_m, 100e-6);  // integers are accepted as numbers
  EXPECT_DOUBLE_EQ(spec.box_m[2], 5e-3);
}

TEST(SampleSpecParse, SizeFactorScalesEveryBoxSide) {
  // The paper's size test: 1.5 x (2.5, 2.5, 6.25) mm = (3.75, 3.75, 9.375) mm.
  const SampleSpec spec = parse(replaced("size_factor = 1.0", "size_factor = 1.5"));
  EXPECT_DOUBLE_EQ(spec.box_m[0], 3.75e-3);
  EXPECT_DOUBLE_EQ(spec.box_m[1], 3.75e-3);
  EXPECT_DOUBLE_EQ(spec.box_m[2], 9.375e-3);
}

TEST(SampleSpecParse, BoxOfExactlyTwoLargestGrainsIsAccepted) {
  EXPECT_NO_THROW((void)parse(replaced("box_mm = [2.5, 2.5, 6.25]", "box_mm = [0.6, 0.6, 0.6]")));
}

// Every key of packing::kSampleFields is read from [sample]: a value the file gives (each
// field's default + its own offset, inside the range) reaches SampleSpec in SI; the required
// keys are refused when absent, the optional ones take their Parameter default.
TEST(SampleSpecParse, EveryTableKeyIsRead) {
  std::string text = "[sample]\nbox_mm = [5, 5, 5]\n";
  dem::packing::SampleSettings given;
  double offset = 0.0;
  for (const auto& [field, required] : dem::packing::kSampleFields) {
    offset += 1.0;
    const double value =
        field.parameter == &dem::packing::parameter::porosity ? 0.01 * offset : field.get(given) + offset;
    field.set(given, value);
    text += fmt::format("{} = {}\n", field.parameter->name, dem::format_number(value));
  }
  const SampleSpec spec = parse(text);
  EXPECT_EQ(spec.porosity, given.porosity);
  EXPECT_EQ(spec.d_min_m, given.d_min_um * 1e-6);
  EXPECT_EQ(spec.d_max_m, given.d_max_um * 1e-6);
  EXPECT_EQ(spec.box_m[0], 5.0 * 1e-3 * given.size_factor);
  EXPECT_EQ(spec.seed, static_cast<std::uint64_t>(given.seed));
  EXPECT_EQ(spec.density_kg_m3, given.density_kg_m3);
}

TEST(SampleSpecParse, RequiredTableKeysAreRefusedWhenAbsentAndOptionalOnesDefault) {
  const dem::packing::SampleSettings defaults;
  for (const auto& [field, required] : dem::packing::kSampleFields) {
    const std::string name = field.parameter->name;
    const std::string line = name + " = ";
    std::string text(kValid);
    const auto pos = text.find(line);
    ASSERT_NE(pos, std::string::npos) << name;
    text.erase(pos, text.find('\n', pos) + 1 - pos);
    if (required) {
      expect_one_line_naming(rejection(text), "sample." + name, "missing required key");
    } else {
      EXPECT_NO_THROW((void)parse(text)) << name;
      EXPECT_EQ(field.get(defaults), field.parameter->default_value) << name;
    }
  }
}

// The grain-size order is checked right after d_max_um, the box right after size_factor: with
// two bad values, the earlier check names its key.
TEST(SampleSpecReject, ChecksFollowTableOrder) {
  std::string text = replaced("d_min_um = 110.0", "d_min_um = 400.0");
  text.replace(text.find("seed = 1"), 8, "seed = -1");
  expect_one_line_naming(rejection(text), "sample.d_min_um", "400");
  text = replaced("box_mm = [2.5, 2.5, 6.25]", "box_mm = [0.5, 2.5, 6.25]");
  text.replace(text.find("seed = 1"), 8, "seed = -1");
  expect_one_line_naming(rejection(text), "sample.box_mm", "0.5");
  text = replaced("box_mm = [2.5, 2.5, 6.25]", "box_mm = [0.5, 2.5, 6.25]");
  text.replace(text.find("size_factor = 1.0"), 17, "size_factor = 11");
  expect_one_line_naming(rejection(text), "sample.size_factor", "11");
}

// --- Rejections ---

TEST(SampleSpecReject, MissingPorosity) {
  const CaseError error = rejection(replaced("porosity = 0.215\n", ""));
  expect_one_line_naming(error, "sample.porosity", "missing required key");
}

TEST(SampleSpecReject, PorosityAboveLoosestPacking) {
  const CaseError error = rejection(replaced("porosity = 0.215", "porosity = 0.62"));
  expect_one_line_naming(error, "sample.porosity", "must be in (0, 0.476); got 0.62");
}

TEST(SampleSpecReject, PorosityAsString) {
  const CaseError error = rejection(replaced("porosity = 0.215", "porosity = \"0.2\""));
  expect_one_line_naming(error, "sample.porosity", "must be a number; got a string (\"0.2\")");
}

TEST(SampleSpecReject, MultiLineStringStaysOnOneLine) {
  const CaseError error = rejection(replaced("porosity = 0.215", "porosity = \"\"\"0.2\n\"\"\""));
  expect_one_line_naming(error, "sample.porosity", "got a string (\"0.2\\u000a\")");
}

TEST(SampleSpecReject, DMinAboveDMaxNamesBoth) {
  const CaseError error = rejection(replaced("d_min_um = 110.0", "d_min_um = 350.0"));
  expect_one_line_naming(error, "sample.d_min_um", "d_min_um = 350");
  EXPECT_NE(std::string(error.what()).find("d_max_um = 300"), std::string::npos) << error.what();
}

TEST(SampleSpecReject, NegativeDMin) {
  const CaseError error = rejection(replaced("d_min_um = 110.0", "d_min_um = -5"));
  expect_one_line_naming(error, "sample.d_min_um", "must be in [1, 10000]; got -5");
}

TEST(SampleSpecReject, BoxSmallerThanTwoLargestGrains) {
  // 2 d_max = 2 x 300 um = 0.6 mm; the z side of 0.5 mm is too short.
  const CaseError error = rejection(replaced("box_mm = [2.5, 2.5, 6.25]", "box_mm = [2.5, 2.5, 0.5]"));
  expect_one_line_naming(error, "sample.box_mm", "at least 2*d_max_um = 0.6 mm; got [2.5, 2.5, 0.5]");
}

TEST(SampleSpecReject, BoxTooSmallAfterSizeFactor) {
  const CaseError error = rejection(replaced("size_factor = 1.0", "size_factor = 0.2"));
  expect_one_line_naming(error, "sample.box_mm", "after size_factor 0.2");
}

TEST(SampleSpecReject, BoxWithWrongLength) {
  const CaseError error = rejection(replaced("box_mm = [2.5, 2.5, 6.25]", "box_mm = [2.5, 2.5]"));
  expect_one_line_naming(error, "sample.box_mm", "must have 3 entries; got 2 ([2.5, 2.5])");
}

TEST(SampleSpecReject, WrongUnitSuffixOnRequiredKey) {
  // d_min_um is then missing; the message must point at the mistyped key instead.
  const CaseError error = rejection(replaced("d_min_um = 110.0", "d_min_mm = 0.11"));
  expect_one_line_naming(error, "sample.d_min_mm",
                         "unknown key (did you mean d_min_um? sizes are in micrometres)");
}

TEST(SampleSpecReject, WrongUnitSuffixNextToCorrectKey) {
  const CaseError error = rejection(replaced("d_min_um = 110.0", "d_min_um = 110.0\nd_min_mm = 0.11"));
  expect_one_line_naming(error, "sample.d_min_mm", "did you mean d_min_um? sizes are in micrometres");
}

TEST(SampleSpecReject, WrongUnitSuffixOnBox) {
  const CaseError error = rejection(replaced("box_mm = [2.5, 2.5, 6.25]", "box_um = [2500, 2500, 6250]"));
  expect_one_line_naming(error, "sample.box_um", "did you mean box_mm? sizes are in millimetres");
}

TEST(SampleSpecReject, WrongUnitSuffixOnDensity) {
  const CaseError error = rejection(replaced("density_kg_m3 = 2650.0", "density_g_cm3 = 2.65"));
  expect_one_line_naming(error, "sample.density_g_cm3",
                         "did you mean density_kg_m3? densities are in kg/m^3");
}

// A density in g/cm^3 under the kg/m^3 key is caught by the range (dem/packing/parameters.hpp),
// and the column's grain_density_kg_m3 shares it (tests/reservoir).
TEST(SampleSpecReject, DensityInGramsPerCubicCentimetre) {
  const CaseError error = rejection(replaced("density_kg_m3 = 2650.0", "density_kg_m3 = 2.65"));
  expect_one_line_naming(error, "sample.density_kg_m3", "must be in [500, 25000]; got 2.65");
}

TEST(SampleSpecReject, UnknownKey) {
  const CaseError error = rejection(replaced("seed = 1", "seed = 1\ncolour = \"red\""));
  expect_one_line_naming(error, "sample.colour", "unknown key");
  EXPECT_EQ(error.message(), "unknown key");
}

TEST(SampleSpecReject, UnknownKeyInGeneration) {
  const CaseError error =
      rejection(replaced("relax_max_steps = 20000", "relax_max_steps = 20000\nthreads = 4"));
  expect_one_line_naming(error, "generation.threads", "unknown key");
}

TEST(SampleSpecReject, UnknownTable) {
  const CaseError error = rejection(std::string(kValid) + "[loading]\nstress_mpa = 10\n");
  expect_one_line_naming(error, "loading", "unknown table");
}

TEST(SampleSpecReject, MissingSampleTable) {
  const CaseError error = rejection("[generation]\nrelax_tolerance = 1e-3\n");
  expect_one_line_naming(error, "sample", "missing required table [sample]");
}

TEST(SampleSpecReject, NonIntegerSeed) {
  const CaseError error = rejection(replaced("seed = 1", "seed = 2.5"));
  expect_one_line_naming(error, "sample.seed", "must be an integer; got a floating-point number (2.5)");
}

TEST(SampleSpecReject, RelaxToleranceOutOfRange) {
  const CaseError error = rejection(replaced("relax_tolerance = 1e-3", "relax_tolerance = 2.0"));
  expect_one_line_naming(error, "generation.relax_tolerance", "must be in (0, 1); got 2");
}

TEST(SampleSpecReject, MalformedTomlGivesLine) {
  // Line 3 lacks its value.
  const std::string text = "[sample]\nporosity = 0.215\nd_min_um =\nd_max_um = 300.0\n";
  try {
    (void)dem::config::parse_case_text(text, std::string(kFile));
    ADD_FAILURE() << "no CaseError for malformed TOML";
  } catch (const CaseError& error) {
    const std::string what = error.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind(std::string(kFile) + ": line 3, column ", 0), 0U) << what;
  }
}

TEST(SampleSpecReject, MissingFile) {
  try {
    (void)dem::config::load_sample(case_file("no_such_case"));
    ADD_FAILURE() << "no CaseError for a missing file";
  } catch (const CaseError& error) {
    EXPECT_NE(std::string(error.what()).find("does not exist"), std::string::npos) << error.what();
  }
}

TEST(CaseErrorFormat, FileKeyMessageOnOneLine) {
  const CaseError error("cases/lab/phi215/sample.toml", "sample.porosity",
                        "must be in (0, 0.476);\ngot 0.62");
  EXPECT_STREQ(error.what(),
               "cases/lab/phi215/sample.toml: sample.porosity: must be in (0, 0.476); got 0.62");
  EXPECT_EQ(error.key(), "sample.porosity");
  EXPECT_EQ(error.file(), "cases/lab/phi215/sample.toml");
}

}  // namespace
