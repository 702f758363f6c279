// The case file of one RVE run, read into rve::RunCase; see run_case.hpp.
//
// Each table is read in the order sample.cpp uses: read every key, then reject unknown keys
// (a unit typo usually explains an odd or missing value), then check ranges.
#include "dem/config/run_case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "dem/config/sample.hpp"
#include "dem/contact/correlations.hpp"
#include "dem/contact/sscm.hpp"
#include "dem/contact/sscm_parameters.hpp"
#include "dem/io/case_reader.hpp"
#include "dem/rve/parameters.hpp"

namespace dem::config {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPaPerMPa = 1e6;

// A value as a message quotes it: "x" for strings, numbers as written, else its kind.
std::string describe_value(const toml::node& node) {
  if (const auto* s = node.as_string()) return fmt::format("\"{}\"", s->get());
  if (const auto* n = node.as_integer()) return fmt::format("{}", n->get());
  if (const auto* f = node.as_floating_point()) return format_number(f->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (node.is_array()) return "an array";
  if (node.is_table()) return "a table";
  return "a date or time";
}

std::string describe_numbers(const std::vector<double>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ", ";
    out += format_number(values[i]);
  }
  return out + "]";
}

// The keys of `table` in the order the file gives them (toml::table iterates sorted by name).
std::vector<std::string> keys_in_file_order(const toml::table& table) {
  std::vector<std::pair<std::tuple<toml::source_index, toml::source_index>, std::string>> keys;
  for (auto&& [key, node] : table) {
    keys.emplace_back(std::make_tuple(node.source().begin.line, node.source().begin.column),
                      std::string(key.str()));
  }
  std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  out.reserve(keys.size());
  for (auto& entry : keys) out.push_back(std::move(entry.second));
  return out;
}

// ---------------------------------------------------------------------------------------------
// sample

// TOML cannot hold both forms of the sample, `sample = "..."` and a [sample] table: they define
// the key twice and the parser rejects the file with a message about redefinition. When parsing
// failed, this recognises that case in the text, so that it can be reported as what it is.
std::optional<CaseError> both_sample_forms(std::string_view text, const std::string& file) {
  auto trim = [](std::string_view s) {
    const auto first = s.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) return std::string_view();
    const auto last = s.find_last_not_of(" \t\r");
    return s.substr(first, last - first + 1);
  };
  std::size_t line_number = 0;
  std::size_t key_line = 0;
  std::size_t table_line = 0;
  std::string value;
  bool in_root = true;  // root keys come before the first table header
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const auto end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_number;
    if (line.empty() || line.front() == '#') continue;
    if (line.front() == '[') {
      in_root = false;
      if (line.size() > 1 && line[1] == '[') continue;  // array of tables
      const auto close = line.find(']');
      const std::string_view header =
          trim(line.substr(1, close == std::string_view::npos ? std::string_view::npos : close - 1));
      if (table_line == 0 && (header == "sample" || header.starts_with("sample."))) {
        table_line = line_number;
      }
      continue;
    }
    if (!in_root || key_line != 0 || !line.starts_with("sample")) continue;
    const std::string_view rest = trim(line.substr(6));
    if (rest.empty() || rest.front() != '=') continue;
    std::string_view rhs = trim(rest.substr(1));
    // The value up to its closing quote (a file name may hold '#'), else up to a comment.
    if (!rhs.empty() && (rhs.front() == '"' || rhs.front() == '\'')) {
      const auto close = rhs.find(rhs.front(), 1);
      if (close != std::string_view::npos) rhs = rhs.substr(0, close + 1);
    } else {
      rhs = trim(rhs.substr(0, rhs.find('#')));
    }
    key_line = line_number;
    value = std::string(rhs);
  }
  if (key_line == 0 || table_line == 0) return std::nullopt;
  return CaseError(file, "sample",
                   fmt::format("give either a sample file (sample = {}, line {}) or an inline "
                               "[sample] table (line {}), not both",
                               value, key_line, table_line));
}

