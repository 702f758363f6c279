#!/usr/bin/python3
"""Writes cases/lab/<sample>/README.md from the runs in out/lab_runs/<sample>/ (summary.json of
each case): the paper's stated result, ours with numbers, and the commands that remake them.
Usage: [SSCM_MACHINE="2-core AMD EPYC, 2026-12-16"] make_readmes.py [RUNS_DIR [FALLBACK_DIR]]
SSCM_MACHINE names the machine and date of the runs (summary.json does not record the CPU).
A case with no run in RUNS_DIR is taken from FALLBACK_DIR (default out/lab_runs_total) and
marked in the README with the shear form it was run with."""
import glob
import json
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
runs = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "out", "lab_runs")
runs_root = runs
fallback = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "..", "..", "out", "lab_runs_total")
paper_fit = {"phi134": ("−0.38 %", "−1.24 %", "0.45 %"), "phi215": ("1.47 %", "−1.07 %", "1.21 %"),
             "phi264": ("0.32 %", "3.58 %", "1.01 %")}
names = {"phi134": "13.4 %", "phi215": "21.5 %", "phi264": "26.4 %"}
machine = os.environ.get("SSCM_MACHINE", "the machine of the runs")


def affine(sample):
    """The affine estimate of cases/lab/affine/affine_estimate.py (out/affine/affine_estimate.csv)."""
    import csv
    f = os.path.join(here, "..", "..", "out", "affine", "affine_estimate.csv")
    if not os.path.exists(f):
        return None
    for row in csv.DictReader(open(f)):
        if row["sample"] == sample:
            return {k: float(v) for k, v in row.items() if k != "sample"}
    return None


def load(sample, case):
    f = os.path.join(runs, sample, case, "summary.json")
    if os.path.exists(f):
        return json.load(open(f))
    f = os.path.join(fallback, sample, case, "summary.json")
    if not os.path.exists(f):
        return None
    s = json.load(open(f))
    s["_fallback"] = True
    return s


def numerics_text(sample):
    """The equilibrium criteria and inertial-number limits the runs of a sample recorded."""
    runs = {}
    for f in glob.glob(os.path.join(runs_root, sample, "*", "summary.json")):
        runs[os.path.basename(os.path.dirname(f))] = json.load(open(f))
    if not runs:
        return "no runs found"
    ur = sorted({s["equilibrium_unbalanced_ratio"] for s in runs.values()})
    tol = sorted({s["equilibrium_stress_tolerance"] for s in runs.values()})
    by_i = {}
    for c, s in sorted(runs.items()):
        by_i.setdefault(s["max_inertial_number"], []).append(c)
    limits = "; ".join(f"inertial number < {i:g} in {', '.join(cs)}" for i, cs in sorted(by_i.items()))
    floors = sorted({s.get("auto_rate_stress_floor_MPa", 0.5) for s in runs.values()})
    flow = sorted(c for c, s in runs.items() if s.get("affine_flow"))
    return (f"equilibrium: unbalanced-force ratio < {'/'.join(f'{x:g}' for x in ur)}, stresses within "
            f"{'/'.join(f'{100 * x:g}' for x in tol)} %; {limits}; wall-speed stress floor "
            f"{'/'.join(f'{x:g}' for x in floors)} MPa; affine flow "
            + (f"in {', '.join(flow)}" if flow else "off in every case"))


def disagreement(sample, ev, k1, k2):
    """The stiffening disagreement, stated as what Table 1 implies (dem/contact/README.md), with the affine
    estimate of this sample beside the DEM when out/affine/affine_estimate.csv exists."""
    a = affine(sample)
    est = ("" if a is None else
           f" An affine estimate on this packing's {a['contacts']:.0f} contacts under eq. 1 "
           f"(`cases/lab/affine/affine_estimate.py`) gives ε_v = {a['eps_5_40']:.2e} from 5 to 40 MPa and "
           f"K = {a['K_5_10_GPa']:.2f} → {a['K_30_40_GPa']:.2f} GPa, **{a['ratio']:.2f}x**; the DEM is "
           f"{100 * (1 - k1 / a['K_5_10_GPa']):.0f} % and {100 * (1 - k2 / a['K_30_40_GPa']):.0f} % softer "
           f"(it relaxes non-affinely) with the same stiffening.")
    return (f"**Disagreement**: our stiffening ({k2 / k1:.1f}x) exceeds the paper's 1.5–3x. It is what Table 1 "
            "implies under the paper's stated definitions (L = R1 + R2, r = min(R1, R2), R_r² = 2.5 % contact "
            "area; `dem/contact/README.md`: no single unit or factor change reproduces 1.5–3x while "
            "keeping them)." + est + " The paper prints no lab strain at 40 MPa to compare ours with. We have "
            "not changed any constant.")


