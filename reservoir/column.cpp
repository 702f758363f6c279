#include "reservoir/column.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "dem/io/case_error.hpp"

namespace sscm::reservoir {

double ColumnGeometry::pore_pressure_Pa(std::size_t i, double p_ref_Pa) const {
  const double rho_f = gas ? fluid_density0_kg_m3 * p_ref_Pa / start_pressure_ref_Pa : fluid_density0_kg_m3;
  return p_ref_Pa + rho_f * gravity_m_s2 * (cells[i].mid_m - pressure_reference_depth_m);
}

std::string describe_cell(const Cell& cell) {
  return fmt::format("block {} ({:.1f}-{:.1f} m)", cell.block, cell.top_m, cell.bottom_m);
}

ColumnGeometry build_column(const ColumnCase& c, const PressureHistory& history) {
  ColumnGeometry g;
  g.biot = c.biot;
  g.start_pressure_ref_Pa = history.pressure_Pa(static_cast<double>(c.start_day));
  g.pressure_reference_depth_m = c.pressure_reference_depth_m;
  g.fluid_density0_kg_m3 = c.fluid_density_kg_m3;
  g.gas = c.gas;
  if (g.gas && !(g.start_pressure_ref_Pa > 0.0))
    throw dem::config::CaseError(c.file, "pressure.fluid", "a gas needs a positive start pressure");
  for (const Block& b : c.blocks) {
    Cell cell;
    cell.block = b.id;
    cell.top_m = b.top_m;
    cell.bottom_m = b.bottom_m;
    cell.thickness_m = b.bottom_m - b.top_m;
    cell.mid_m = 0.5 * (b.top_m + b.bottom_m);
    cell.porosity = b.porosity;
    cell.bulk_density_kg_m3 = c.bulk_density_kg_m3 ? *c.bulk_density_kg_m3
                                                   : (1.0 - b.porosity) * c.grain_density_kg_m3 +
                                                         b.porosity * c.fluid_density_kg_m3;
    g.cells.push_back(cell);
  }
  // Weight (Pa) of the column from its top down to depth z: through the cells, with the
  // nearest cell's density above the top or below the base.
  auto weight_to = [&](double z) {
    const double top = g.cells.front().top_m;
    if (z <= top) return g.cells.front().bulk_density_kg_m3 * gravity_m_s2 * (z - top);
    double w = 0.0;
    for (const Cell& cell : g.cells) {
      const double below = std::min(z, cell.bottom_m) - cell.top_m;
      if (below <= 0.0) break;
      w += cell.bulk_density_kg_m3 * gravity_m_s2 * below;
    }
    if (z > g.cells.back().bottom_m)
      w += g.cells.back().bulk_density_kg_m3 * gravity_m_s2 * (z - g.cells.back().bottom_m);
    return w;
  };
  const double z_ref = c.stress_reference_depth_m;
  const double rho_f0 = c.fluid_density_kg_m3;
  const double p0_at_ref =
      g.start_pressure_ref_Pa + rho_f0 * gravity_m_s2 * (z_ref - g.pressure_reference_depth_m);
  g.sigma_top_Pa = c.sigma_v_eff_ref_Pa + c.biot * p0_at_ref - weight_to(z_ref);
  double above = 0.0;  // weight of the cells above the current one
  for (std::size_t i = 0; i < g.cells.size(); ++i) {
    Cell& cell = g.cells[i];
    const double w = cell.bulk_density_kg_m3 * gravity_m_s2 * cell.thickness_m;
    cell.sigma_v_total_Pa = g.sigma_top_Pa + above + 0.5 * w;
    above += w;
    cell.sigma_v0_eff_Pa = cell.sigma_v_total_Pa - c.biot * g.pore_pressure_Pa(i, g.start_pressure_ref_Pa);
    cell.sigma_h0_eff_Pa =
        c.sigma_h_eff_ref_Pa + c.horizontal_ratio * (cell.sigma_v0_eff_Pa - c.sigma_v_eff_ref_Pa);
    if (!(cell.sigma_v0_eff_Pa > 0.0) || !(cell.sigma_h0_eff_Pa > 0.0))
      throw dem::config::CaseError(
          c.file, "stress",
          fmt::format("{} starts at sigma_v' = {:.3f} MPa, sigma_h' = {:.3f} MPa: both must be > 0 (check "
                      "the reference "
                      "stresses, densities and pressure)",
                      describe_cell(cell), cell.sigma_v0_eff_Pa * 1e-6, cell.sigma_h0_eff_Pa * 1e-6));
  }
  return g;
}

std::vector<PointClass> group_cells(const ColumnCase& c, ColumnGeometry& g, int ranks) {
  std::vector<PointClass> classes;
  const double width = c.class_porosity_width, tol = c.class_stress_tolerance_Pa;
  auto key = [&](double phi) { return width > 0.0 ? std::llround(phi / width) : 0ll; };
  for (std::size_t i = 0; i < g.cells.size(); ++i) {
    Cell& cell = g.cells[i];
    int found = -1;
    if (width > 0.0) {
      for (std::size_t k = 0; k < classes.size() && found < 0; ++k) {
        const Cell& first = g.cells[static_cast<std::size_t>(classes[k].cells.front())];
        if (key(first.porosity) == key(cell.porosity) &&
            std::abs(first.sigma_v0_eff_Pa - cell.sigma_v0_eff_Pa) <= tol &&
            std::abs(first.sigma_h0_eff_Pa - cell.sigma_h0_eff_Pa) <= tol)
          found = static_cast<int>(k);
      }
    }
    if (found < 0) {
      classes.emplace_back();
      found = static_cast<int>(classes.size()) - 1;
    }
    classes[static_cast<std::size_t>(found)].cells.push_back(static_cast<int>(i));
    cell.point_class = found;
  }
  for (std::size_t k = 0; k < classes.size(); ++k) {
    PointClass& pc = classes[k];
    double h = 0.0;
    for (int i : pc.cells) h += g.cells[static_cast<std::size_t>(i)].thickness_m;
    for (int i : pc.cells) {
      const Cell& cell = g.cells[static_cast<std::size_t>(i)];
      const double w = cell.thickness_m / h;
      pc.weights.push_back(w);
      pc.porosity += w * cell.porosity;
      pc.sigma_v0_eff_Pa += w * cell.sigma_v0_eff_Pa;
      pc.sigma_h0_eff_Pa += w * cell.sigma_h0_eff_Pa;
    }
    pc.spec = c.material;
    pc.spec.name = pc.cells.size() == 1 ? describe_cell(g.cells[static_cast<std::size_t>(pc.cells.front())])
                                        : fmt::format("class {} ({} blocks, porosity {:.3f})", k + 1,
                                                      pc.cells.size(), pc.porosity);
    // The point kind fits its spec to the class (coupling::fit_to_class: a DEM sample's porosity,
    // grain sizes and box; a surrogate's parameters by porosity).
    pc.sample_porosity = coupling::fit_to_class(pc.spec, pc.porosity);
    if (!c.class_scaling_table.empty() && pc.cells.size() > 1) {
      // Each cell strains C_m(its porosity) / C_m(the point's) times its point's strain.
      const double c_point =
          coupling::parameter_at(c.class_scaling_table, pc.sample_porosity, &SurrogateRow::C_m_per_MPa, 1.0);
      for (int i : pc.cells) {
        Cell& cell = g.cells[static_cast<std::size_t>(i)];
        cell.compliance_scale =
            coupling::parameter_at(c.class_scaling_table, cell.porosity, &SurrogateRow::C_m_per_MPa, 1.0) /
            c_point;
      }
    }
    pc.spec.in_situ.sigma_v0_MPa = pc.sigma_v0_eff_Pa * 1e-6;
    pc.spec.in_situ.sigma_h0_MPa = pc.sigma_h0_eff_Pa * 1e-6;
    pc.cost = coupling::point_cost(pc.spec);
  }
  // Largest first onto the least loaded rank (ties: the lower class index, the lower rank).
  std::vector<std::size_t> order(classes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return classes[a].cost > classes[b].cost; });
  std::vector<double> load(static_cast<std::size_t>(std::max(1, ranks)), 0.0);
  for (std::size_t k : order) {
    const auto r = static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    classes[k].rank = static_cast<int>(r);
    load[r] += classes[k].cost;
  }
  return classes;
}

}  // namespace sscm::reservoir