// The sample: from the file named by `sample = "..."`, relative to the case file's folder, or
// from the inline [sample] (+ [generation]) tables.
SampleSpec read_sample(const TableReader& top, const std::filesystem::path& case_file,
                       const std::string& case_name, const std::optional<std::string>& sample_file,
                       const toml::table* inline_sample, const toml::table* generation) {
  if (sample_file) {
    if (generation != nullptr) {
      top.fail("generation",
               fmt::format("[generation] belongs in the sample file (sample = \"{}\") or beside an "
                           "inline [sample] table",
                           *sample_file));
    }
    if (sample_file->empty()) top.fail("sample", "must name a sample file; got \"\"");
    // Relative to the case file, not to the working directory. `case_file`'s own folder is as
    // the caller named it (relative to the working directory at the time of the call).
    const std::filesystem::path resolved =
        (case_file.parent_path() / std::filesystem::path(*sample_file)).lexically_normal();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(resolved, ec)) {
      top.fail("sample", fmt::format("sample file \"{}\" not found (looked for {}, relative to "
                                     "the case file's folder)",
                                     *sample_file, resolved.string()));
    }
    return load_sample(resolved);
  }
  if (inline_sample == nullptr) {
    top.fail("sample",
             "missing: give sample = \"sample.toml\" (a sample file, relative to this case "
             "file) or an inline [sample] table");
  }
  // parse_sample reads a file's root with [sample] and [generation]; build that root. The copy
  // drops source positions, so among several unknown sample keys the one named is the first by
  // name rather than by line; the message is otherwise the same.
  toml::table sample_root;
  toml::table sample_table = *inline_sample;
  // Default name: this case (parse_sample's default, the folder, would be shared by every case
  // beside this one, e.g. the seven of cases/lab/uniaxial_sweep).
  if (!sample_table.contains("name")) sample_table.insert("name", case_name);
  sample_root.insert("sample", std::move(sample_table));
  if (generation != nullptr) sample_root.insert("generation", *generation);
  return parse_sample(sample_root, case_file.string());
}

// ---------------------------------------------------------------------------------------------
// material

// The SSCM parameters in the file: contact::kSscmParameters (dem/contact/sscm_parameters.hpp)
// gives each one's key (Table 1 unit in the name), the PaperParams field it fills, its unit and
// range; the ten of Table 1 are required unless correlated = true, clay_reference_stress_MPa is
// optional.

struct Material {
  SscmParams particle_law;
  bool correlated = false;
  double history_retention = 0.0;  // m
};

// [material] shear: the keyword table of the shear-spring forms (shear_spring.hpp, ShearForm).
constexpr std::array<std::pair<std::string_view, ShearForm>, 3> kShearForms{{
    {"total", ShearForm::total},
    {"incremental", ShearForm::incremental},
    {"incremental_scaled", ShearForm::incremental_scaled},
}};

Material read_material(TableReader& material, double porosity) {
  const bool correlated = material.boolean_or("correlated", false);
  // The correlations are evaluated before the other keys are read (they give their defaults);
  // a porosity outside their range is reported after the unknown-key check, like any range.
  std::optional<contact::PaperParams> correlated_values;
  std::string correlation_error;
  if (correlated) {
    try {
      correlated_values = contact::correlated_params(porosity);
    } catch (const std::invalid_argument& error) {
      correlation_error = error.what();
    }
  }
  contact::PaperParams paper;
  for (const auto& entry : contact::kSscmParameters) {
    const Parameter& parameter = *entry.paper;
    if (!entry.table1) {
      paper.*entry.field = material.number_or(parameter);
    } else if (correlated) {
      paper.*entry.field =
          material.number_or(parameter, correlated_values ? *correlated_values.*entry.field : 0.0);
    } else {
      paper.*entry.field = material.number(parameter);
    }
  }
  // The shear form and the history retention (cases/lab/README.md, "Interpretation choices").
  const std::string shear = material.string_or("shear", to_string(SscmParams{}.shear_form));
  // Default: the film thickness T_c (beyond it the film of one grain no longer reaches the other;
  // cases/lab/README.md, "Interpretation choices"); 0 resets the history on opening.
  // (A T_c out of range is reported by from_paper_units below, not as a retention.)
  const double retention_um =
      material.number_or("history_retention_um", std::max(0.0, paper.T_c_um), "micrometres");
  material.finish();
  const auto shear_form = std::find_if(kShearForms.begin(), kShearForms.end(),
                                       [&](const auto& entry) { return entry.first == shear; });
  if (shear_form == kShearForms.end())
    material.fail(
        "shear",
        fmt::format("must be \"total\", \"incremental\" or \"incremental_scaled\"; got \"{}\"", shear));
  material.check_range("history_retention_um", retention_um, 0.0, kInf, false, true);
  if (!correlation_error.empty()) {
    material.fail("correlated",
                  fmt::format("{} (sample.porosity = {})", correlation_error, format_number(porosity)));
  }

  Material out;
  out.correlated = correlated;
  out.history_retention = retention_um * 1e-6;
  try {
    out.particle_law = SscmParams::from_paper_units(paper);
  } catch (const ParameterError& error) {
    // The violation names the Table 1 parameter by its key, with the value as the file gives it.
    material.fail(error.violation().parameter, error.violation());
  }
  out.particle_law.shear_form = shear_form->second;
  return out;
}

