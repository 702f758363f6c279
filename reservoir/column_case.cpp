// The column case file, read into ColumnCase; see column_case.hpp and cases/column/README.md.
#include "reservoir/column_case.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

#include "dem/io/case_error.hpp"
#include "dem/io/case_reader.hpp"
#include "dem/io/csv.hpp"
#include "reservoir/schedule.hpp"

namespace sscm::reservoir {
namespace {

using dem::config::CaseError;
using dem::config::TableReader;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::int64_t date_of(const TableReader& r, std::string_view key, const std::string& text) {
  try {
    return parse_date(text);
  } catch (const std::invalid_argument& e) {
    r.fail(key, e.what());
  }
}

// A porosity log: columns depth_top_m, depth_bottom_m, porosity (block optional), top to bottom.
// Each block lies below the surface (depth_top_m >= 0) and starts where the one above ends (to
// 1e-6 m: no gap, no overlap); the block numbers, when given, run 1, 2, 3, ... top to bottom
// (none repeated or skipped). A row that breaks a rule is refused with its line and block.
std::vector<Block> read_porosity_log(const std::filesystem::path& path, const TableReader& r) {
  dem::io::CsvTable t;
  try {
    t = dem::io::read_csv(path);
  } catch (const std::exception& e) {
    r.fail("porosity_log", e.what());
  }
  const int top = t.column("depth_top_m"), bottom = t.column("depth_bottom_m"), phi = t.column("porosity"),
            id = t.column("block");
  if (top < 0 || bottom < 0 || phi < 0)
    r.fail("porosity_log",
           fmt::format("{} needs the columns depth_top_m, depth_bottom_m and porosity", path.string()));
  const std::string file = path.string();
  using dem::config::format_number;
  std::vector<Block> blocks;
  for (const auto& row : t.rows) {
    Block b;
    b.top_m = dem::io::number_field(row, top, file, "depth_top_m");
    b.bottom_m = dem::io::number_field(row, bottom, file, "depth_bottom_m");
    b.porosity = dem::io::number_field(row, phi, file, "porosity");
    const int expected = static_cast<int>(blocks.size()) + 1;
    b.id = expected;
    if (id >= 0) {
      const double number = dem::io::number_field(row, id, file, "block");
      const std::string where = fmt::format("line {}: block", row.line);
      if (!(number == std::floor(number) && number >= 1.0 && number <= 1e9))
        throw CaseError(file, where,
                        fmt::format("a block number is a whole number >= 1; got {}", format_number(number)));
      b.id = static_cast<int>(number);
      if (b.id != expected) {
        std::string what;
        if (blocks.empty())
          what = fmt::format("the first block is {}; the block numbers run 1, 2, 3, ... top to bottom", b.id);
        else if (b.id <= blocks.back().id)
          what = fmt::format(
              "block {} again or out of order (the block above is {}); the block numbers run "
              "1, 2, 3, ... top to bottom",
              b.id, blocks.back().id);
        else
          what = fmt::format("block {} follows block {}: block {} is missing", b.id, blocks.back().id,
                             blocks.back().id + 1);
        throw CaseError(file, where, what);
      }
    }
    const std::string block = fmt::format("line {} (block {}): ", row.line, b.id);
    if (!(b.top_m >= 0.0))
      throw CaseError(file, block + "depth_top_m",
                      fmt::format("must be >= 0 (depths are positive down from the surface); got {}",
                                  format_number(b.top_m)));
    if (!(b.bottom_m > b.top_m))
      throw CaseError(file, block + "depth_bottom_m",
                      fmt::format("must be > depth_top_m ({}); got {}", format_number(b.top_m),
                                  format_number(b.bottom_m)));
    if (!blocks.empty() && std::abs(b.top_m - blocks.back().bottom_m) > 1e-6)
      throw CaseError(
          file, block + "depth_top_m",
          fmt::format("blocks must be contiguous and increasing in depth: this block starts at {} m, "
                      "the one above ends at {} m ({} of {} m)",
                      format_number(b.top_m), format_number(blocks.back().bottom_m),
                      b.top_m < blocks.back().bottom_m ? "an overlap" : "a gap",
                      format_number(std::abs(b.top_m - blocks.back().bottom_m))));
    blocks.push_back(b);
  }
  if (blocks.empty()) r.fail("porosity_log", file + " has no blocks");
  return blocks;
}

// [column]: the blocks (uniform, or a porosity log), densities and the Biot coefficient. Returns
// the porosity log's name ("" for a uniform column), which messages about porosities name.
std::string read_column(TableReader& top, const toml::table& root, const std::filesystem::path& directory,
                        ColumnCase& c) {
  auto col_opt = top.subtable("column");
  if (!col_opt) top.fail("column", "missing required table [column]");
  TableReader& col = *col_opt;
  const toml::table& col_table = *root["column"].as_table();
  const std::string log = col.string_or("porosity_log", "");
  if (!log.empty()) {
    if (col_table.contains("porosity") || col_table.contains("blocks") || col_table.contains("top_depth_m") ||
        col_table.contains("block_thickness_m"))
      col.fail("porosity_log",
               "give either porosity_log or top_depth_m, blocks, block_thickness_m and porosity");
    const auto path = dem::config::case_path(directory, log);
    if (!std::filesystem::is_regular_file(path))
      col.fail("porosity_log", fmt::format("no such file: {}", path.string()));
    c.blocks = read_porosity_log(path, col);
    c.porosity_source = path.string();
  } else {
    const double top_m = col.number("top_depth_m", "m");
    const std::int64_t n = col.integer("blocks");
    const double h = col.number("block_thickness_m", "m");
    const double phi = col.number("porosity", "fraction");
    col.check_range("top_depth_m", top_m, 0.0, kInf, false, true);
    if (n < 1 || n > 100000) col.fail("blocks", fmt::format("must be in [1, 100000]; got {}", n));
    col.check_range("block_thickness_m", h, 0.0, kInf, true, true);
    for (std::int64_t i = 0; i < n; ++i)
      c.blocks.push_back({static_cast<int>(i + 1), top_m + static_cast<double>(i) * h,
                          top_m + static_cast<double>(i + 1) * h, phi});
    c.porosity_source = "uniform";
  }
  // The grain density's default and interval are the sample files' (dem/packing/parameters.hpp).
  c.grain_density_kg_m3 =
      col.number_or("grain_density_kg_m3", coupling::grain_density().default_value, "kg/m3");
  col.check_range("grain_density_kg_m3", c.grain_density_kg_m3, coupling::grain_density().range);
  if (col_table.contains("bulk_density_kg_m3")) {
    c.bulk_density_kg_m3 = col.number("bulk_density_kg_m3", "kg/m3");
    col.check_range("bulk_density_kg_m3", *c.bulk_density_kg_m3, 0.0, 2.0e4, false, true);
  }
  c.biot = col.number_or("biot", 1.0);
  col.check_range("biot", c.biot, 0.0, 1.0, true, false);
  col.finish();
  for (const Block& b : c.blocks)
    if (!(b.porosity > 0.0 && b.porosity < 1.0))
      col.fail(log.empty() ? "porosity" : "porosity_log",
               fmt::format("block {}: porosity must be in (0, 1); got {}", b.id,
                           dem::config::format_number(b.porosity)));
  return log;
}

// [stress]: the effective stresses at the reference depth (default: the column's middle).
void read_stress(TableReader& top, ColumnCase& c) {
  const double column_mid = 0.5 * (c.blocks.front().top_m + c.blocks.back().bottom_m);

  auto st_opt = top.subtable("stress");
  if (!st_opt) top.fail("stress", "missing required table [stress]");
  TableReader& st = *st_opt;
  c.stress_reference_depth_m = st.number_or("reference_depth_m", column_mid, "m");
  const double sv = st.number("sigma_v_eff_MPa", "MPa"), sh = st.number("sigma_h_eff_MPa", "MPa");
  // In-situ effective stresses, the interval the RVE's case files and FMU take (dem/rve/parameters.hpp).
  st.check_range("sigma_v_eff_MPa", sv, coupling::in_situ_stress_range());
  st.check_range("sigma_h_eff_MPa", sh, coupling::in_situ_stress_range());
  c.sigma_v_eff_ref_Pa = sv * 1e6;
  c.sigma_h_eff_ref_Pa = sh * 1e6;
  c.horizontal_ratio = st.number_or("horizontal_ratio", sh / sv);
  st.check_range("horizontal_ratio", c.horizontal_ratio, 0.0, 10.0, false, true);
  st.finish();
}

// [pressure]: the history, the fluid, the run's dates, its step and output dates.
void read_pressure(TableReader& top, const toml::table& root, const std::filesystem::path& directory,
                   ColumnCase& c) {
  auto pr_opt = top.subtable("pressure");
  if (!pr_opt) top.fail("pressure", "missing required table [pressure]");
  TableReader& pr = *pr_opt;
  const toml::table& pr_table = *root["pressure"].as_table();
  c.history_path = dem::config::case_path(directory, pr.string_or("history", ""));
  if (!pr_table.contains("history"))
    pr.fail("history", "missing required key (a CSV with date, pressure_bar)");
  if (!std::filesystem::is_regular_file(c.history_path))
    pr.fail("history", fmt::format("no such file: {}", c.history_path.string()));
  std::optional<PressureHistory> history;
  try {
    history = PressureHistory::read(c.history_path);
  } catch (const std::exception& e) {
    pr.fail("history", e.what());
  }
  c.pressure_reference_depth_m = pr.number_or("reference_depth_m", c.stress_reference_depth_m, "m");
  const std::string fluid = pr.string_or("fluid", "gas");
  if (fluid != "gas" && fluid != "liquid")
    pr.fail("fluid", fmt::format("must be \"gas\" or \"liquid\"; got \"{}\"", fluid));
  c.gas = fluid == "gas";
  c.fluid_density_kg_m3 = pr.number_or("fluid_density_kg_m3", 0.0, "kg/m3");
  pr.check_range("fluid_density_kg_m3", c.fluid_density_kg_m3, 0.0, 2000.0, false, false);
  const std::string start = pr.string_or("start_date", format_date(history->first_day()));
  const std::string end = pr.string_or("end_date", format_date(history->last_day()));
  c.start_day = date_of(pr, "start_date", start);
  c.end_day = date_of(pr, "end_date", end);
  const std::string covered =
      fmt::format("the history {} covers {} to {}", c.history_path.filename().string(),
                  format_date(history->first_day()), format_date(history->last_day()));
  if (c.start_day < history->first_day() || c.start_day > history->last_day())
    pr.fail("start_date", fmt::format("{} is outside the pressure history ({})", start, covered));
  if (c.end_day < history->first_day() || c.end_day > history->last_day())
    pr.fail("end_date", fmt::format("{} is outside the pressure history ({})", end, covered));
  if (c.end_day <= c.start_day)
    pr.fail("end_date", fmt::format("must be after start_date ({}); got {}", start, end));
  const double max_bar = pr.number_or("max_step_bar", 5.0, "bar");
  if (!(max_bar > 0.0) || !std::isfinite(max_bar))
    pr.fail("max_step_bar", fmt::format("must be > 0; got {}", dem::config::format_number(max_bar)));
  c.max_step_Pa = max_bar * 1e5;
  if (pr.has("max_step_days")) {
    c.max_step_days = pr.number_or("max_step_days", 0.0, "d");
    pr.check_range("max_step_days", c.max_step_days, 0.0, 1e6, true, false);
  }
  for (const auto& d : pr.strings_or("output_dates")) {
    const auto day = date_of(pr, "output_dates", d);
    if (day < c.start_day || day > c.end_day)
      pr.fail("output_dates", fmt::format("{} is outside the run ({} to {})", d, start, end));
    c.output_days.push_back(day);
  }
  const auto window = pr.strings_or("rate_window");
  if (window.empty()) {
    c.rate_start_day = c.start_day;
    c.rate_end_day = c.end_day;
  } else {
    if (window.size() != 2) pr.fail("rate_window", "must be two dates [\"from\", \"to\"]");
    c.rate_start_day = date_of(pr, "rate_window", window[0]);
    c.rate_end_day = date_of(pr, "rate_window", window[1]);
    if (c.rate_start_day < c.start_day || c.rate_end_day > c.end_day || c.rate_end_day <= c.rate_start_day)
      pr.fail("rate_window",
              fmt::format("must be two increasing dates inside the run ({} to {}); got [{}, {}]", start, end,
                          window[0], window[1]));
    c.output_days.push_back(c.rate_start_day);
    c.output_days.push_back(c.rate_end_day);
  }
  pr.finish();
}

// [material]: the point kind and its keys (each kind's own [material.<kind>] table, or [material]),
// and the sharing of points between cells.
void read_material(TableReader& top, const toml::table& root, const std::filesystem::path& directory,
                   const std::string& file, const std::string& log, ColumnCase& c) {
  auto ma_opt = top.subtable("material");
  if (!ma_opt) top.fail("material", "missing required table [material]");
  TableReader& ma = *ma_opt;
  const toml::table& ma_table = *root["material"].as_table();
  const std::string kind = ma.string_or("kind", "");
  coupling::PointSpec& spec = c.material;
  if (kind == "linear")
    spec.kind = coupling::PointKind::linear;
  else if (kind == "rticm")
    spec.kind = coupling::PointKind::rticm;
  else if (kind == "rve")
    spec.kind = coupling::PointKind::rve;
  else if (kind == "fmu")
    spec.kind = coupling::PointKind::fmu;
  else if (kind.empty())
    ma.fail("kind", "missing required key (linear, rticm, rve or fmu)");
  else
    ma.fail("kind", fmt::format("must be linear, rticm, rve or fmu; got \"{}\"", kind));
  // The chosen kind's keys come from [material.<kind>] when that table is there, else from
  // [material] itself. The tables of the other kinds are checked too (so that one case file can
  // carry every kind's parameters and `--set material.kind=...` switches between them).
  using coupling::PointKind;
  for (const PointKind k : {PointKind::linear, PointKind::rticm, PointKind::rve, PointKind::fmu}) {
    const std::string name(to_string(k));
    const toml::node* node = ma_table.get(name);
    if (!node) continue;
    auto sub = ma.subtable(name);
    coupling::PointSpec scratch = spec;
    scratch.kind = k;
    coupling::read_point_keys(*sub, k == spec.kind ? spec : scratch, directory, k == spec.kind);
    sub->finish();
  }
  if (!ma_table.contains(std::string(to_string(spec.kind))))
    coupling::read_point_keys(ma, spec, directory, true);
  spec.verbose = ma.boolean_or("verbose", false);
  c.class_porosity_width = ma.number_or("class_porosity_width", 0.0);
  ma.check_range("class_porosity_width", c.class_porosity_width, 0.0, 1.0, false, true);
  if (const std::string file = ma.string_or("class_scaling_table", ""); !file.empty()) {
    c.class_scaling_table = coupling::read_parameter_table(directory, file, ma, false, "class_scaling_table");
    if (std::isnan(c.class_scaling_table.front().C_m_per_MPa))
      ma.fail("class_scaling_table",
              fmt::format("{} has no C_m_per_MPa column", dem::config::case_path(directory, file).string()));
    c.class_scaling_file = file;
  }
  c.class_stress_tolerance_Pa = ma.number_or("class_stress_tolerance_MPa", 1.0, "MPa") * 1e6;
  ma.check_range("class_stress_tolerance_MPa", c.class_stress_tolerance_Pa * 1e-6, 0.0, 1e3, false, true);
  ma.finish();
  // The porosities the packing generator can build (dem/packing/parameters.hpp).
  if (const std::optional<dem::Interval> range = coupling::porosity_range(spec))
    for (const Block& b : c.blocks)
      if (!range->contains(b.porosity))
        throw CaseError(file, log.empty() ? "column.porosity" : "column.porosity_log",
                        fmt::format("block {} has porosity {}, outside what the DEM samples can be built for "
                                    "(porosity {})",
                                    b.id, dem::config::format_number(b.porosity), dem::describe(*range)));
}

// [solver] (optional): the method, the Jacobian, tolerances, cut-backs, threads, PETSc options.
void read_solver(TableReader& top, ColumnCase& c) {
  if (auto so_opt = top.subtable("solver")) {
    TableReader& so = *so_opt;
    const std::string method = so.string_or("method", "newton");
    if (method == "newton")
      c.method = SolverMethod::newton;
    else if (method == "decoupled")
      c.method = SolverMethod::decoupled;
    else
      so.fail("method", fmt::format("must be newton or decoupled; got \"{}\"", method));
    const std::string jac = so.string_or("jacobian", "tangent");
    if (jac == "tangent")
      c.jacobian = JacobianKind::tangent;
    else if (jac == "fd")
      c.jacobian = JacobianKind::fd;
    else if (jac == "qn")
      c.jacobian = JacobianKind::qn;
    else
      so.fail("jacobian", fmt::format("must be tangent, fd or qn; got \"{}\"", jac));
    c.residual_atol_Pa = so.number_or("residual_atol_kPa", 0.1, "kPa") * 1e3;
    so.check_range("residual_atol_kPa", c.residual_atol_Pa * 1e-3, 0.0, 1e4, true, true);
    c.rtol = so.number_or("rtol", c.rtol);
    so.check_range("rtol", c.rtol, 0.0, 1.0, false, true);
    const auto its = so.integer_or("max_newton_iterations", c.max_newton_iterations);
    if (its < 1 || its > 1000)
      so.fail("max_newton_iterations", fmt::format("must be in [1, 1000]; got {}", its));
    c.max_newton_iterations = static_cast<int>(its);
    const auto cuts = so.integer_or("max_cuts", c.max_cuts);
    if (cuts < 0 || cuts > 40) so.fail("max_cuts", fmt::format("must be in [0, 40]; got {}", cuts));
    c.max_cuts = static_cast<int>(cuts);
    const auto th = so.integer_or("threads", 0);
    // At most the threads one RVE may take (the same node), dem/rve/parameters.hpp.
    const double max_threads = coupling::max_point_threads();
    if (th < 0 || static_cast<double>(th) > max_threads)
      so.fail("threads", fmt::format("must be in [0, {}] (0: cores over ranks); got {}", max_threads, th));
    c.threads = static_cast<int>(th);
    c.continue_trials = so.boolean_or("continue_trials", c.continue_trials);
    c.checkpoint_interval_s = so.number_or("checkpoint_interval_s", c.checkpoint_interval_s, "s");
    so.check_range("checkpoint_interval_s", c.checkpoint_interval_s, 0.0, 1e7, false, false);
    c.petsc_options = so.string_or("petsc_options", "");
    so.finish();
  }
}

}  // namespace

ColumnCase parse_column_case(const std::string& text, const std::string& file,
                             const std::filesystem::path& directory) {
  const toml::table root = dem::config::parse_case_text(text, file);
  TableReader top(root, file, "");
  ColumnCase c;
  c.file = file;
  c.text = text;
  c.directory = directory;
  const std::string log = read_column(top, root, directory, c);
  read_stress(top, c);
  read_pressure(top, root, directory, c);
  read_material(top, root, directory, file, log, c);
  read_solver(top, c);
  top.finish();
  return c;
}

std::string apply_overrides(const std::string& text, const std::string& file,
                            const std::vector<std::string>& overrides) {
  if (overrides.empty()) return text;
  toml::table root = dem::config::parse_case_text(text, file);
  std::string listed;
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw CaseError(file, "--set", fmt::format("'{}' is not KEY=VALUE (e.g. material.kind=\"linear\")", o));
    const std::string key = o.substr(0, eq), value = o.substr(eq + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + value);
    } catch (const toml::parse_error&) {
      // A bare word is taken as a string (material.kind=linear).
      try {
        parsed = toml::parse("v = \"" + value + "\"");
      } catch (const toml::parse_error& e) {
        throw CaseError(file, "--set " + key, fmt::format("'{}' is not a TOML value", value));
      }
    }
    toml::table* t = &root;
    std::string::size_type start = 0, dot;
    while ((dot = key.find('.', start)) != std::string::npos) {
      const std::string part = key.substr(start, dot - start);
      if (!t->contains(part)) t->insert(part, toml::table{});
      t = (*t)[part].as_table();
      if (!t) throw CaseError(file, "--set " + key, fmt::format("'{}' is not a table", part));
      start = dot + 1;
    }
    t->insert_or_assign(key.substr(start), *parsed.get("v"));
    listed += (listed.empty() ? "" : " ") + o;
  }
  std::ostringstream out;
  out << "# " << file << " with --set " << listed << "\n" << root << "\n";
  return out.str();
}

ColumnCase read_column_case(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  const std::string text = apply_overrides(dem::config::read_case_text(path), path.string(), overrides);
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  return parse_column_case(text, path.string(), dir);
}

}  // namespace sscm::reservoir
