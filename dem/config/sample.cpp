// The digital sample of a run, read from [sample] and [generation]; see sample.hpp.
#include "dem/config/sample.hpp"

#include <fmt/format.h>

#include <climits>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "dem/io/case_reader.hpp"
#include "dem/packing/parameters.hpp"

namespace dem::config {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Default name: the folder holding the case file (cases/lab/phi215/sample.toml -> "phi215").
std::string default_name(const std::string& file) {
  const std::filesystem::path path(file);
  std::string name = path.parent_path().filename().string();
  if (name.empty() || name == "." || name == "..") name = path.stem().string();
  return name.empty() ? std::string("sample") : name;
}

// d_min_um <= d_max_um, checked once both are in range.
void check_size_order(const TableReader& sample, const packing::SampleSettings& s) {
  if (s.d_min_um > s.d_max_um) {
    sample.fail("d_min_um", fmt::format("must not exceed d_max_um; got d_min_um = {} > d_max_um = {}",
                                        format_number(s.d_min_um), format_number(s.d_max_um)));
  }
}

// The box, checked once d_max_um and size_factor are in range.
void check_box(const TableReader& sample, const packing::SampleSettings& s,
               const std::vector<double>& box_mm) {
  for (std::size_t i = 0; i < box_mm.size(); ++i) {
    sample.check_range(fmt::format("box_mm[{}]", i), box_mm[i], 0.0, kInf, true, true);
  }
  // A side shorter than two largest grains cannot hold a packing representative of the
  // size distribution. d_max/1000*2 is exact in binary, so box = 2 d_max exactly passes.
  const double min_side_mm = 2.0 * (s.d_max_um / 1000.0);
  for (std::size_t i = 0; i < box_mm.size(); ++i) {
    const double side_mm = box_mm[i] * s.size_factor;
    if (side_mm < min_side_mm) {
      const std::string box_text = fmt::format("[{}, {}, {}]", format_number(box_mm[0]),
                                               format_number(box_mm[1]), format_number(box_mm[2]));
      const std::string scaled = s.size_factor == 1.0
                                     ? std::string()
                                     : fmt::format(" after size_factor {}", format_number(s.size_factor));
      sample.fail("box_mm", fmt::format("each side must be at least 2*d_max_um = {} mm; got {} (the {} side "
                                        "is {} mm{})",
                                        format_number(min_side_mm), box_text, "xyz"[i],
                                        format_number(side_mm), scaled));
    }
  }
}

}  // namespace

SampleSpec parse_sample(const toml::table& root, const std::string& file) {
  TableReader top(root, file, "");
  std::optional<TableReader> sample_table = top.subtable("sample");
  std::optional<TableReader> generation_table = top.subtable("generation");
  // Unknown tables first: "[Sample]" should be reported as such, not as a missing [sample].
  top.finish();
  if (!sample_table) top.fail("sample", "missing required table [sample]");
  TableReader& sample = *sample_table;
  const toml::table no_generation;
  TableReader generation =
      generation_table ? *generation_table : TableReader(no_generation, file, "generation");

  // Read everything, then reject unknown keys, then check ranges: an unknown key (a unit typo)
  // usually explains an odd or missing value, so it is the more useful message. The keys that
  // packing::kSampleFields lists are read and checked in table order; box_mm is read after the
  // grain sizes, and checked after size_factor, which scales it.
  namespace parameter = packing::parameter;
  const std::string name = sample.string_or("name", default_name(file));
  packing::SampleSettings settings;
  std::vector<double> values;
  std::vector<double> box_mm;
  for (const auto& [field, required] : packing::kSampleFields) {
    values.push_back(required ? sample.number(*field.parameter)
                              : sample.value_or(*field.parameter, field.type(), field.get(settings)));
    if (field.parameter == &parameter::d_max_um) box_mm = sample.numbers("box_mm", 3, "millimetres");
  }
  const double relax_tolerance = generation.number_or("relax_tolerance", 1e-2);
  const std::int64_t relax_max_steps = generation.integer_or("relax_max_steps", 30000);
  sample.finish();
  generation.finish();

  if (name.empty()) sample.fail("name", "must not be empty");
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto& field = packing::kSampleFields[i].field;
    sample.check_range(*field.parameter, values[i]);
    field.set(settings, values[i]);
    if (field.parameter == &parameter::d_max_um) check_size_order(sample, settings);
    if (field.parameter == &parameter::size_factor) check_box(sample, settings, box_mm);
  }
  generation.check_range("relax_tolerance", relax_tolerance, 0.0, 1.0, true, true);
  generation.check_range("relax_max_steps", static_cast<double>(relax_max_steps), 1.0,
                         static_cast<double>(INT_MAX), false, false);

  SampleSpec spec{};
  spec.name = name;
  spec.porosity = settings.porosity;
  spec.d_min_m = settings.d_min_um * 1e-6;
  spec.d_max_m = settings.d_max_um * 1e-6;
  for (std::size_t i = 0; i < 3; ++i) spec.box_m[i] = box_mm[i] * 1e-3 * settings.size_factor;
  spec.seed = static_cast<std::uint64_t>(settings.seed);
  spec.density_kg_m3 = settings.density_kg_m3;
  spec.relax_tolerance = relax_tolerance;
  spec.relax_max_steps = static_cast<int>(relax_max_steps);
  return spec;
}

SampleSpec load_sample(const std::filesystem::path& path) {
  const toml::table root = load_case_file(path);
  return parse_sample(root, path.string());
}

}  // namespace dem::config
