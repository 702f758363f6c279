// MPI packing of the material points' answers; see exchange.hpp.
#include "reservoir/exchange.hpp"

#include <algorithm>
#include <stdexcept>

namespace sscm::reservoir {
namespace {

// One trial into its class's fields (the DEM fields stay zero for a continuum point).
void pack_trial(const coupling::Trial& t, double* d) {
  using F = ClassResponses;
  d[F::sigma_v] = t.response.sigma_v_Pa;
  d[F::sigma_h] = t.response.sigma_h_Pa;
  d[F::tangent] = t.response.tangent_Pa;
  d[F::tangent_exact] = t.response.tangent_exact ? 1.0 : 0.0;
  d[F::porosity] = t.response.porosity;
  d[F::eps_vol] = t.response.eps_vol;
  d[F::refusal_code] = static_cast<double>(t.refusal);
  if (t.dem) {
    d[F::has_dem] = 1.0;
    d[F::broken_grains] = static_cast<double>(t.dem->broken_grains);
    d[F::contacts] = static_cast<double>(t.dem->contacts);
    d[F::unbalanced] = t.dem->unbalanced_ratio;
    d[F::inertial] = t.dem->inertial_number;
    d[F::particle_steps] = t.dem->particle_steps;
  }
}

// The strongest refusal over the classes: the first class that refused, unless a later one
// reports a material failure (which outranks a cut request).
void resolve_refusal(ClassResponses& r, std::size_t class_count) {
  r.refused_class = -1;
  r.refusal = coupling::Refusal::none;
  for (std::size_t k = 0; k < class_count; ++k) {
    const auto code = static_cast<coupling::Refusal>(static_cast<int>(r.at(k, ClassResponses::refusal_code)));
    if (code == coupling::Refusal::none) continue;
    if (r.refused_class < 0 || code == coupling::Refusal::material_failure) {
      if (r.refusal != coupling::Refusal::material_failure) r.refused_class = static_cast<int>(k);
      r.refusal = std::max(r.refusal, code);
    }
  }
}

}  // namespace

ClassResponses exchange_trials(std::span<const coupling::Trial> trials, const std::vector<int>& local_classes,
                               const std::vector<PointClass>& classes, MPI_Comm comm) {
  ClassResponses r;
  std::vector<double> mine(classes.size() * ClassResponses::field_count, 0.0);
  for (std::size_t m = 0; m < local_classes.size(); ++m) {
    const coupling::Trial& t = trials[m];
    const auto k = static_cast<std::size_t>(local_classes[m]);
    pack_trial(t, &mine[k * ClassResponses::field_count]);
    if (!t.ok() && r.reason.empty()) r.reason = classes[k].spec.name + ": " + t.reason;
  }
  r.data.assign(mine.size(), 0.0);
  MPI_Allreduce(mine.data(), r.data.data(), static_cast<int>(mine.size()), MPI_DOUBLE, MPI_SUM, comm);
  resolve_refusal(r, classes.size());
  return r;
}

CommittedResponses exchange_committed(const coupling::PointSet& points, const std::vector<int>& local_classes,
                                      std::size_t class_count, MPI_Comm comm) {
  std::vector<double> mine(class_count * 3, 0.0), all(class_count * 3, 0.0);
  for (std::size_t m = 0; m < local_classes.size(); ++m) {
    const auto& resp = points[m].committed().response;
    const auto k = static_cast<std::size_t>(local_classes[m]);
    mine[3 * k] = resp.sigma_v_Pa;
    mine[3 * k + 1] = resp.sigma_h_Pa;
    mine[3 * k + 2] = resp.tangent_Pa;
  }
  MPI_Allreduce(mine.data(), all.data(), static_cast<int>(all.size()), MPI_DOUBLE, MPI_SUM, comm);
  CommittedResponses c;
  for (std::size_t k = 0; k < class_count; ++k) {
    c.sigma_v_Pa.push_back(all[3 * k]);
    c.sigma_h_Pa.push_back(all[3 * k + 1]);
    c.tangent_Pa.push_back(all[3 * k + 2]);
  }
  return c;
}

std::string broadcast_reason(const ClassResponses& r, const std::vector<PointClass>& classes, MPI_Comm comm) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const int owner = r.refused_class >= 0 ? classes[static_cast<std::size_t>(r.refused_class)].rank : 0;
  int len = rank == owner ? static_cast<int>(r.reason.size()) : 0;
  MPI_Bcast(&len, 1, MPI_INT, owner, comm);
  std::string s(static_cast<std::size_t>(len), ' ');
  if (rank == owner) s = r.reason;
  if (len > 0) MPI_Bcast(s.data(), len, MPI_CHAR, owner, comm);
  return s;
}

