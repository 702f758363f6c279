#!/usr/bin/python3
"""Markdown table of `sscm-rve run` results under a folder (default out/lab_runs): one row per
case with its status, the protocol's headline figures, broken grains and wall time.
Usage: [SSCM_MACHINE="CPU"] results_table.py [DIR] [--csv FILE]
--csv FILE also writes the rows as a results file (cases/lab/results/lab_runs.csv is the one the
lab README shows: python3 cases/tables.py then renders it), with the machine (SSCM_MACHINE;
summary.json does not record the CPU), the date and the code versions in its '#' lines."""
import csv
import datetime
import glob
import json
import os
import sys

argv = sys.argv[1:]
csv_out = None
if "--csv" in argv:
    k = argv.index("--csv")
    if k + 1 >= len(argv):
        sys.exit("results_table.py: --csv needs a file name")
    csv_out = argv[k + 1]
    del argv[k:k + 2]
args = [a for a in argv if not a.startswith("--")]
root = args[0] if args else "out/lab_runs"


def triaxial_headline(r):
    """A peak only past a maximum; a run stopped by the removed-grain limit: q at breakdown."""
    if "max_differential_stress_MPa" not in r:  # an older summary.json: its "peak" is the largest q
        if r.get("past_peak"):
            return f"peak q = {r['peak_differential_stress_MPa']:.1f} MPa at ε_z = {r['axial_strain_at_peak']:.4f}"
        return f"no peak; largest q = {r['peak_differential_stress_MPa']:.1f} MPa at ε_z = {r['axial_strain_at_peak']:.4f}"
    if r.get("past_peak"):
        text = f"peak q = {r['peak_differential_stress_MPa']:.1f} MPa at ε_z = {r['axial_strain_at_peak']:.4f}"
    else:
        text = f"no peak; largest q = {r['max_differential_stress_MPa']:.1f} MPa at ε_z = {r['axial_strain_at_max']:.4f}"
    if "breakdown_differential_stress_MPa" in r:
        text += (f"; q at breakdown = {r['breakdown_differential_stress_MPa']:.1f} MPa "
                 f"({100 * r['removed_fraction_at_breakdown']:.1f} % of the grains removed, ε_z = {r['axial_strain_at_breakdown']:.4f})")
    return text


def headline(r):
    if "compaction_rate_per_bar" in r:
        # Rates per bar of the measured stress change (older summary.json files: of the target change).
        return (f"compaction {r['compaction_rate_per_bar']:.3g} /bar (mean 35→67 MPa), "
                f"{r['compaction_rate_per_bar_tangent']:.3g} /bar (tangent at 67)"
                + (f"; largest σ1' error {r['largest_axial_stress_error_MPa']:.2f} MPa"
                   if "largest_axial_stress_error_MPa" in r else ""))
    if "depletion_reached_MPa" in r:
        return f"reached σ1' = {r['depletion_reached_MPa']:g} MPa"
    if "confining_MPa" in r:
        return triaxial_headline(r)
    if "permanent_volumetric_strain" in r and max(r["permanent_volumetric_strain"] + [0]) < 1e-4:
        # Elastic: bulk stiffness K = dp / d eps_v over the first and the last loading interval.
        pk, ev = [r["reference_state_MPa"]] + r["peaks_MPa"], [0.0] + r["volumetric_strain_at_peak"]
        k_first = (pk[1] - pk[0]) / (ev[1] - ev[0]) * 1e-3
        k_last = (pk[-1] - pk[-2]) / (ev[-1] - ev[-2]) * 1e-3
        return (f"elastic; ε_v at {pk[-1]:g} MPa = {ev[-1]:.2e}; K({pk[0]:g}–{pk[1]:g}) = {k_first:.2f} GPa, "
                f"K({pk[-2]:g}–{pk[-1]:g}) = {k_last:.2f} GPa, ratio {k_last / k_first:.1f}; "
                f"largest permanent ε_v {max(r['permanent_volumetric_strain'], key=abs):.1e}")
    if "permanent_volumetric_strain" in r:
        pk = r["peaks_MPa"]
        return "; ".join(f"{p:g} MPa: ε_v {t:.2e}, permanent {q:.2e} ({100 * f:.0f} %)" for p, t, q, f in
                         zip(pk, r["volumetric_strain_at_peak"], r["permanent_volumetric_strain"], r["irrecoverable_fraction"]))
    return ""


# The shear form (an older summary.json has no key: it used "total") and the cost in
# particle-steps (wall seconds depend on what else the machine ran).
header = ["sample", "case", "shear", "status", "result", "broken_grains", "particle_steps", "wall_s"]
rows, versions = [], set()
for f in sorted(glob.glob(os.path.join(root, "*", "*", "summary.json"))):
    s = json.load(open(f))
    sample = os.path.basename(os.path.dirname(os.path.dirname(f)))
    status = s["status"] + (f" (in {s['failed_stage']})" if s["status"] != "ok" else "")
    rows.append([sample, s["case"], s.get("shear", "total"), status, headline(s["results"]),
                 str(s["broken_grains"]), f"{s['particle_steps']:.3g}", f"{s['wall_seconds']:.0f}"])
    versions.add(str(s.get("version", "unrecorded")))
print("| sample | case | shear | status | result | broken grains | particle-steps | wall s |")
print("|---|---|---|---|---|---|---|---|")
for r in rows:
    print("| " + " | ".join(r) + " |")
if csv_out:
    with open(csv_out, "w", newline="", encoding="utf-8") as f:
        f.write(f"# sscm-rve run results under {root}, one row per case (results_table.py)\n")
        f.write(f"# machine: {os.environ.get('SSCM_MACHINE', 'unrecorded (set SSCM_MACHINE)')}; "
                f"written {datetime.date.today().isoformat()}; code: {', '.join(sorted(versions))}\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
    print("wrote", csv_out)