// ---------------------------------------------------------------------------------------------
// numerics

// Keys, defaults and ranges: rve::kNumericsFields (dem/rve/run_spec.hpp), which the RVE point's
// settings and cases/KEYS.md read too. Every key is read, then unknown keys are rejected, then the
// ranges are checked in table order; an optional key (time_step_s) not given stays unset.
rve::Numerics read_numerics(TableReader& numerics) {
  rve::Numerics out;
  std::vector<double> values;
  for (const auto& field : rve::kNumericsFields)
    values.push_back(
        numerics.value_or(*field.parameter, field.type(), field.optional() ? 0.0 : field.get(out)));
  numerics.finish();
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto& field = rve::kNumericsFields[i];
    if (field.optional() && !numerics.has(field.parameter->name)) continue;
    if (field.type() != ValueType::boolean) numerics.check_range(*field.parameter, values[i]);
    field.set(out, values[i]);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// protocol

struct ProtocolKind {
  rve::ProtocolType type;
  std::string_view name;
  std::vector<std::string_view> keys;  // besides `type`
};

const std::vector<ProtocolKind>& protocol_kinds() {
  static const std::vector<ProtocolKind> kinds = {
      {rve::ProtocolType::uniaxial_depletion,
       "uniaxial_depletion",
       {"initial_axial_MPa", "initial_lateral_MPa", "final_axial_MPa", "increment_MPa"}},
      {rve::ProtocolType::hydrostatic_cycles,
       "hydrostatic_cycles",
       {"start_MPa", "peaks_MPa", "unload_to_MPa"}},
      {rve::ProtocolType::triaxial,
       "triaxial",
       {"confining_MPa", "stop", "max_axial_strain", "stop_differential_MPa", "peak_drop_fraction", "cyclic",
        "cycle_increment_MPa", "cycle_unload_to_MPa"}},
      {rve::ProtocolType::targets, "targets", {"stage"}},
  };
  return kinds;
}

bool has_key(const ProtocolKind& kind, std::string_view key) {
  return std::find(kind.keys.begin(), kind.keys.end(), key) != kind.keys.end();
}

// "protocol.peaks_MPa: not a key of protocol type triaxial": a key of another type is most
// likely left over from a copied case; saying so beats "unknown key". In file order.
void reject_other_types_keys(const TableReader& protocol, const toml::table& raw,
                             const ProtocolKind& chosen) {
  for (const std::string& key : keys_in_file_order(raw)) {
    if (key == "type" || has_key(chosen, key)) continue;
    for (const auto& other : protocol_kinds()) {
      if (&other == &chosen || !has_key(other, key)) continue;
      protocol.fail(
          key, fmt::format("not a key of protocol type {} (it belongs to type {})", chosen.name, other.name));
    }
  }
}

// Hol et al. (2018)'s path, section 5 of the paper: consolidate to (initial_axial, initial_lateral),
// then raise the axial stress to final_axial at zero lateral strain.
void uniaxial_depletion(TableReader& protocol, rve::Protocol& out) {
  const rve::Protocol defaults;
  const double initial_axial = protocol.number_or(rve::parameter::initial_axial_MPa);
  const double initial_lateral = protocol.number_or(rve::parameter::initial_lateral_MPa);
  const double final_axial = protocol.number_or("final_axial_MPa", defaults.final_axial / kPaPerMPa, "MPa");
  const double increment = protocol.number_or("increment_MPa", defaults.increment / kPaPerMPa, "MPa");
  protocol.finish();
  protocol.check_range(rve::parameter::initial_axial_MPa, initial_axial);
  protocol.check_range(rve::parameter::initial_lateral_MPa, initial_lateral);
  if (!(final_axial > initial_axial) || !std::isfinite(final_axial)) {
    protocol.fail("final_axial_MPa", fmt::format("must be finite and > initial_axial_MPa = {}; got {}",
                                                 format_number(initial_axial), format_number(final_axial)));
  }
  protocol.check_range("increment_MPa", increment, 0.0, final_axial - initial_axial, true, false);
  out.initial_axial = initial_axial * kPaPerMPa;
  out.initial_lateral = initial_lateral * kPaPerMPa;
  out.final_axial = final_axial * kPaPerMPa;
  out.increment = increment * kPaPerMPa;
  if (const double stages = rve::planned_stages(out); stages > rve::kMaxPlannedStages)
    protocol.fail(
        "increment_MPa",
        fmt::format("{} MPa from initial_axial_MPa = {} to final_axial_MPa = {} plans {} stages, "
                    "more than {} (one equilibrium each); give at least {} MPa",
                    format_number(increment), format_number(initial_axial), format_number(final_axial),
                    format_number(stages), format_number(rve::kMaxPlannedStages),
                    format_number((final_axial - initial_axial) / (rve::kMaxPlannedStages - 1.0))));
}

void hydrostatic_cycles(TableReader& protocol, const toml::table& raw, rve::Protocol& out) {
  const rve::Protocol defaults;
  const double start = protocol.number_or("start_MPa", defaults.start / kPaPerMPa, "MPa");
  // TableReader::numbers wants the length: take the array's own, after checking it is one.
  const toml::node* peaks_node = raw.get("peaks_MPa");
  if (peaks_node != nullptr && !peaks_node->is_array()) {
    protocol.fail("peaks_MPa", "must be an array of stresses in MPa (e.g. [10, 15, 20]); got " +
                                   describe_value(*peaks_node));
  }
  const std::size_t peak_count = peaks_node != nullptr ? peaks_node->as_array()->size() : 0;
  const std::vector<double> peaks = protocol.numbers("peaks_MPa", peak_count, "MPa");
  const double unload_to = protocol.number_or("unload_to_MPa", start, "MPa");
  protocol.finish();

  protocol.check_range("start_MPa", start, 0.0, kInf, true, true);
  if (peaks.empty()) protocol.fail("peaks_MPa", "must hold at least one peak stress; got []");
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    if (!(peaks[i] > start) || !std::isfinite(peaks[i])) {
      protocol.fail("peaks_MPa",
                    fmt::format("each peak must be finite and > start_MPa = {}; got {} "
                                "(peaks_MPa[{}] = {})",
                                format_number(start), describe_numbers(peaks), i, format_number(peaks[i])));
    }
    if (i > 0 && !(peaks[i] > peaks[i - 1])) {
      protocol.fail(
          "peaks_MPa",
          fmt::format("must be strictly increasing; got {} (peaks_MPa[{}] = {} after {})",
                      describe_numbers(peaks), i, format_number(peaks[i]), format_number(peaks[i - 1])));
    }
  }
  if (!(unload_to > 0.0) || !(unload_to < peaks.front())) {
    protocol.fail("unload_to_MPa", fmt::format("must be > 0 and < the first peak ({} MPa); got {}",
                                               format_number(peaks.front()), format_number(unload_to)));
  }
  out.start = start * kPaPerMPa;
  out.peaks.clear();
  for (const double peak : peaks) out.peaks.push_back(peak * kPaPerMPa);
  out.unload_to = unload_to * kPaPerMPa;
}