std::vector<std::vector<std::byte>> gather_point_bytes(const coupling::PointSet& points,
                                                       const std::vector<int>& local_classes,
                                                       const std::vector<PointClass>& classes,
                                                       MPI_Comm comm) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  std::vector<std::vector<std::byte>> all(classes.size());
  for (std::size_t k = 0; k < classes.size(); ++k) {
    const int owner = classes[k].rank;
    std::vector<std::byte> bytes;
    if (rank == owner) {
      const auto m = static_cast<std::size_t>(
          std::find(local_classes.begin(), local_classes.end(), static_cast<int>(k)) - local_classes.begin());
      bytes = points[m].checkpoint();
    }
    if (owner != 0) {
      long n = static_cast<long>(bytes.size());
      if (rank == owner) {
        MPI_Send(&n, 1, MPI_LONG, 0, 1, comm);
        MPI_Send(bytes.data(), static_cast<int>(n), MPI_BYTE, 0, 2, comm);
      } else if (rank == 0) {
        MPI_Recv(&n, 1, MPI_LONG, owner, 1, comm, MPI_STATUS_IGNORE);
        bytes.resize(static_cast<std::size_t>(n));
        MPI_Recv(bytes.data(), static_cast<int>(n), MPI_BYTE, owner, 2, comm, MPI_STATUS_IGNORE);
      }
    }
    if (rank == 0) all[k] = std::move(bytes);
  }
  return all;
}

long total_trials(const coupling::PointSet& points, MPI_Comm comm) {
  long mine = 0, all = 0;
  for (std::size_t m = 0; m < points.size(); ++m) mine += points[m].trials_computed();
  MPI_Allreduce(&mine, &all, 1, MPI_LONG, MPI_SUM, comm);
  return all;
}

std::vector<double> by_class(const std::vector<int>& local_classes, std::size_t class_count,
                             const std::function<double(std::size_t)>& value, MPI_Comm comm) {
  std::vector<double> mine(class_count, 0.0), all(class_count, 0.0);
  for (std::size_t m = 0; m < local_classes.size(); ++m)
    mine[static_cast<std::size_t>(local_classes[m])] = value(m);
  MPI_Allreduce(mine.data(), all.data(), static_cast<int>(class_count), MPI_DOUBLE, MPI_SUM, comm);
  return all;
}

std::vector<double> of_every_rank(double value, MPI_Comm comm) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  std::vector<double> all(static_cast<std::size_t>(size), 0.0);
  MPI_Allgather(&value, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, comm);
  return all;
}

double max_over_ranks(double value, MPI_Comm comm) {
  double all = 0.0;
  MPI_Allreduce(&value, &all, 1, MPI_DOUBLE, MPI_MAX, comm);
  return all;
}

void run_on_every_rank(const std::function<void()>& body, MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  std::string message;
  bool failed = false;
  try {
    body();
  } catch (const std::exception& e) {
    failed = true;
    message = e.what();
  }
  int mine = failed ? rank : size, first = size;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == size) return;
  long n = static_cast<long>(message.size());
  MPI_Bcast(&n, 1, MPI_LONG, first, comm);
  message.resize(static_cast<std::size_t>(n));
  MPI_Bcast(message.data(), static_cast<int>(n), MPI_CHAR, first, comm);
  throw std::runtime_error(message);
}

int ranks_on_node(MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  MPI_Comm node = MPI_COMM_NULL;
  int on_node = size;
  if (MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node) == MPI_SUCCESS &&
      node != MPI_COMM_NULL) {
    MPI_Comm_size(node, &on_node);
    MPI_Comm_free(&node);
  }
  return on_node;
}

}  // namespace sscm::reservoir
