#include "coupling/points/factory.hpp"

#include <fmt/format.h>

#include <iostream>

#include "coupling/points/fmu_point.hpp"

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