void triaxial(TableReader& protocol, const toml::table& raw, rve::Protocol& out) {
  const rve::Protocol defaults;
  const double confining = protocol.number("confining_MPa", "MPa");
  const std::string stop = protocol.string_or("stop", "past_peak");
  const double max_axial_strain =
      protocol.number_or("max_axial_strain", defaults.max_axial_strain, "fraction");
  const bool has_stop_differential = raw.contains("stop_differential_MPa");
  const double stop_differential = protocol.number_or("stop_differential_MPa", 0.0, "MPa");
  const double peak_drop = protocol.number_or("peak_drop_fraction", defaults.peak_drop_fraction);
  const bool cyclic = protocol.boolean_or("cyclic", defaults.cyclic);
  const bool has_cycle_increment = raw.contains("cycle_increment_MPa");
  const double cycle_increment =
      protocol.number_or("cycle_increment_MPa", defaults.cycle_increment / kPaPerMPa, "MPa");
  const bool has_cycle_unload = raw.contains("cycle_unload_to_MPa");
  const double cycle_unload_to =
      protocol.number_or("cycle_unload_to_MPa", defaults.cycle_unload_to / kPaPerMPa, "MPa");
  protocol.finish();

  protocol.check_range("confining_MPa", confining, 0.0, kInf, true, true);
  if (stop == "past_peak") {
    out.stop = rve::Protocol::Stop::past_peak;
  } else if (stop == "strain") {
    out.stop = rve::Protocol::Stop::strain;
  } else if (stop == "stress") {
    out.stop = rve::Protocol::Stop::stress;
  } else {
    protocol.fail("stop", fmt::format("must be \"past_peak\", \"strain\" or \"stress\"; got \"{}\"", stop));
  }
  protocol.check_range("max_axial_strain", max_axial_strain, 0.0, 0.5, true, true);
  // A key that the chosen stop or loading ignores is an error: it was meant to do something.
  // (peak_drop_fraction is not one: cyclic loading ends past the peak whatever the stop.)
  if (out.stop == rve::Protocol::Stop::stress) {
    if (!has_stop_differential) {
      protocol.fail("stop_differential_MPa", "missing required key when stop = \"stress\" (units: MPa)");
    }
    protocol.check_range("stop_differential_MPa", stop_differential, 0.0, kInf, true, true);
  } else if (has_stop_differential) {
    protocol.fail("stop_differential_MPa",
                  fmt::format("applies only when stop = \"stress\"; got stop = \"{}\"", stop));
  }
  protocol.check_range("peak_drop_fraction", peak_drop, 0.0, 1.0, true, true);
  if (!cyclic && (has_cycle_increment || has_cycle_unload)) {
    protocol.fail(has_cycle_increment ? "cycle_increment_MPa" : "cycle_unload_to_MPa",
                  "applies only when cyclic = true; got cyclic = false");
  }
  protocol.check_range("cycle_increment_MPa", cycle_increment, 0.0, kInf, true, true);
  if (!(cycle_unload_to >= 0.0) || !(cycle_unload_to < cycle_increment)) {
    protocol.fail("cycle_unload_to_MPa",
                  fmt::format("must be >= 0 and < cycle_increment_MPa = {}; got {}",
                              format_number(cycle_increment), format_number(cycle_unload_to)));
  }
  out.confining = confining * kPaPerMPa;
  out.max_axial_strain = max_axial_strain;
  out.stop_differential = stop_differential * kPaPerMPa;
  out.peak_drop_fraction = peak_drop;
  out.cyclic = cyclic;
  out.cycle_increment = cycle_increment * kPaPerMPa;
  out.cycle_unload_to = cycle_unload_to * kPaPerMPa;
  // Two stages a cycle (load, unload) up to stop_differential_MPa, or up to the ceiling a peak
  // stays below (rve::kTriaxialPeakCeiling) when the test stops past its peak or at a strain.
  if (const double stages = rve::planned_stages(out); cyclic && stages > rve::kMaxPlannedStages) {
    const double limit_MPa = rve::triaxial_cycle_limit(out) / kPaPerMPa;
    protocol.fail("cycle_increment_MPa",
                  fmt::format("{} MPa plans {} stages (a loading and an unloading every {} MPa up to "
                              "q = {} MPa, {}), more than {}; give at least {} MPa",
                              format_number(cycle_increment), format_number(stages),
                              format_number(cycle_increment), format_number(limit_MPa),
                              out.stop == rve::Protocol::Stop::stress ? "stop_differential_MPa"
                                                                      : "above any sandstone's peak",
                              format_number(rve::kMaxPlannedStages),
                              format_number(limit_MPa / std::floor((rve::kMaxPlannedStages - 1.0) / 2.0))));
  }
}

