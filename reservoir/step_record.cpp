// The step records in HDF5; see step_record.hpp.
#include "reservoir/step_record.hpp"

#include <fmt/format.h>

#include "reservoir/content_hash.hpp"

namespace sscm::reservoir {
namespace {

// A per-record vector member, its dataset name, unit, and whether it runs over cells or classes.
struct PerRecord {
  std::vector<double> StepRecord::*member;
  const char* name;
  const char* unit;
  bool per_cell;
};
constexpr PerRecord kPerRecord[] = {
    {&StepRecord::eps, "strain", "1 (shortening positive)", true},
    {&StepRecord::sigma_v_eff_Pa, "sigma_v_eff", "Pa", true},
    {&StepRecord::sigma_h_eff_Pa, "sigma_h_eff", "Pa", true},
    {&StepRecord::pore_pressure_Pa, "pore_pressure", "Pa", true},
    {&StepRecord::point_porosity, "point_porosity", "1", false},
    {&StepRecord::broken_grains, "point_broken_grains", "(NaN: not a DEM point)", false},
    {&StepRecord::unbalanced, "point_unbalanced_ratio", "1", false},
    {&StepRecord::particle_steps, "point_particle_steps", "", false},
};

}  // namespace

void write_records(dem::io::H5File& f, const std::string& group, const std::vector<StepRecord>& records,
                   std::size_t cells, std::size_t classes) {
  std::vector<double> day, p, comp, res, err, its, cuts, trials, output;
  for (const auto& s : records) {
    day.push_back(s.day);
    p.push_back(s.pressure_ref_Pa);
    comp.push_back(s.total_compaction_m);
    res.push_back(s.residual_norm_Pa);
    err.push_back(s.stress_error_Pa);
    its.push_back(s.newton_iterations);
    cuts.push_back(s.cuts);
    trials.push_back(static_cast<double>(s.trials));
    output.push_back(s.output ? 1.0 : 0.0);
  }
  write_checked(f, group, "day", day, {}, "d (days from 1970-01-01)");
  write_checked(f, group, "reservoir_pressure", p, {}, "Pa");
  write_checked(f, group, "total_compaction", comp, {}, "m");
  write_checked(f, group, "residual_norm", res, {}, "Pa (||F||_2 at the converged state)");
  write_checked(f, group, "largest_stress_error", err, {},
                "Pa (the largest block stress error at the converged state, the solvers' test)");
  write_checked(f, group, "newton_iterations", its, {}, "");
  write_checked(f, group, "cuts", cuts, {}, "");
  write_checked(f, group, "material_point_steps", trials, {}, "");
  write_checked(f, group, "output_date", output, {}, "");
  for (const PerRecord& q : kPerRecord) {
    std::vector<double> all;
    for (const auto& s : records) all.insert(all.end(), (s.*q.member).begin(), (s.*q.member).end());
    write_checked(f, group, q.name, all, {records.size(), q.per_cell ? cells : classes}, q.unit);
  }
}

std::vector<StepRecord> read_records(const dem::io::H5File& f, const std::string& group, std::size_t cells,
                                     std::size_t classes) {
  // Every array checked against its checksum and its length (steps, or steps x cells or classes).
  const auto day = read_checked_doubles(f, group + "/day");
  const std::size_t steps = day.size();
  auto read = [&](const char* name, std::size_t per_step) {
    const std::string path = group + "/" + name;
    std::vector<double> v = read_checked_doubles(f, path);
    if (v.size() != steps * per_step)
      throw DamagedFile(fmt::format("{}: dataset {} holds {} values; {} steps of {} expected",
                                    f.path().string(), path, v.size(), steps, per_step));
    return v;
  };
  const auto p = read("reservoir_pressure", 1), comp = read("total_compaction", 1);
  const auto its = read("newton_iterations", 1), cuts = read("cuts", 1);
  const auto trials = read("material_point_steps", 1), output = read("output_date", 1);
  const auto res = read("residual_norm", 1), err = read("largest_stress_error", 1);
  std::vector<StepRecord> records(day.size());
  for (std::size_t s = 0; s < day.size(); ++s) {
    StepRecord& r = records[s];
    r.day = day[s];
    r.pressure_ref_Pa = p[s];
    r.total_compaction_m = comp[s];
    r.residual_norm_Pa = res[s];
    r.stress_error_Pa = err[s];
    r.newton_iterations = static_cast<int>(its[s]);
    r.cuts = static_cast<int>(cuts[s]);
    r.trials = static_cast<long>(trials[s]);
    r.output = output[s] != 0.0;
  }
  for (const PerRecord& q : kPerRecord) {
    const std::size_t n = q.per_cell ? cells : classes;
    const auto all = read(q.name, n);
    for (std::size_t s = 0; s < records.size(); ++s)
      records[s].*q.member = std::vector<double>(all.begin() + static_cast<long>(s * n),
                                                 all.begin() + static_cast<long>((s + 1) * n));
  }
  return records;
}

}  // namespace sscm::reservoir
