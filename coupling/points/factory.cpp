#include "coupling/points/factory.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iostream>

#include "coupling/points/fmu_point.hpp"
#include "coupling/rve_fmu/point_fields.hpp"

namespace sscm::coupling {
namespace {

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
    if (f.field.type() != dem::ValueType::boolean) r.check_range(p, value);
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
      return std::make_unique<RveMaterialPoint>(rve_of(spec), log_of(spec));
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
      return RveMaterialPoint::from_checkpoint(rve_of(spec), bytes, log_of(spec));
    case PointKind::fmu:
      return FmuMaterialPoint::from_checkpoint(fmu(spec.fmu_path), spec.name, bytes,
                                               FmuPointOptions{spec.verbose});
  }
  throw std::logic_error("PointFactory::restore: unknown kind");
}

}  // namespace sscm::coupling