constexpr std::string_view kAxisForms = "{stress_MPa = ...}, {strain = ...} or {fixed = true}";

rve::AxisTarget axis_target(TableReader& stage, const toml::table& raw_stage, std::string_view axis_name) {
  // Presence was checked by the caller.
  const toml::table& raw = *raw_stage.get(axis_name)->as_table();
  TableReader axis = *stage.subtable(axis_name);
  const bool has_stress = raw.contains("stress_MPa");
  const bool has_strain = raw.contains("strain");
  const bool has_fixed = raw.contains("fixed");
  const double stress = axis.number_or("stress_MPa", 0.0, "MPa");
  const double strain = axis.number_or("strain", 0.0, "fraction, compressive positive");
  const bool fixed = axis.boolean_or("fixed", false);
  axis.finish();
  const int forms = int{has_stress} + int{has_strain} + int{has_fixed};
  if (forms != 1) {
    std::string given;
    for (const auto& [present, key] : {std::pair{has_stress, "stress_MPa"}, std::pair{has_strain, "strain"},
                                       std::pair{has_fixed, "fixed"}}) {
      if (!present) continue;
      given += given.empty() ? "" : " and ";
      given += key;
    }
    stage.fail(axis_name, fmt::format("must be one of {}; got {}", kAxisForms,
                                      forms == 0 ? std::string("an empty table") : given));
  }
  rve::AxisTarget target;
  if (has_stress) {
    axis.check_range("stress_MPa", stress, 0.0, kInf, true, true);
    target.kind = rve::AxisTarget::Kind::stress;
    target.value = stress * kPaPerMPa;
  } else if (has_strain) {
    axis.check_range("strain", strain, -0.5, 0.5, true, true);
    target.kind = rve::AxisTarget::Kind::strain;
    target.value = strain;
  } else {
    if (!fixed) axis.fail("fixed", "must be true (or give stress_MPa or strain); got false");
    target.kind = rve::AxisTarget::Kind::fixed;
  }
  return target;
}

