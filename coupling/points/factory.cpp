#include "coupling/points/factory.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>

#include "coupling/points/fmu_point.hpp"
#include "coupling/rve_fmu/point_fields.hpp"
#include "coupling/surrogates/parameters.hpp"
#include "dem/io/case_reader.hpp"
#include "dem/io/csv.hpp"

namespace sscm::coupling {
namespace {

using dem::config::CaseError;

rticm::Parameters rticm_of(const PointSpec& s) {
  rticm::Parameters p = s.rticm;
  p.compressibility_per_MPa = s.C_m_per_MPa;
  p.sigma_ref_MPa = s.in_situ.sigma_v0_MPa;
  return p;
}

rve_fmu::PointSettings rve_of(const PointSpec& s) {
  rve_fmu::PointSettings r = s.rve;
  r.porosity = s.in_situ.porosity;
  r.sigma_v0_MPa = s.in_situ.sigma_v0_MPa;
  r.sigma_h0_MPa = s.in_situ.sigma_h0_MPa;
  return r;
}

rve_fmu::PointLog log_of(const PointSpec& s) {
  rve_fmu::PointLog log;
  if (s.verbose) {
    const std::string name = s.name;
    log.info = [name](const std::string& line) { std::cerr << name << ": " << line << "\n"; };
    log.warning = [name](const std::string& line) { std::cerr << name << ": warning: " << line << "\n"; };
  } else {
    const std::string name = s.name;
    log.warning = [name](const std::string& line) { std::cerr << name << ": warning: " << line << "\n"; };
  }
  return log;
}

}  // namespace

std::string_view to_string(PointKind k) {
  switch (k) {
    case PointKind::linear:
      return "linear";
    case PointKind::rticm:
      return "rticm";
    case PointKind::rve:
      return "rve";
    case PointKind::fmu:
      return "fmu";
  }
  return "unknown";
}

bool is_dem(const PointSpec& spec) {
  return spec.kind == PointKind::rve ||
         (spec.kind == PointKind::fmu && spec.fmu_path.filename().string().find("rve") != std::string::npos);
}

std::vector<std::pair<std::string, double>> fmu_parameters_of(const PointSpec& spec) {
  std::vector<std::pair<std::string, double>> p{{schema::porosity.name, spec.in_situ.porosity},
                                                {schema::sigma_v0.name, spec.in_situ.sigma_v0_MPa},
                                                {schema::sigma_h0.name, spec.in_situ.sigma_h0_MPa}};
  for (const auto& kv : spec.fmu_parameters) {
    bool replaced = false;
    for (auto& existing : p)
      if (existing.first == kv.first) existing.second = kv.second, replaced = true;
    if (!replaced) p.push_back(kv);
  }
  return p;
}

std::vector<ParameterRow> read_parameter_table(const std::filesystem::path& directory,
                                               const std::string& file, const dem::config::TableReader& r,
                                               bool rticm, std::string_view key) {
  namespace surrogate = sscm::surrogates::parameter;
  const auto path = dem::config::case_path(directory, file);
  if (!std::filesystem::is_regular_file(path)) r.fail(key, fmt::format("no such file: {}", path.string()));
  dem::io::CsvTable t;
  try {
    t = dem::io::read_csv(path);
  } catch (const std::exception& e) {
    r.fail(key, e.what());
  }
  const int phi = t.column("porosity");
  if (phi < 0) r.fail(key, fmt::format("{} needs a porosity column", path.string()));
  struct Col {
    const dem::Parameter* p;
    double ParameterRow::*field;
    int index;
  };
  std::vector<Col> cols = {{&surrogate::C_m_per_MPa, &ParameterRow::C_m_per_MPa, t.column("C_m_per_MPa")}};
  for (const auto& [p, field] : {std::pair{&surrogate::cmd_factor, &ParameterRow::cmd_factor},
                                 std::pair{&surrogate::cmref_factor, &ParameterRow::cmref_factor},
                                 std::pair{&surrogate::b, &ParameterRow::b}}) {
    const int index = t.column(std::string(p->name));
    if (index >= 0 && !rticm)
      r.fail(key, fmt::format("{}: column {} is an RTiCM parameter; the linear point has only C_m_per_MPa",
                              path.string(), p->name));
    cols.push_back({p, field, index});
  }
  if (std::all_of(cols.begin(), cols.end(), [](const Col& c) { return c.index < 0; }))
    r.fail(key, fmt::format("{} has no parameter column (C_m_per_MPa{})", path.string(),
                            rticm ? ", cmd_factor, cmref_factor, b" : ""));
  std::vector<ParameterRow> rows;
  for (const auto& row : t.rows) {
    ParameterRow s;
    s.porosity = dem::io::number_field(row, phi, path.string(), "porosity");
    if (!(s.porosity > 0.0 && s.porosity < 1.0))
      throw CaseError(path.string(), fmt::format("line {}: porosity", row.line),
                      fmt::format("must be in (0, 1); got {}", dem::config::format_number(s.porosity)));
    if (!rows.empty() && !(s.porosity > rows.back().porosity))
      throw CaseError(
          path.string(), fmt::format("line {}: porosity", row.line),
          fmt::format("must increase down the table; got {} after {}", dem::config::format_number(s.porosity),
                      dem::config::format_number(rows.back().porosity)));
    for (const Col& c : cols) {
      s.*c.field = std::nan("");
      if (c.index < 0) continue;
      const double v = dem::io::number_field(row, c.index, path.string(), c.p->name);
      if (const auto violation = dem::check(*c.p, v))
        throw CaseError(path.string(), fmt::format("line {}: {}", row.line, c.p->name),
                        dem::requirement(*violation, true));
      s.*c.field = v;
    }
    if (rticm && !(std::isnan(s.cmd_factor) || std::isnan(s.cmref_factor)) &&
        !(s.cmref_factor > s.cmd_factor))
      throw CaseError(
          path.string(), fmt::format("line {}: cmref_factor", row.line),
          fmt::format("must be > cmd_factor ({}); got {}", dem::config::format_number(s.cmd_factor),
                      dem::config::format_number(s.cmref_factor)));
    rows.push_back(s);
  }
  if (rows.empty()) r.fail(key, path.string() + " has no rows");
  return rows;
}

void read_point_keys(dem::config::TableReader& r, PointSpec& spec, const std::filesystem::path& directory,
                     bool chosen) {
  if (spec.kind == PointKind::linear || spec.kind == PointKind::rticm) {
    // Defaults and ranges: coupling/surrogates/parameters.hpp, as the surrogate FMUs have them.
    namespace surrogate = sscm::surrogates::parameter;
    spec.C_m_per_MPa = r.checked_number_or(surrogate::C_m_per_MPa, surrogate::C_m_per_MPa.default_value);
    spec.in_situ.poisson_ratio =
        r.checked_number_or(surrogate::poisson_ratio, surrogate::poisson_ratio.default_value);
    // Parameters by porosity (e.g. fitted to the digital lab: cases/study/column/).
    const std::string file = r.string_or("parameter_table", "");
    if (!file.empty()) {
      auto rows = read_parameter_table(directory, file, r, spec.kind == PointKind::rticm, "parameter_table");
      spec.parameter_table = std::move(rows), spec.parameter_table_file = file;
    }
  }
  if (spec.kind == PointKind::rticm) {
    namespace surrogate = sscm::surrogates::parameter;
    rticm::Parameters& p = spec.rticm;
    p.cmd_factor = r.checked_number_or(surrogate::cmd_factor, p.cmd_factor);
    p.cmref_factor = r.checked_number_or(surrogate::cmref_factor, p.cmref_factor);
    r.check_range(surrogate::cmref_factor.name, p.cmref_factor,
                  dem::Interval{p.cmd_factor, surrogate::cmref_factor.range.hi, true, false});
    p.b = r.checked_number_or(surrogate::b, p.b);
    p.sigma_ref_rate_MPa_per_yr =
        r.checked_number_or(surrogate::sigma_ref_rate_MPa_per_yr, p.sigma_ref_rate_MPa_per_yr);
  }
  if (spec.kind == PointKind::rve) {
    // Grain sizes follow the sample porosity (dem::contact::grain_size_group, as the lab's
    // uniaxial sweep) unless both are given.
    spec.grain_sizes_by_porosity = !read_rve_keys(r, spec.rve);
    // A floor on each class's grain count (0: none): a class whose sample at size_factor would
    // hold fewer grains gets a larger box (fit_to_class).
    spec.min_grains = r.integer_or("min_grains", 0);
    r.check_range("min_grains", static_cast<double>(spec.min_grains), 0.0, 1e6, false, false);
  }
  if (spec.kind == PointKind::fmu) {
    const std::string fmu = r.string_or("fmu_file", "");
    if (fmu.empty()) r.fail("fmu_file", "missing required key (the .fmu file, relative to the case file)");
    spec.fmu_path = dem::config::case_path(directory, fmu);
    if (chosen && !std::filesystem::exists(spec.fmu_path))
      r.fail("fmu_file", fmt::format("no such file: {}", spec.fmu_path.string()));
    if (const toml::node* n = r.node("parameters")) {
      const toml::table* t = n->as_table();
      if (!t) r.fail("parameters", "must be a table of NAME = number");
      for (auto&& [k, v] : *t) {
        double x = 0.0;
        if (const auto* f = v.as_floating_point())
          x = f->get();
        else if (const auto* i = v.as_integer())
          x = static_cast<double>(i->get());
        else if (const auto* b = v.as_boolean())
          x = b->get() ? 1.0 : 0.0;
        else
          r.fail(fmt::format("parameters.{}", k.str()), "must be a number or a boolean");
        spec.fmu_parameters.emplace_back(std::string(k.str()), x);
      }
      (void)r.subtable("parameters");
    }
  }
}

double parameter_at(const std::vector<ParameterRow>& table, double phi, double ParameterRow::*f,
                    double keep) {
  phi = std::clamp(phi, table.front().porosity, table.back().porosity);
  std::size_t j = 0;
  while (j + 2 < table.size() && table[j + 1].porosity < phi) ++j;
  const ParameterRow& a = table[j];
  const ParameterRow& b = table.size() > 1 ? table[j + 1] : table[j];
  const double t = b.porosity > a.porosity ? (phi - a.porosity) / (b.porosity - a.porosity) : 0.0;
  const double va = a.*f, vb = b.*f;
  return std::isnan(va) || std::isnan(vb) ? keep : va + t * (vb - va);
}

std::int64_t rve_sample_grains(const PointSpec& spec, double sample_porosity) {
  return rve_fmu::sample_grains(spec.rve, sample_porosity);
}

double fit_to_class(PointSpec& spec, double porosity) {
  // A correlated DEM sample is held inside the correlations' porosity range (Fig. 9).
  double sample_porosity = porosity;
  if (spec.kind == PointKind::rve && spec.rve.correlated_material) {
    sample_porosity = rve_fmu::correlated_porosity(porosity);
    if (sample_porosity != porosity)
      spec.name +=
          fmt::format(" [sample at porosity {:.2f}: the correlations' range is 0.10-0.30]", sample_porosity);
  }
  spec.in_situ.porosity = sample_porosity;
  if (spec.kind == PointKind::rve && spec.grain_sizes_by_porosity) {
    rve_fmu::grain_sizes_of(rve_fmu::correlated_porosity(sample_porosity), spec.rve);
  }
  if (spec.kind == PointKind::rve && spec.min_grains > 0) {
    // The grain count grows with the cube of the size factor: raise the factor until the count
    // reaches min_grains (a class that already holds as many keeps its factor).
    const std::int64_t grains = rve_sample_grains(spec, sample_porosity);
    if (grains < spec.min_grains) {
      const double factor = spec.rve.size_factor *
                            std::cbrt(static_cast<double>(spec.min_grains) / static_cast<double>(grains)) *
                            (1.0 + 1e-12);
      spec.name += fmt::format(" [size factor {:.3f}: {} grains at {:g} are below min_grains = {}]", factor,
                               grains, spec.rve.size_factor, spec.min_grains);
      spec.rve.size_factor = factor;
    }
  }
  if (!spec.parameter_table.empty()) {
    const std::vector<ParameterRow>& table = spec.parameter_table;
    const double phi = std::clamp(porosity, table.front().porosity, table.back().porosity);
    if (phi != porosity) spec.name += fmt::format(" [parameters of porosity {:.3f}: the table's end]", phi);
    auto at = [&](double ParameterRow::*f, double keep) { return parameter_at(table, porosity, f, keep); };
    spec.C_m_per_MPa = at(&ParameterRow::C_m_per_MPa, spec.C_m_per_MPa);
    spec.rticm.cmd_factor = at(&ParameterRow::cmd_factor, spec.rticm.cmd_factor);
    spec.rticm.cmref_factor = at(&ParameterRow::cmref_factor, spec.rticm.cmref_factor);
    spec.rticm.b = at(&ParameterRow::b, spec.rticm.b);
  }
  return sample_porosity;
}

namespace {
// A DEM trial's time per grain (ms), about the same at every porosity in the column: 0.028-0.036 ms
// over the 31 samples (13-26.4 %) of the full-size reference's case at size 0.45, 20 steps, AMD
// EPYC (summary.json's points). A denser sample has more contacts per grain but takes smaller
// strain steps (it is stiffer), and the two about cancel.
constexpr double kTrialMsPerGrain = 0.03;
}  // namespace

double point_cost(const PointSpec& spec) {
  switch (spec.kind) {
    case PointKind::linear:
      return 1.0;
    case PointKind::rticm:
      return 10.0;
    case PointKind::rve:
      return static_cast<double>(rve_sample_grains(spec, spec.in_situ.porosity)) * kTrialMsPerGrain;
    case PointKind::fmu:
      return is_dem(spec) ? 1e4 : 10.0;
  }
  return 1.0;
}

std::optional<dem::Interval> porosity_range(const PointSpec& spec) {
  if (is_dem(spec)) return dem::packing::parameter::porosity.range;
  return std::nullopt;
}

const dem::Parameter& grain_density() { return dem::packing::parameter::density_kg_m3; }
const dem::Interval& in_situ_stress_range() { return dem::rve::parameter::kInSituStressMPa; }
double max_point_threads() { return dem::rve::parameter::threads.range.hi; }

bool read_rve_keys(dem::config::TableReader& r, rve_fmu::PointSettings& s) {
  namespace sample = dem::packing::parameter;
  const bool both_grain_sizes = r.has(sample::d_min_um.name) && r.has(sample::d_max_um.name);
  s.d_min_um = r.checked_number_or(sample::d_min_um, s.d_min_um);
  s.d_max_um = r.checked_number_or(sample::d_max_um, s.d_max_um);
  r.check_range(sample::d_max_um.name, s.d_max_um,
                dem::Interval{s.d_min_um, sample::d_max_um.range.hi, false, sample::d_max_um.range.hi_open});
  const bool correlated = r.boolean_or(rve_fmu::parameter::correlated_material.name, true);
  for (const rve_fmu::PointField& f : rve_fmu::kPointFields) {
    const dem::Parameter& p = *f.field.parameter;
    if (!f.column || f.role == rve_fmu::PointRole::in_situ || &p == &sample::d_min_um ||
        &p == &sample::d_max_um)
      continue;
    const bool table1 =
        std::any_of(dem::contact::kSscmParameters.begin(), dem::contact::kSscmParameters.end(),
                    [&](const auto& e) { return e.table1 && e.paper == &p; });
    if (table1 && correlated && r.has(p.name))
      r.fail(p.name, "applies only when correlated_material = false (the porosity correlations give it)");
    const double value = r.value_or(p, f.field.type(), rve_fmu::column_default(f));
    // A derived default's sentinel (point_fields.hpp) stands for the lab's derived default.
    if (f.field.type() != dem::ValueType::boolean && !rve_fmu::is_derived(f, value)) r.check_range(p, value);
    f.field.set(s, value);
  }
  return both_grain_sizes;
}

std::shared_ptr<importer::Fmu> PointFactory::fmu(const std::filesystem::path& path) {
  std::lock_guard lock(mutex_);
  auto& slot = fmus_[path];
  if (!slot) slot = importer::Fmu::open(path);
  return slot;
}

std::unique_ptr<MaterialPoint> PointFactory::make(const PointSpec& spec) {
  switch (spec.kind) {
    case PointKind::linear:
      return std::make_unique<LinearPoint>(spec.C_m_per_MPa, spec.in_situ);
    case PointKind::rticm:
      return std::make_unique<RticmPoint>(rticm_of(spec), spec.in_situ);
    case PointKind::rve:
      return rve_fmu::RvePoint::uniaxial(rve_of(spec), log_of(spec));
    case PointKind::fmu:
      return std::make_unique<FmuMaterialPoint>(fmu(spec.fmu_path), spec.name, fmu_parameters_of(spec),
                                                FmuPointOptions{spec.verbose});
  }
  throw std::logic_error("PointFactory::make: unknown kind");
}

std::unique_ptr<MaterialPoint> PointFactory::restore(const PointSpec& spec,
                                                     std::span<const std::byte> bytes) {
  const CheckpointHeader h = parse_checkpoint(bytes);
  if (h.kind != to_string(spec.kind))
    throw std::runtime_error(fmt::format("{}: the checkpoint holds a '{}' point, the case asks for '{}'",
                                         spec.name, h.kind, to_string(spec.kind)));
  switch (spec.kind) {
    case PointKind::linear:
      return LinearPoint::from_checkpoint(spec.C_m_per_MPa, spec.in_situ, bytes);
    case PointKind::rticm:
      return RticmPoint::from_checkpoint(rticm_of(spec), spec.in_situ, bytes);
    case PointKind::rve:
      return rve_fmu::RvePoint::from_checkpoint(rve_of(spec), bytes, log_of(spec));
    case PointKind::fmu:
      return FmuMaterialPoint::from_checkpoint(fmu(spec.fmu_path), spec.name, bytes,
                                               FmuPointOptions{spec.verbose});
  }
  throw std::logic_error("PointFactory::restore: unknown kind");
}

}  // namespace sscm::coupling
