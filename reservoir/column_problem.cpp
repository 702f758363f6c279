// The column's equilibrium problem; see column_problem.hpp and solver.hpp for the equations.
#include "reservoir/column_problem.hpp"

#include <algorithm>
#include <cmath>

namespace sscm::reservoir {

ColumnProblem::ColumnProblem(const ColumnGeometry& geometry, const std::vector<PointClass>& classes,
                             MPI_Comm comm, int threads)
    : geometry_(geometry), classes_(classes), comm_(comm), points_(threads) {
  int rank = 0;
  MPI_Comm_rank(comm_, &rank);
  for (std::size_t k = 0; k < classes_.size(); ++k)
    if (classes_[k].rank == rank) local_classes_.push_back(static_cast<int>(k));
}

void ColumnProblem::gather_committed() {
  const CommittedResponses all = exchange_committed(points_, local_classes_, classes_.size(), comm_);
  states_.tangent_Pa.resize(classes_.size());
  for (std::size_t k = 0; k < classes_.size(); ++k) {
    const double t = all.tangent_Pa[k];
    // A committed tangent that is not a positive number keeps the last good one.
    states_.tangent_Pa[k] =
        std::isfinite(t) && t > 0.0 ? t : (states_.tangent_Pa[k] > 0.0 ? states_.tangent_Pa[k] : 1e10);
  }
  if (states_.sigma0_Pa.empty()) {
    states_.sigma0_Pa = all.sigma_v_Pa;
    states_.sigma_h0_Pa = all.sigma_h_Pa;
    states_.offset_tangent_Pa = states_.tangent_Pa;  // the in-situ tangents, held for the run
  }
}

void ColumnProblem::set_step(double dt_s, double pressure_ref_end_Pa, bool reverses) {
  dt_s_ = dt_s;
  pressure_ref_end_Pa_ = pressure_ref_end_Pa;
  reverses_ = reverses;
}

ColumnStrains ColumnProblem::strains(std::span<const double> u) const {
  ColumnStrains s;
  s.cell.resize(cells());
  for (std::size_t i = 0; i < cells(); ++i) s.cell[i] = (u[i] - u[i + 1]) / geometry_.cells[i].thickness_m;
  s.point_class.assign(classes_.size(), 0.0);
  for (std::size_t k = 0; k < classes_.size(); ++k)
    for (std::size_t m = 0; m < classes_[k].cells.size(); ++m) {
      const auto i = static_cast<std::size_t>(classes_[k].cells[m]);
      s.point_class[k] += classes_[k].weights[m] * s.cell[i] / geometry_.cells[i].compliance_scale;
    }
  return s;
}

Evaluation ColumnProblem::evaluate(std::span<const double> u) {
  ColumnStrains s = strains(u);
  std::vector<double> class_strains = s.point_class;
  return run_trials(u, std::move(s), std::move(class_strains));
}

Evaluation ColumnProblem::evaluate(std::span<const double> u, std::vector<double> class_strains) {
  return run_trials(u, strains(u), std::move(class_strains));
}

Evaluation ColumnProblem::run_trials(std::span<const double> u, ColumnStrains s,
                                     std::vector<double> class_strains) {
  Evaluation e;
  e.u_m.assign(u.begin(), u.end());
  e.strains = std::move(s);
  e.trialled_strains = std::move(class_strains);
  const std::vector<double> local = local_strains(e.trialled_strains);
  e.responses = exchange_trials(points_.trials(local, dt_s_), local_classes_, classes_, comm_);
  return e;
}

std::vector<double> ColumnProblem::local_strains(const std::vector<double>& class_strains) const {
  std::vector<double> local;
  for (int k : local_classes_) local.push_back(class_strains[static_cast<std::size_t>(k)]);
  return local;
}

void ColumnProblem::commit(const Evaluation& e) {
  points_.commit(local_strains(e.trialled_strains), dt_s_);
  gather_committed();
}

std::vector<double> ColumnProblem::cell_sigma_v(const Evaluation& e) const {
  std::vector<double> sigma(cells());
  for (std::size_t i = 0; i < cells(); ++i) {
    const Cell& cell = geometry_.cells[i];
    const auto k = static_cast<std::size_t>(cell.point_class);
    sigma[i] =
        e.responses.at(k, ClassResponses::sigma_v) + (cell.sigma_v0_eff_Pa - states_.sigma0_Pa[k]) +
        states_.offset_tangent_Pa[k] * (e.strains.cell[i] / cell.compliance_scale - e.strains.point_class[k]);
  }
  return sigma;
}

std::vector<double> ColumnProblem::cell_sigma_h(const Evaluation& e) const {
  std::vector<double> sigma(cells());
  for (std::size_t i = 0; i < cells(); ++i) {
    const Cell& cell = geometry_.cells[i];
    const auto k = static_cast<std::size_t>(cell.point_class);
    sigma[i] = e.responses.at(k, ClassResponses::sigma_h) + (cell.sigma_h0_eff_Pa - states_.sigma_h0_Pa[k]);
  }
  return sigma;
}

// F_0 = sigma_0 - sigma_top - g rho_0 h_0 / 2; F_j = sigma_j - sigma_{j-1} - g (rho_{j-1} h_{j-1} +
// rho_j h_j) / 2; F_N = k_N u_N, with the total stress sigma_i = sigma'_i + alpha p_i(t).
std::vector<double> ColumnProblem::residual(const Evaluation& e) const {
  const std::vector<double> sigma_eff = cell_sigma_v(e);
  const std::size_t n = cells();
  std::vector<double> sigma(n);
  for (std::size_t i = 0; i < n; ++i)
    sigma[i] = sigma_eff[i] + geometry_.biot * geometry_.pore_pressure_Pa(i, pressure_ref_end_Pa_);
  auto half_weight = [&](std::size_t i) {
    const Cell& c = geometry_.cells[i];
    return 0.5 * gravity_m_s2 * c.bulk_density_kg_m3 * c.thickness_m;
  };
  std::vector<double> F(n + 1, 0.0);
  F[0] = sigma[0] - geometry_.sigma_top_Pa - half_weight(0);
  for (std::size_t j = 1; j < n; ++j) F[j] = sigma[j] - sigma[j - 1] - half_weight(j - 1) - half_weight(j);
  F[n] = base_stiffness() * e.u_m[n];
  return F;
}

// Summed in node order on every rank: the same on every rank layout, unlike a parallel VecNorm.
double ColumnProblem::residual_norm(const Evaluation& e) const {
  double norm2 = 0.0;
  for (double f : residual(e)) norm2 += f * f;
  return std::sqrt(norm2);
}

double ColumnProblem::largest_stress_error(const Evaluation& e) const {
  return largest_stress_error(residual(e));
}

double ColumnProblem::largest_stress_error(std::span<const double> F) {
  if (F.empty()) return 0.0;
  double block_error = 0.0, largest = std::abs(F.back());
  for (std::size_t j = 0; j + 1 < F.size(); ++j) {
    block_error += F[j];
    largest = std::max(largest, std::abs(block_error));
  }
  return largest;
}

// The cells' offsets use the fixed offset tangent instead, so the Jacobian's diagonal is
// approximate (exact: w_i T_c + (1 - w_i) T_c0), which Newton tolerates.
std::vector<double> ColumnProblem::cell_stiffness(const Evaluation& e) const {
  std::vector<double> k(cells());
  for (std::size_t i = 0; i < cells(); ++i) {
    const Cell& cell = geometry_.cells[i];
    k[i] = class_tangent(e.responses, static_cast<std::size_t>(cell.point_class)) /
           (cell.thickness_m * cell.compliance_scale);
  }
  return k;
}

double ColumnProblem::base_stiffness() const {
  const Cell& base = geometry_.cells.back();
  return states_.tangent_Pa[static_cast<std::size_t>(base.point_class)] /
         (base.thickness_m * base.compliance_scale);
}

// A DEM secant of a tiny step can be noise: then the committed tangent.
double ColumnProblem::class_tangent(const ClassResponses& r, std::size_t k) const {
  return class_tangent(r.at(k, ClassResponses::tangent), k);
}

double ColumnProblem::class_tangent(double trial_tangent_Pa, std::size_t k) const {
  return std::isfinite(trial_tangent_Pa) && trial_tangent_Pa > 0.0 ? trial_tangent_Pa : states_.tangent_Pa[k];
}

}  // namespace sscm::reservoir