void targets(const TableReader& protocol, const toml::table& raw, rve::Protocol& out) {
  // TableReader has no accessor for arrays of tables, so the table's keys are checked here.
  for (const std::string& key : keys_in_file_order(raw)) {
    if (key == "type" || key == "stage") continue;
    protocol.fail(key,
                  "unknown key (protocol type targets takes only type and "
                  "[[protocol.stage]] tables)");
  }
  const toml::node* stage_node = raw.get("stage");
  if (stage_node == nullptr) {
    protocol.fail("stage", "missing: protocol type targets needs at least one [[protocol.stage]]");
  }
  const toml::array* stages = stage_node->as_array();
  if (stages == nullptr) {
    protocol.fail(
        "stage", "must be an array of tables (write [[protocol.stage]]); got " + describe_value(*stage_node));
  }
  if (stages->empty()) protocol.fail("stage", "must hold at least one stage; got []");
  out.stages.clear();
  for (std::size_t i = 0; i < stages->size(); ++i) {
    const std::string stage_key = fmt::format("stage[{}]", i);
    const toml::table* raw_stage = (*stages)[i].as_table();
    if (raw_stage == nullptr) {
      protocol.fail(stage_key, "must be a table with keys x, y, z; got " + describe_value((*stages)[i]));
    }
    TableReader stage(*raw_stage, protocol.file(), protocol.full_key(stage_key));
    constexpr std::array<std::string_view, 3> kAxes{"x", "y", "z"};
    for (const auto axis_name : kAxes) {
      const toml::node* node = raw_stage->get(axis_name);
      if (node != nullptr && !node->is_table()) {
        stage.fail(axis_name,
                   fmt::format("must be an inline table {}; got {}", kAxisForms, describe_value(*node)));
      }
      (void)stage.subtable(axis_name);
    }
    stage.finish();
    rve::TargetStage target;
    for (std::size_t a = 0; a < kAxes.size(); ++a) {
      if (!raw_stage->contains(kAxes[a])) {
        stage.fail(kAxes[a], fmt::format("missing required key: {}", kAxisForms));
      }
      target.axis[a] = axis_target(stage, *raw_stage, kAxes[a]);
    }
    out.stages.push_back(target);
  }
}