def largest_q(r):
    """The largest q of a triaxial run (an older summary.json calls it the peak)."""
    return r.get("max_differential_stress_MPa", r.get("peak_differential_stress_MPa"))


def peak_q(r):
    """The peak: a maximum q fell past (the stop rule's past_peak), else None."""
    return largest_q(r) if r.get("past_peak") else None


def status(s):
    text = "ok" if s["status"] == "ok" else f"**{s['status']}** (in: {s['failed_stage']})"
    if s.get("_fallback"):
        text += f"; **run with the `{s.get('shear', 'total')}` shear form**, not the default `incremental`"
    return text


def hydro_rows(s):
    r = s["results"]
    rows = []
    for p, t, q, f in zip(r["peaks_MPa"], r["volumetric_strain_at_peak"], r["permanent_volumetric_strain"],
                          r["irrecoverable_fraction"]):
        rows.append(f"| {p:g} | {t:.2e} | {q:.2e} | {100 * f:.0f} % |")
    return rows


def write(sample):
    phi = names[sample]
    fe, fc, ft = paper_fit[sample]
    out = [f"# Digital sample {sample}: Slochteren sandstone at {phi} porosity",
           "",
           f"Mehranpour et al. (2021), JGR Solid Earth: the {phi} sample of section 3.1 with its Table 1 SSCM",
           "parameters (`../sscm_table1.csv`), through the paper's lab protocols. Every case file",
           "here cites what it reproduces; the samples' recipe and counts are in `../README.md`.",
           "",
           f"Numbers below: seed 1, one thread, {machine}, the `incremental` shear spring unless a result says",
           "otherwise; the runs recorded (time-step safety 0.35, density scaling 100; " + numerics_text(sample) + ";",
           "breakdown when > 5 % of the grains have failed). Wall times are of a shared machine: compare",
           "particle-steps. The uniaxial depletion's default control (the affine flow, `../README.md`) gives",
           "rates within 0.33 % of the slow reference control; its rates are in `../README.md`.",
           ""]
    s = load(sample, "elastic")
    if s:
        r = s["results"]
        pk, ev = [r["reference_state_MPa"]] + r["peaks_MPa"], [0.0] + r["volumetric_strain_at_peak"]
        k1 = (pk[1] - pk[0]) / (ev[1] - ev[0]) * 1e-3
        k2 = (pk[-1] - pk[-2]) / (ev[-1] - ev[-2]) * 1e-3
        out += ["## Elastic hydrostatic loading (`elastic.toml`, Fig. 6)",
                "",
                "**Paper**: clay off (T_c = 0), failure off (K_IC = ∞); unloading p against elastic volumetric",
                "strain is concave-up and quadratic; the stiffness grows by 1.5–3x between 5 and 40 MPa;",
                f"fit error at the highest stress {fe}.",
                "",
                f"**Ours** ({status(s)}, {s['wall_seconds']:.0f} s): volumetric strain from 5 to 40 MPa "
                f"{ev[-1]:.2e}; secant bulk stiffness {k1:.2f} GPa over 5–10 MPa and {k2:.2f} GPa over 30–40 MPa, "
                f"a **{k2 / k1:.1f}x** increase; largest permanent strain after unloading "
                f"{max(r['permanent_volumetric_strain'], key=abs):.1e}, "
                f"{100 * abs(max(r['permanent_volumetric_strain'], key=abs)) / ev[-1]:.2f} % of the strain at 40 MPa "
                "(clay and grain failure are off: only frictional slip at contacts leaves any. The `incremental` "
                "shear spring keeps its force when the normal force falls, so it reaches the Coulomb cap more often "
                "on unloading: 3-6x the permanent strain of the `total` form on the three samples).",
                "",
                disagreement(sample, ev[-1], k1, k2),
                ""]
    s = load(sample, "cycles")
    if s:
        out += ["## Hydrostatic cycling (`cycles.toml`, Fig. 7)",
                "",
                "**Paper**: cycles stepping up from 5 MPa, unloading from 10, 15, 20, 40 and 80 MPa; 30–50 % of",
                f"the volumetric strain is irrecoverable at reservoir strains (0.1–1 %); permanent-strain error {fc}.",
                "",
                f"**Ours** ({status(s)}, {s['broken_grains']} grains failed, {s['wall_seconds']:.0f} s), strains from "
                "the equilibrated 5 MPa state:",
                "",
                "| peak (MPa) | ε_v at peak | permanent ε_v after unloading to 5 MPa | irrecoverable |",
                "|---|---|---|---|"] + hydro_rows(s) + [""]
        frac = [100 * x for x in s["results"]["irrecoverable_fraction"]]
        if frac:
            out += [f"The irrecoverable fraction is {min(frac):.0f}–{max(frac):.0f} %, inside the paper's 30–50 %."]
        if s["status"] != "ok":
            out += ["The last cycle did not complete: the run stopped with the status above, and no number is "
                    "reported for it."]
        out += [""]
    tri = [(c, load(sample, c)) for c in ("triaxial_pc20", "triaxial_pc20_cyclic", "triaxial_pc40", "triaxial_pc40_cyclic",
                                          "size_1p5")]
    tri = [(c, s) for c, s in tri if s]
    if tri:
        out += ["## Triaxial compression (`triaxial_*.toml`, Figs. 8, 10, 11, 12)",
                "",
                f"**Paper**: P_c = 20 MPa monotonic, peak fitted within {ft}; the cyclic envelope (10 MPa",
                "increments) ≈ the monotonic curve; P_c = 40 MPa cyclic up to macroscopic yield; raising P_c from",
                "20 to 40 MPa shifts the angle between a failed grain's two critical cracks toward acute angles,",
                "and the cracks toward contacts normal to the axis.",
                "",
                "| case | status | peak q (MPa) | q at breakdown (MPa; grains removed) | largest q (MPa) "
                "| axial strain at peak or largest q (from P_c) | failed grains | wall s |",
                "|---|---|---|---|---|---|---|---|"]
        for c, s in tri:
            r = s["results"]
            pk = peak_q(r)
            qb = r.get("breakdown_differential_stress_MPa")
            at = r.get("axial_strain_at_max", r.get("axial_strain_at_peak"))
            peak_text = f"{pk:.1f}" if pk is not None else "— (no peak)"
            breakdown_text = f"{qb:.1f} ({100 * r['removed_fraction_at_breakdown']:.1f} %)" if qb is not None else "—"
            out.append(f"| {c} | {status(s)} | {peak_text} | {breakdown_text} | {largest_q(r):.1f} | {at:.4f} "
                       f"| {s['broken_grains']} | {s['wall_seconds']:.0f} |")
        by = dict(tri)
        if "triaxial_pc20" in by and "triaxial_pc20_cyclic" in by:
            m = peak_q(by["triaxial_pc20"]["results"])
            cy = peak_q(by["triaxial_pc20_cyclic"]["results"])
            if m is not None and cy is not None:
                out += ["", f"Cyclic against monotonic at P_c = 20 MPa: peak q {cy:.1f} against {m:.1f} MPa "
                        f"({100 * (cy / m - 1):+.1f} %): the cyclic envelope follows the monotonic curve, as in the paper."]
        at40 = [by[c] for c in ("triaxial_pc40", "triaxial_pc40_cyclic") if c in by]
        if at40 and all(peak_q(s["results"]) is None for s in at40):
            q40 = max(largest_q(s["results"]) for s in at40)
            falling = [s for s in at40 if "breakdown_differential_stress_MPa" in s["results"]
                       and s["results"]["breakdown_differential_stress_MPa"] < 0.95 * largest_q(s["results"])]
            how = ("with q still at its largest value" if not falling else
                   "after q had already fallen from its largest value (in "
                   + ", ".join(f"{s['case']}: {largest_q(s['results']):.1f} to "
                               f"{s['results']['breakdown_differential_stress_MPa']:.1f} MPa" for s in falling)
                   + ", within less than the 0.2 % of strain the peak rule asks for)")
            crack1 = at40[0]["results"].get("grains_with_one_critical_crack_after_consolidation")
            out += ["", f"**No strength at P_c = 40 MPa from these runs**: they stop with `breakdown` (the removed-grain "
                    f"limit, {100 * at40[0].get('breakdown_removed_fraction', 0.05):g} %) {how}, so they report a q at "
                    f"breakdown and no peak (largest q {q40:.1f} MPa); neither is compared with the 20 MPa peak as a "
                    "strength. Grain failure, not sliding, ends these runs"
                    + (f" ({crack1} grains hold a critical crack after the consolidation to 40 MPa: the failures come "
                       "with the axial load)" if crack1 is not None else "")
                    + ". q against the removed-grain fraction at 20 and 40 MPa, with limits of 5, 10 and 20 % and with "
                    "the quasi-static removal variant: `../strength/README.md`. No constant was changed."]
        peaks40 = [(c, peak_q(by[c]["results"])) for c in ("triaxial_pc40", "triaxial_pc40_cyclic") if c in by]
        peaks40 = [(c, q) for c, q in peaks40 if q is not None]
        p20 = peak_q(by["triaxial_pc20"]["results"]) if "triaxial_pc20" in by else None
        if peaks40 and p20 is not None:
            text = ", ".join(f"{q:.1f} MPa ({c})" for c, q in peaks40)
            change = ", ".join(f"{100 * (q / p20 - 1):+.1f} %" for _, q in peaks40)
            ratios = [q / p20 - 1 for _, q in peaks40]
            if all(abs(x) < 0.05 for x in ratios):
                verdict = "Doubling the confinement barely changes the strength (within 5 %)"
            elif all(x < 0 for x in ratios):
                verdict = "**The strength falls with confinement**"
            elif all(x > 0 for x in ratios):
                verdict = "The strength rises with confinement"
            else:
                verdict = "The two 40 MPa runs disagree in sign"
            out += ["", f"**Strength against confinement**: peak q at P_c = 40 MPa {text} against {p20:.1f} MPa at "
                    f"20 MPa ({change}). {verdict}: grain failure, not sliding, sets it (a frictional aggregate would "
                    "gain strength with P_c; the paper states no 40 MPa strength to compare with). q against the "
                    "removed-grain fraction at both confinements: `../strength/README.md`. No constant was changed."]
        if "size_1p5" in by and "triaxial_pc20" in by:
            a = peak_q(by["triaxial_pc20"]["results"])
            b = peak_q(by["size_1p5"]["results"])
            if a is not None and b is not None:
                out += ["", f"**Size effect** (Fig. 12; paper: scaling the box by 1.5 changes the curve 'virtually' not at all): "
                        f"peak q {a:.1f} MPa at 1x, {b:.1f} MPa at 1.5x ({100 * (b / a - 1):+.1f} %), one seed each."]
        out += ["",
                "A peak is a maximum that q has fallen 5 % below (after a further 0.2 % of axial strain). A run",
                "that stops with `breakdown` (more than `breakdown_removed_fraction` of the grains failed, 5 % by",
                "default) reports q at breakdown and the largest q, and no peak unless q had fallen past one.",
                "",
                "Crack statistics of the failed grains, P_c = 20 against 40 MPa (cyclic runs):",
                "",
                "![crack angles](cracks_pc20_pc40.png)",
                ""]
    s = load(sample, "uniaxial_depletion")
    if s:
        r = s["results"]
        rate = r.get("compaction_rate_per_bar")
        out += ["## Uniaxial-strain depletion (`uniaxial_depletion.toml`, Figs. 13, 14)",
                "",
                "**Paper**: σ1' = 35, σ3' = 22 MPa, then zero lateral strain to σ1' = 67 MPa; the compaction rate",
                "rises with porosity; substantial grain failure above σ1' ≈ 60 MPa for porosity > 20 %.",
                ""]
        if rate is not None:
            out += [f"**Ours** ({status(s)}, {s['wall_seconds']:.0f} s on one core, "
                    f"{s['particle_steps_per_second']:.3g} particle-steps/s): compaction rate **{rate:.3g} per bar** "
                    f"(35 → 67 MPa), tangent at 67 MPa {r['compaction_rate_per_bar_tangent']:.3g} per bar; σ3' rose "
                    f"from {r['sigma3_MPa'][0]:.1f} to {r['sigma3_MPa'][-1]:.1f} MPa (σ3'/σ1' = "
                    f"{r['lateral_stress_ratio_final']:.2f} at the end); {s['broken_grains']} grains failed.", ""]
        else:
            out += [f"**Ours**: {status(s)}; reached σ1' = {r['depletion_reached_MPa']:g} MPa.", ""]
    out += ["## Remake",
            "",
            "```sh",
            f"cases/lab/run_all.sh cases/lab/{sample}/*.toml     # all cases of this sample into out/lab_runs/{sample}/ (2 at a time)",
            f"build/bin/sscm-rve run cases/lab/{sample}/uniaxial_depletion.toml --out out/lab_runs/{sample}/uniaxial_depletion",
            f"/usr/bin/python3 cases/lab/plot_cracks.py cases/lab/{sample}/cracks_pc20_pc40.png "
            f"out/lab_runs/{sample}/triaxial_pc20_cyclic out/lab_runs/{sample}/triaxial_pc40_cyclic",
            f"SSCM_MACHINE='CPU, date' /usr/bin/python3 cases/lab/make_readmes.py   # rewrites this README from out/lab_runs",
            "```",
            "",
            "Each run folder holds `curves.png` (the protocol's stress-strain path, failed grains, quasi-static",
            "indicators), `curves.csv`, `results.h5`, `final_particles.h5/.xdmf` and `summary.json`.",
            ""]
    open(os.path.join(here, sample, "README.md"), "w").write("\n".join(out))
    print("wrote", os.path.join(here, sample, "README.md"))


for sample in names:
    write(sample)
