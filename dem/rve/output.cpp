// The output folder of one RVE run; the layout is in output.hpp.
#include "dem/rve/output.hpp"

#include <algorithm>
#include <cstdint>
#include <variant>

#include "dem/io/csv.hpp"
#include "dem/io/h5.hpp"
#include "dem/rve/microstate.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION, generated at build time

namespace dem::rve {

io::ParticleSnapshot particle_snapshot(const Particles& p, double time_s, std::vector<double> force_N) {
  io::ParticleSnapshot snap;
  snap.time_s = time_s;
  for (std::size_t a = 0; a < p.size(); ++a) {
    snap.id.push_back(p.id[a]);
    snap.x.push_back(p.position[a].x);
    snap.y.push_back(p.position[a].y);
    snap.z.push_back(p.position[a].z);
    snap.radius.push_back(p.radius[a]);
    snap.vx.push_back(p.velocity[a].x);
    snap.vy.push_back(p.velocity[a].y);
    snap.vz.push_back(p.velocity[a].z);
  }
  snap.force_magnitude = std::move(force_N);
  return snap;
}

void write_curves_csv(const std::filesystem::path& file, const Rve& rve, const std::string& command) {
  io::write_csv(
      file, rve.curves(),
      {command + " (sscm " SSCM_VERSION ")",
       "stresses are effective, compressive positive; strains engineering, shortening positive, from the "
       "generated sample",
       "stage index -> name: see results.h5 /curves attribute stage_names or summary.json stages"});
}

namespace {

// The touching grain-grain contacts at the end of the run, and the box: what a microstate study
// reads (the distributions of F_max / F_n, dT / T_c and crack length / radius, and where the
// broken grains sit against the walls).
void write_final_contacts(io::H5File& h5, const Rve& rve) {
  std::vector<std::int64_t> id_i, id_j;
  std::vector<double> normal_force, max_force, thickness_change, crack, indented_radius, point;
  for (const ContactState& c : contact_states(rve)) {
    id_i.push_back(c.id_i);
    id_j.push_back(c.id_j);
    normal_force.push_back(c.normal_force);
    max_force.push_back(c.max_normal_force);
    thickness_change.push_back(c.clay_thickness_change);
    crack.push_back(c.crack_length);
    indented_radius.push_back(c.indented_radius);
    for (int k = 0; k < 3; ++k) point.push_back(c.contact_point[k]);
  }
  const std::size_t n = id_i.size();
  h5.write_array("/final_contacts", "id_i", id_i, {n}, "1");
  h5.write_array("/final_contacts", "id_j", id_j, {n}, "1");
  h5.write_array("/final_contacts", "normal_force", normal_force, {n}, "N");
  h5.write_array("/final_contacts", "max_normal_force", max_force, {n}, "N");
  h5.write_array("/final_contacts", "clay_thickness_change", thickness_change, {n}, "m");
  h5.write_array("/final_contacts", "crack_length", crack, {n}, "m");
  h5.write_array("/final_contacts", "indented_radius", indented_radius, {n}, "m");
  h5.write_array("/final_contacts", "contact_point", point, {n, 3}, "m");
  h5.write_attribute("/final_contacts", "clay_thickness_T_c_m", rve.engine().particle_params().T_c);
  const Box& b = rve.engine().box();
  const std::vector<double> lo{b.lo[0], b.lo[1], b.lo[2]}, hi{b.hi[0], b.hi[1], b.hi[2]};
  h5.write_array("/final_box", "lo", lo, {3}, "m");
  h5.write_array("/final_box", "hi", hi, {3}, "m");
}

}  // namespace

void write_results_h5(const std::filesystem::path& file, const Rve& rve, Status status) {
  const RunCase& rc = rve.run_case();
  io::H5File h5 = io::H5File::create_atomic(file);
  h5.write_series("/curves", rve.curves());
  std::string names;
  for (std::size_t k = 0; k < rve.stage_names().size(); ++k) names += (k ? "\n" : "") + rve.stage_names()[k];
  h5.write_attribute("/curves", "stage_names", names);
  h5.write_attribute("/", "case_file", rc.file.string());
  h5.write_attribute("/", "case_text", rc.text);
  h5.write_attribute("/", "sscm_version", SSCM_VERSION);
  h5.write_attribute("/", "status", to_string(status));
  const auto& failed = rve.failed_grains();
  std::vector<double> crack_a, crack_b, pos, radius, time, strain;
  std::vector<std::int64_t> ids;
  for (const auto& f : failed) {
    ids.push_back(f.id);
    for (int k = 0; k < 3; ++k) {
      crack_a.push_back(f.crack_a[k]);
      crack_b.push_back(f.crack_b[k]);
      pos.push_back(f.position[k]);
    }
    radius.push_back(f.radius);
    time.push_back(f.time);
    strain.push_back(f.axial_strain);
  }
  h5.write_array("/failed_grains", "id", ids, {ids.size()}, "1");
  h5.write_array("/failed_grains", "crack_a", crack_a, {failed.size(), 3}, "1");
  h5.write_array("/failed_grains", "crack_b", crack_b, {failed.size(), 3}, "1");
  h5.write_array("/failed_grains", "position", pos, {failed.size(), 3}, "m");
  h5.write_array("/failed_grains", "radius", radius, {failed.size()}, "m");
  h5.write_array("/failed_grains", "time", time, {failed.size()}, "s");
  h5.write_array("/failed_grains", "axial_strain", strain, {failed.size()}, "1");
  write_final_contacts(h5, rve);
  h5.close();
}

// The largest contact force on each grain is the force-magnitude field: the quantity grain
// failure depends on (eq. 6).
void write_final_particles(const std::filesystem::path& file, const Rve& rve) {
  const auto& e = rve.engine();
  const Particles& p = e.particles();
  std::vector<double> force(p.size(), 0.0);
  for (const auto& c : e.contacts()) {
    const double f = norm(c.force);
    force[c.i] = std::max(force[c.i], f);
    force[c.j] = std::max(force[c.j], f);
  }
  // Velocities in the lab frame: with the affine flow the engine stores the fluctuations.
  Particles lab = p;
  for (std::size_t a = 0; a < lab.size(); ++a) lab.velocity[a] = e.total_velocity(a);
  io::SnapshotWriter w(file);
  w.append(particle_snapshot(lab, e.time(), std::move(force)));
}

namespace {

void add_consolidation(io::JsonObject& j, const ConsolidationDamage& d) {
  j.add("grains_with_one_critical_crack_after_consolidation", d.grains_with_one_critical_crack)
      .add("grains_failed_in_consolidation", d.grains_failed);
}

void add_result(io::JsonObject&, const std::monostate&) {}

void add_result(io::JsonObject& j, const CyclesResult& c) {
  j.add("peaks_MPa", c.peaks_MPa)
      .add("volumetric_strain_at_peak", c.volumetric_strain_at_peak)
      .add("permanent_volumetric_strain", c.permanent_volumetric_strain)
      .add("irrecoverable_fraction", c.irrecoverable_fraction)
      .add("reference_state_MPa", c.reference_state_MPa);
}

void add_result(io::JsonObject& j, const TriaxialResult& t) {
  add_consolidation(j, t.consolidation);
  j.add("confining_MPa", t.confining_MPa)
      .add("max_differential_stress_MPa", t.max_differential_stress_MPa)
      .add("axial_strain_at_max", t.axial_strain_at_max)
      .add("past_peak", t.past_peak)
      .add("final_differential_stress_MPa", t.final_differential_stress_MPa)
      .add("final_axial_strain", t.final_axial_strain);
  if (t.peak)
    j.add("peak_differential_stress_MPa", t.peak->differential_stress_MPa)
        .add("axial_strain_at_peak", t.peak->axial_strain);
  if (t.breakdown)
    j.add("breakdown_differential_stress_MPa", t.breakdown->differential_stress_MPa)
        .add("axial_strain_at_breakdown", t.breakdown->axial_strain)
        .add("removed_fraction_at_breakdown", t.breakdown->removed_fraction)
        .add("breakdown_removed_fraction", t.breakdown->limit);
}

void add_result(io::JsonObject& j, const DepletionResult& d) {
  add_consolidation(j, d.consolidation);
  j.add("sigma1_MPa", d.sigma1_MPa)
      .add("sigma1_target_MPa", d.sigma1_target_MPa)
      .add("axial_strain_from_in_situ", d.axial_strain_from_in_situ)
      .add("sigma3_MPa", d.sigma3_MPa)
      .add("largest_axial_stress_error_MPa", d.largest_axial_stress_error_MPa);
  if (d.rates)
    j.add("compaction_rate_per_bar", d.rates->per_bar)
        .add("compaction_rate_per_bar_target_stress", d.rates->per_bar_target_stress)
        .add("compaction_rate_per_bar_tangent", d.rates->per_bar_tangent)
        .add("lateral_stress_ratio_final", d.rates->lateral_stress_ratio_final);
  j.add("depletion_reached_MPa", d.depletion_reached_MPa);
}

void add_result(io::JsonObject& j, const TargetsResult& t) { j.add("stages_completed", t.stages_completed); }

}  // namespace

io::JsonObject protocol_results_json(const ProtocolResult& result) {
  io::JsonObject j;
  std::visit([&](const auto& r) { add_result(j, r); }, result.results);
  j.add("broken_grains", result.broken_grains);
  return j;
}

io::JsonObject run_summary(const Rve& rve, const ProtocolResult& result, const RunInfo& info) {
  const RunCase& rc = rve.run_case();
  const std::int64_t computed = rve.particle_steps() - info.restored_particle_steps;
  const RveState st = rve.state();
  const std::vector<std::string>& stages = rve.stage_names();
  io::JsonObject stage_obj;
  for (std::size_t k = 0; k < stages.size(); ++k) stage_obj.add(std::to_string(k), stages[k]);
  io::JsonObject j;
  j.add("case", rc.name)
      .add("case_file", rc.file.string())
      .add("sscm_version", SSCM_VERSION)
      .add("sample", rc.sample.name)
      .add("porosity", rc.sample.porosity)
      .add("d_min_um", rc.sample.d_min_m * 1e6)
      .add("d_max_um", rc.sample.d_max_m * 1e6)
      .add("correlated_material", rc.correlated_material)
      .add("status", to_string(result.status))
      .add("failed_stage", result.failed_stage)
      .add("wall_seconds", info.wall_seconds)
      .add("consolidation_from_cache", info.consolidation_from_cache)
      .add("particle_steps", rve.particle_steps())
      .add("particle_steps_computed", computed)
      .add("particle_steps_per_second", static_cast<double>(computed) / info.wall_seconds)
      .add("steps", st.steps)
      .add("threads", rc.numerics.threads)
      .add("grains_initial", rve.initial_grains())
      .add("grains_final", st.grains)
      .add("broken_grains", st.broken_grains)
      .add("film_resets", st.film_resets)
      .add("shear", to_string(rc.particle_law.shear_form))
      .add("history_retention_um", rc.history_retention * 1e6)
      .add("wall_clay_film", rc.wall_law.T_c > 0.0)
      .add("final_mean_stress_MPa", st.mean_stress * 1e-6)
      .add("final_unbalanced_force_ratio", st.unbalanced_force_ratio)
      .add("equilibrium_unbalanced_ratio", rc.numerics.equilibrium_unbalanced_ratio)
      .add("equilibrium_stress_tolerance", rc.numerics.equilibrium_stress_tolerance)
      .add("largest_stress_error_MPa", rve.largest_stress_error() * 1e-6)
      .add("largest_relative_stress_error", rve.largest_relative_stress_error())
      .add("breakdown_removed_fraction", rc.numerics.breakdown_removed_fraction)
      .add("hold_after_removal", rc.numerics.hold_after_removal)
      .add("affine_flow", rc.numerics.affine_flow)
      .add("wall_ramp_steps", rc.numerics.wall_ramp_steps)
      .add("removal_holds", rve.removal_holds())
      .add("removal_hold_steps", rve.removal_hold_steps())
      .add("grains_with_one_critical_crack_final", rve.grains_with_one_critical_crack())
      .add("max_inertial_number", rc.numerics.max_inertial_number)
      .add("auto_rate_stress_floor_MPa", rc.numerics.auto_rate_stress_floor * 1e-6)
      .add("strain_rate_per_s", rc.numerics.strain_rate)
      .add("density_scaling", rc.numerics.density_scaling)
      .add("mass_scaling_max", rc.numerics.mass_scaling_max)
      .add("mass_scaled_grains_final", rve.mass_scaled_grains())
      .add("final_time_step_s", st.time_step)
      .add("results", protocol_results_json(result))
      .add("stages", stage_obj);
  return j;
}

void remove_run_outputs(const std::filesystem::path& out) {
  // summary.json first: from here on the folder does not look finished.
  for (const char* name :
       {run_files::summary_json, run_files::curves_csv, run_files::results_h5, run_files::final_particles_h5,
        run_files::final_particles_xdmf, run_files::curves_png})
    std::filesystem::remove(out / name);
}

void write_run_outputs(const std::filesystem::path& out, const Rve& rve, const ProtocolResult& result,
                       const RunInfo& info) {
  std::filesystem::create_directories(out);
  // Each file is written atomically, summary.json last: a folder with a summary.json is complete.
  write_curves_csv(out / run_files::curves_csv, rve, info.command);
  write_results_h5(out / run_files::results_h5, rve, result.status);
  write_final_particles(out / run_files::final_particles_h5, rve);
  run_summary(rve, result, info).write(out / run_files::summary_json);
}

}  // namespace dem::rve