rve::Protocol read_protocol(TableReader& protocol, const toml::table& raw) {
  const toml::node* type_node = raw.get("type");
  const std::string type = protocol.string_or("type", "");
  std::string names;
  for (const auto& kind : protocol_kinds()) {
    names += fmt::format("{}\"{}\"", names.empty() ? "" : ", ", kind.name);
  }
  if (type_node == nullptr) {
    protocol.fail("type", fmt::format("missing required key (one of {})", names));
  }
  const auto& kinds = protocol_kinds();
  const auto kind =
      std::find_if(kinds.begin(), kinds.end(), [&type](const ProtocolKind& k) { return k.name == type; });
  if (kind == kinds.end()) {
    protocol.fail("type", fmt::format("unknown protocol type \"{}\" (expected one of {})", type, names));
  }
  reject_other_types_keys(protocol, raw, *kind);

  rve::Protocol out;
  out.type = kind->type;
  switch (kind->type) {
    case rve::ProtocolType::uniaxial_depletion:
      uniaxial_depletion(protocol, out);
      break;
    case rve::ProtocolType::hydrostatic_cycles:
      hydrostatic_cycles(protocol, raw, out);
      break;
    case rve::ProtocolType::triaxial:
      triaxial(protocol, raw, out);
      break;
    case rve::ProtocolType::targets:
      targets(protocol, raw, out);
      break;
  }
  return out;
}

}  // namespace

rve::RunCase parse_run_case(const toml::table& root, const std::filesystem::path& file, std::string text) {
  const std::string file_name = file.string();
  TableReader top(root, file_name, "");

  // `sample` is a file name or a table; the reader's accessors take one type each.
  std::optional<std::string> sample_file;
  const toml::table* inline_sample = nullptr;
  if (const toml::node* node = root.get("sample"); node != nullptr) {
    if (node->is_string()) {
      sample_file = top.string_or("sample", "");
    } else if (node->is_table()) {
      (void)top.subtable("sample");
      inline_sample = node->as_table();
    } else {
      top.fail("sample",
               "must be a sample file name (sample = \"sample.toml\") or an inline [sample] "
               "table; got " +
                   describe_value(*node));
    }
  }
  std::optional<TableReader> material = top.subtable("material");
  std::optional<TableReader> walls = top.subtable("walls");
  std::optional<TableReader> numerics = top.subtable("numerics");
  std::optional<TableReader> protocol = top.subtable("protocol");
  const bool has_generation = top.subtable("generation").has_value();
  top.finish();

  rve::RunCase run;
  run.file = file;
  run.name = file.stem().string();
  run.text = std::move(text);
  run.sample = read_sample(top, file, run.name, sample_file, inline_sample,
                           has_generation ? root.get("generation")->as_table() : nullptr);

  if (!material) {
    top.fail("material",
             "missing required table [material] (SSCM parameters in Table 1 units, or "
             "correlated = true)");
  }
  const Material law = read_material(*material, run.sample.porosity);
  run.particle_law = law.particle_law;
  run.correlated_material = law.correlated;

  const toml::table no_table;
  TableReader walls_reader = walls ? *walls : TableReader(no_table, file_name, "walls");
  const double wall_friction = walls_reader.number_or("friction", 0.0);
  const bool wall_clay = walls_reader.boolean_or("clay_film", false);
  walls_reader.finish();
  walls_reader.check_range("friction", wall_friction, contact::sscm_parameter::mu.range);
  // The wall is a rigid plane: the elastic part of the particle law, nothing to crack, and no
  // clay film to compact unless clay_film = true (then the grain's film against the wall). validate() holds:
  // mu was checked just above, the rest as the particle law.
  run.wall_law = run.particle_law;
  run.wall_law.mu = wall_friction;
  if (!wall_clay) run.wall_law.T_c = 0.0;
  run.wall_law.K_IC = kInf;
  run.history_retention = law.history_retention;

  if (numerics) {
    run.numerics = read_numerics(*numerics);
  } else {
    TableReader empty(no_table, file_name, "numerics");
    run.numerics = read_numerics(empty);
  }
  // The Verlet skin (skin_fraction x the smallest radius, which is at least d_min / 2) must hold
  // every pair within the retention distance: a skin_fraction the case gives is refused when too
  // small; the default one is raised by the RVE (skin = max(skin_fraction r_min, retention)).
  const double skin_lower_bound = run.numerics.skin_fraction * 0.5 * run.sample.d_min_m;
  if (skin_lower_bound < run.history_retention && numerics &&
      root.get("numerics")->as_table()->contains("skin_fraction")) {
    numerics->fail(
        "skin_fraction",
        fmt::format("the Verlet skin skin_fraction x d_min / 2 = {} um must be at least "
                    "material.history_retention_um = {} um; got skin_fraction = {}",
                    format_number(skin_lower_bound * 1e6), format_number(run.history_retention * 1e6),
                    format_number(run.numerics.skin_fraction)));
  }

  if (!protocol) top.fail("protocol", "missing required table [protocol] (with type = ...)");
  run.protocol = read_protocol(*protocol, *root.get("protocol")->as_table());
  // The loading-rate default depends on the protocol (rve::default_max_inertial_number).
  if (!(numerics && root.get("numerics")->as_table()->contains("max_inertial_number")))
    run.numerics.max_inertial_number = rve::default_max_inertial_number(run.protocol.type);
  // So do the affine flow (rve::default_affine_flow) and the wall-speed rule's stress floor
  // (rve::default_auto_rate_stress_floor, which follows the affine flow).
  if (!(numerics && root.get("numerics")->as_table()->contains("affine_flow")))
    run.numerics.affine_flow = rve::default_affine_flow(run.protocol.type);
  if (!(numerics && root.get("numerics")->as_table()->contains("auto_rate_stress_floor_MPa")))
    run.numerics.auto_rate_stress_floor =
        rve::default_auto_rate_stress_floor(run.protocol, run.numerics.affine_flow);
  // The worst case: every stage runs to max_steps_per_stage (rve::kMaxPlannedSteps).
  const double stages = rve::planned_stages(run.protocol);
  const double max_steps = static_cast<double>(run.numerics.max_steps_per_stage);
  if (stages * max_steps > rve::kMaxPlannedSteps) {
    TableReader empty(no_table, file_name, "numerics");
    (numerics ? *numerics : empty)
        .fail("max_steps_per_stage",
              fmt::format("{} steps a stage for the protocol's {} stages plan up to {} time steps, more "
                          "than {}; give at most {}",
                          format_number(max_steps), format_number(stages), format_number(stages * max_steps),
                          format_number(rve::kMaxPlannedSteps),
                          format_number(std::floor(rve::kMaxPlannedSteps / stages))));
  }
  return run;
}

rve::RunCase parse_run_case_text(std::string text, const std::filesystem::path& file) {
  const std::string file_name = file.string();
  std::optional<toml::table> root;
  try {
    root = parse_case_text(text, file_name);
  } catch (const CaseError&) {
    if (auto both = both_sample_forms(text, file_name)) throw *both;
    throw;
  }
  return parse_run_case(*root, file, std::move(text));
}

rve::RunCase load_run_case(const std::filesystem::path& path) {
  return parse_run_case_text(read_case_text(path), path);
}

}  // namespace dem::config
