#!/usr/bin/env python3
"""Error against wall time of the RVE numerics: which settings can be cheapened, and by how much.

From a reference lab case (cases/lab/phi215/uniaxial_depletion.toml for --quantity compaction,
cases/lab/phi215/triaxial_pc20.toml for --quantity strength) this writes variant case files that
change one numerical setting at a time, runs them with `build/bin/sscm-rve run` (--jobs at a time,
one thread each; a run whose summary.json exists is not run again), and charts the relative error
of the result against the median wall time, one panel per family:

  a  loading rate         numerics.max_inertial_number  (strain_rate_per_s lifted, see --a-strain-rate)
  b  sample size          sample.size_factor            (inline [sample] copied from sample.toml)
  c  time integration     numerics.time_step_safety and numerics.density_scaling (two series)
  d  equilibrium          numerics.equilibrium_unbalanced_ratio

Each setting is run for --seeds packings (sample.seed = 1..N). The reference of a series is its
most expensive setting; error = |mean_seeds(q) - q_ref| / q_ref with q_ref the seed mean of the
reference. See cases/study/rve/README.md. Run from the repository root:

  /usr/bin/python3 cases/study/rve/study.py --quantity compaction --dry-run
  /usr/bin/python3 cases/study/rve/study.py --quantity compaction            # the full study
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import datetime
import hashlib
import json
import math
import os
import re
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[3]
DEFAULT_BIN = REPO / "build" / "bin" / "sscm-rve"
BIN = DEFAULT_BIN
REFERENCE_CASES = {
    "compaction": "cases/lab/phi215/uniaxial_depletion.toml",
    "strength": "cases/lab/phi215/triaxial_pc20.toml",
}
QUANTITY = {  # results key, label of the figure
    "compaction": ("compaction_rate_per_bar", "compaction rate (axial strain per bar)"),
    "strength": ("peak_differential_stress_MPa", "peak differential stress (MPa)"),
}
# The settings the study varies around, used where the reference case sets nothing (every case
# file states all five, so the study's runs are the ones it reports). The lab's defaults in
# dem/rve/run_spec.hpp are what the study chose from them: time_step_safety 0.35 and
# max_inertial_number 3e-4 (1e-4 for triaxial cases).
NUMERICS_DEFAULTS = {
    "max_inertial_number": 1e-3,
    "strain_rate_per_s": 10.0,
    "time_step_safety": 0.5,
    "density_scaling": 100.0,
    "equilibrium_unbalanced_ratio": 1e-3,
}
STUDY_CONTROL = {"affine_flow": False, "auto_rate_stress_floor_MPa": 0.5, "mass_scaling_max": 1.0}
SHORT = {  # setting -> tag in run names
    "max_inertial_number": "I",
    "strain_rate_per_s": "sr",
    "size_factor": "sf",
    "time_step_safety": "ts",
    "density_scaling": "ds",
    "equilibrium_unbalanced_ratio": "ur",
}
TOLERANCE = 0.02  # the 2 % criterion
COST_MODE = "steps"  # set by --cost
COST_RATE = 1.42e6  # particle-steps per second, set by --rate
RATE_CPU = "rate of 2026-12-13, CPU model not recorded"  # where COST_RATE was measured, set by --rate-cpu


def cpu_model():
    """lscpu's model name (and family / model numbers), for every printed cost."""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "unknown CPU"
    f = {l.split(":", 1)[0].strip(): l.split(":", 1)[1].strip() for l in out.splitlines() if ":" in l}
    return f"{f.get('Model name', 'unknown')} (family {f.get('CPU family', '?')}, model {f.get('Model', '?')})"

# Families: (series key, values, reference value = the most expensive one).
FAMILIES = {
    "a": ("loading rate", [("max_inertial_number", [1e-4, 3e-4, 1e-3, 3e-3, 1e-2], 1e-4)]),
    "b": ("sample size", [("size_factor", [0.5, 0.75, 1.0, 1.5], 1.5)]),
    "c": ("time integration", [("time_step_safety", [0.2, 0.35, 0.5, 0.7, 0.9], 0.2),
                               ("density_scaling", [1.0, 10.0, 100.0, 1000.0], 1.0)]),
    "d": ("equilibrium", [("equilibrium_unbalanced_ratio", [1e-2, 3e-3, 1e-3, 3e-4, 1e-4], 1e-4)]),
}


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, str):
        return json.dumps(v)
    raise TypeError(v)


def parse_scalar(text: str):
    """A TOML scalar as given on the command line (--set key=value)."""
    return tomllib.loads(f"x = {text}")["x"]


def split_sections(text: str):
    """[(header or None for the root, [lines])] in file order; headers are '[name]' lines."""
    sections = [(None, [])]
    for line in text.splitlines():
        m = re.match(r"^\s*\[([^\[\]]+)\]", line)
        if m:
            sections.append((m.group(1).strip(), [line]))
        else:
            sections[-1][1].append(line)
    return sections


def set_key(lines, key, value, comment=None):
    """Replace `key = ...` in a table's lines (keeping its comment unless `comment`), or append it."""
    pat = re.compile(rf"^(\s*{re.escape(key)}\s*=\s*)([^#]*?)(\s*#.*)?$")
    for i, line in enumerate(lines):
        m = pat.match(line)
        if m:
            old = m.group(3).strip() if m.group(3) else ""
            note = comment if comment is not None else old
            lines[i] = f"{m.group(1)}{toml_value(value)}{'  ' + note if note else ''}"
            return lines
    # after the header and the last non-blank line
    j = len(lines)
    while j > 1 and not lines[j - 1].strip():
        j -= 1
    lines.insert(j, f"{key} = {toml_value(value)}{'  ' + comment if comment else ''}")
    return lines


class Template:
    """The reference case as text: its root comments, [material] and [protocol] verbatim, and the
    sample file it names, whose [sample] (+ [generation]) becomes an inline table."""

    def __init__(self, case: Path, smoke: bool, extra_numerics: dict):
        self.case = case
        text = case.read_text()
        parsed = tomllib.loads(text)
        sections = split_sections(text)
        root = sections[0][1]
        sample_line = [i for i, l in enumerate(root) if re.match(r"^\s*sample\s*=", l)]
        if not sample_line or not isinstance(parsed.get("sample"), str):
            sys.exit(f"{case}: expected a line sample = \"FILE\" (a sample file) at the top")
        root = root[: sample_line[0]] + root[sample_line[0] + 1:]
        self.sample_file = (case.parent / parsed["sample"]).resolve()
        stext = self.sample_file.read_text()
        self.sample_parsed = tomllib.loads(stext)
        ssec = split_sections(stext)
        self.sample_lines = next(l for h, l in ssec if h == "sample")
        self.generation_lines = next((l for h, l in ssec if h == "generation"), None)
        self.root = root
        self.tables = [(h, l) for h, l in sections[1:] if h != "numerics"]
        self.numerics = dict(parsed.get("numerics", {}))  # the case's own [numerics], if any
        self.numerics.update(extra_numerics)
        self.protocol = parsed["protocol"]
        self.smoke = smoke
        if smoke:
            self._smoke_protocol()

    def _smoke_protocol(self):
        for k, (h, lines) in enumerate(self.tables):
            if h != "protocol":
                continue
            if self.protocol["type"] == "uniaxial_depletion":
                set_key(lines, "final_axial_MPa", 37.0, "# --smoke")
                self.protocol["final_axial_MPa"] = 37.0
            elif self.protocol["type"] == "triaxial":
                set_key(lines, "stop", "strain", "# --smoke")
                set_key(lines, "max_axial_strain", 0.002, "# --smoke")
                self.protocol["stop"] = "strain"
            self.tables[k] = (h, lines)

    def base_setting(self, name):
        if name == "size_factor":
            return float(self.sample_parsed["sample"].get("size_factor", 1.0))
        return float(self.numerics.get(name, NUMERICS_DEFAULTS[name]))

    def render(self, settings: dict, seed: int, note: str) -> str:
        sample = set_key(list(self.sample_lines), "size_factor", float(settings["size_factor"]), "# set by the study")
        sample = set_key(sample, "seed", int(seed), "# set by the study")
        numerics = dict(self.numerics)
        for k in NUMERICS_DEFAULTS:
            numerics[k] = settings[k]
        # The study's control, where the reference case sets nothing: no affine flow, a 0.5 MPa
        # wall-speed floor and no mass scaling (the lab's defaults in dem/rve/run_spec.hpp differ:
        # a uniaxial depletion runs with the flow and a 26.3 MPa floor, mass scaling 1.3).
        for k, v in STUDY_CONTROL.items():
            numerics.setdefault(k, v)
        out = [f"# Generated by cases/study/rve/study.py from {self.case.relative_to(REPO)}: {note}",
               f"# [sample] and [generation] copied from {self.sample_file.relative_to(REPO)}"
               f" (size_factor, seed set); [numerics] set by the study.", ""]
        out += self.root
        out += sample + [""]
        if self.generation_lines:
            out += self.generation_lines + [""]
        out += ["[numerics]                  # set by the study"]
        out += [f"{k} = {toml_value(v)}" for k, v in numerics.items()] + [""]
        for _, lines in self.tables:
            out += lines
        return "\n".join(out).rstrip() + "\n"


def strip_comments(text: str) -> str:
    """The case text without whole-line comments (the generated header names the variant)."""
    return "\n".join(l for l in text.splitlines() if not l.lstrip().startswith("#"))


def fmt_value(v: float) -> str:
    return f"{v:g}"


def build_plan(args, tpl: Template):
    """Variants (one per series value) and the unique runs (setting x seed) they need."""
    base = {k: tpl.base_setting(k) for k in SHORT}
    if args.smoke:
        base["size_factor"] = 0.5
    variants, runs = [], {}
    for fam in args.families:
        title, series = FAMILIES[fam]
        for knob, values, ref in series:
            if args.coarse:  # the reference, the case's own setting, and the cheapest value
                values = sorted({ref, base[knob], values[-1] if ref == values[0] else values[0]})
            for v in values:
                s = dict(base)
                if fam == "a" and args.a_strain_rate > 0:
                    s["strain_rate_per_s"] = args.a_strain_rate
                s[knob] = v * (0.5 if (args.smoke and knob == "size_factor") else 1.0)
                tag = "_".join(f"{SHORT[k]}{fmt_value(s[k])}" for k in SHORT)
                ids = []
                for seed in range(1, args.seeds + 1):
                    rid = f"{args.quantity}_{tag}_s{seed}"
                    if rid not in runs:
                        note = f"{knob} = {fmt_value(s[knob])}, seed {seed}"
                        runs[rid] = dict(id=rid, settings=s, seed=seed,
                                         text=tpl.render(s, seed, note))
                    ids.append(rid)
                variants.append(dict(family=fam, title=title, knob=knob, value=v,
                                     shown_value=s[knob], is_ref=(v == ref), settings=s, runs=ids))
    return variants, runs


def run_one(run, out: Path, timeout: float, retry: bool):
    d = out / "runs" / run["id"]
    if (d / "summary.json").exists():
        return run["id"], "done before"
    marker = d / "study_run.json"
    if marker.exists() and not retry:
        return run["id"], "failed before: " + json.loads(marker.read_text()).get("outcome", "?")
    d.mkdir(parents=True, exist_ok=True)
    # --no-cache: a run's cost is the study's cost axis, so every run consolidates for itself.
    cmd = [str(BIN), "run", str(out / "cases" / f"{run['id']}.toml"), "--out", str(d),
           "--threads", "1", "--quiet", "--no-plot", "--no-cache"]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.time()
    with open(d / "log.txt", "w") as log:
        try:
            rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, timeout=timeout,
                                cwd=REPO).returncode
            outcome = f"rc={rc}"
        except subprocess.TimeoutExpired:
            rc, outcome = None, f"timeout ({timeout:g} s)"
    secs = time.time() - t0
    if not (d / "summary.json").exists():
        marker.write_text(json.dumps(dict(outcome=outcome, seconds=secs, command=cmd)) + "\n")
    elif marker.exists():
        marker.unlink()
    return run["id"], f"{outcome}, {secs:.0f} s"


# --------------------------------------------------------------------------------------------
# collection


def read_run(out: Path, rid: str, tpl: Template, quantity: str):
    """dict(q, wall, status, ok) of one run; status is 'missing' when it has not been run."""
    d = out / "runs" / rid
    key = QUANTITY[quantity][0]
    sfile = d / "summary.json"
    if not sfile.exists():
        marker = d / "study_run.json"
        if marker.exists():
            m = json.loads(marker.read_text())
            return dict(q=math.nan, wall=m.get("seconds", math.nan), status=m.get("outcome", "failed"), ok=False)
        return dict(q=math.nan, wall=math.nan, status="missing", ok=False)
    s = json.loads(sfile.read_text())
    res = s.get("results", {})
    q = res.get(key)
    if q is None and quantity == "strength":
        # A run reports a peak only past a maximum; otherwise its largest q.
        q = res.get("max_differential_stress_MPa")
    status = s.get("status", "?")
    ok = status == "ok" and isinstance(q, (int, float)) and math.isfinite(q)
    if status != "ok" and s.get("failed_stage"):
        status += f" ({s['failed_stage']})"
    if ok and quantity == "compaction":
        final = float(tpl.protocol.get("final_axial_MPa", 67.0))
        if abs(float(res.get("depletion_reached_MPa", -1)) - final) > 1e-6 * final:
            ok, status = False, f"ok but depletion reached {res.get('depletion_reached_MPa')} MPa"
    if ok and quantity == "strength" and tpl.protocol.get("stop", "past_peak") == "past_peak":
        if not res.get("past_peak", False):
            ok, status = False, "ok but no peak"
    return dict(q=float(q) if isinstance(q, (int, float)) else math.nan, wall=float(s.get("wall_seconds", math.nan)),
                psteps=float(s.get("particle_steps", math.nan)),
                status=status, ok=ok, tangent=res.get("compaction_rate_per_bar_tangent", math.nan),
                broken=s.get("broken_grains", math.nan), grains=s.get("grains_initial", math.nan),
                steps=s.get("steps", math.nan))


def collect(variants, out, tpl, quantity):
    runs = {}
    for v in variants:
        v["seeds"] = []
        for rid in v["runs"]:
            if rid not in runs:
                runs[rid] = read_run(out, rid, tpl, quantity)
            v["seeds"].append(runs[rid])
        walls = [r["wall"] for r in v["seeds"] if math.isfinite(r["wall"])]
        v["wall_measured"] = float(np.median(walls)) if walls else math.nan
        steps = [r["psteps"] for r in v["seeds"] if math.isfinite(r.get("psteps", math.nan))]
        v["psteps"] = float(np.median(steps)) if steps else math.nan
        # The cost axis ("wall" below): measured wall time, or particle-steps at a fixed rate
        # (--cost steps), which does not move with the machine's load.
        v["wall"] = v["psteps"] / COST_RATE if COST_MODE == "steps" else v["wall_measured"]
        qs = np.array([r["q"] for r in v["seeds"] if r["ok"]])
        v["n_ok"] = len(qs)
        v["valid"] = len(qs) == len(v["seeds"]) and len(qs) > 0
        v["q_mean"] = float(qs.mean()) if len(qs) else math.nan
        v["q_std"] = float(qs.std(ddof=1)) if len(qs) > 1 else math.nan
        bad = sorted({r["status"] for r in v["seeds"] if not r["ok"]})
        v["note"] = "; ".join(bad)
    # errors against the reference of each series
    for v in variants:
        ref = next(r for r in variants if r["family"] == v["family"] and r["knob"] == v["knob"] and r["is_ref"])
        v["ref"] = ref
        q_ref = ref["q_mean"] if ref["valid"] else math.nan
        v["q_ref"] = q_ref
        v["ref_scatter"] = ref["q_std"] / abs(q_ref) if math.isfinite(q_ref) else math.nan
        v["error"] = abs(v["q_mean"] - q_ref) / abs(q_ref) if (v["valid"] and math.isfinite(q_ref)) else math.nan
        v["seed_errors"] = [abs(r["q"] - q_ref) / abs(q_ref) if (r["ok"] and math.isfinite(q_ref)) else math.nan
                            for r in v["seeds"]]
        # 1-sigma noise of the error estimate. Families a, c, d vary numerics only, so seed k is
        # the same packing in the variant and in the reference: the paired differences. Family b
        # changes the box, so its packings differ: the unpaired standard error.
        v["noise"] = math.nan
        if v["valid"] and math.isfinite(q_ref) and not v["is_ref"]:
            n = len(v["seeds"])
            if v["family"] != "b":
                diff = np.array([a["q"] - b["q"] for a, b in zip(v["seeds"], ref["seeds"])])
                if n > 1:
                    v["noise"] = float(diff.std(ddof=1) / math.sqrt(n) / abs(q_ref))
            elif n > 1 and len(ref["seeds"]) > 1:
                v["noise"] = float(math.sqrt(v["q_std"] ** 2 / n + ref["q_std"] ** 2 / len(ref["seeds"])) / abs(q_ref))
        v["real"] = (math.isfinite(v["error"]) and math.isfinite(v["noise"]) and v["error"] > 2.0 * v["noise"])
    return runs


def cheapest(variants):
    """Per series: the cheapest valid setting with error <= 2 %, or a reason why there is none."""
    lines = []
    seen = []
    for v in variants:
        key = (v["family"], v["knob"])
        if key in seen:
            continue
        seen.append(key)
        group = [u for u in variants if (u["family"], u["knob"]) == key]
        ref = group[0]["ref"]
        head = f"  {v['family']}  {v['knob']:<29}"
        if not ref["valid"]:
            lines.append(f"{head} no valid reference ({v['knob']} = {fmt_value(ref['shown_value'])}: "
                         f"{ref['note'] or 'incomplete'})")
            continue
        good = [u for u in group if u["valid"] and u["error"] <= TOLERANCE and math.isfinite(u["wall"])]
        if not good:
            lines.append(f"{head} none (reference wall time unknown)")
            continue
        best = min(good, key=lambda u: u["wall"])
        scatter = ref["ref_scatter"]
        text = (f"{head} {fmt_value(best['shown_value'])}: error {100 * best['error']:.2f} %, "
                f"{best['wall']:.0f} s vs {ref['wall']:.0f} s for the reference ({ref['wall'] / best['wall']:.1f}x)")
        if best is not ref and math.isfinite(best["noise"]) and best["error"] + 2 * best["noise"] > TOLERANCE:
            text += f" (error + 2 sigma = {100 * (best['error'] + 2 * best['noise']):.1f} %: not resolved)"
        if math.isfinite(scatter) and scatter > TOLERANCE:
            text += f"; reference seed scatter {100 * scatter:.1f} % > 2 %: more seeds needed"
        missing = [u for u in group if not u["valid"]]
        if missing:
            text += f"; {len(missing)} setting(s) incomplete or failed"
        lines.append(text)
    return lines


def pct(x):
    return f"{100 * x:.2f}" if math.isfinite(x) else "-"


def print_table(variants, quantity):
    qlabel = QUANTITY[quantity][0]
    print(f"\n{quantity}: {qlabel}; error = |mean - ref| / ref (%), noise = 1 sigma of the error (%), "
          "ref scatter = seed std / mean of the reference (%)")
    hdr = (f"{'fam':<3} {'setting':<29} {'value':>8} {'ok':>4} {'cost_s':>8} {'wall_s':>8} {'mean':>12} {'error%':>7} "
           f"{'noise%':>7} {'scat%':>6}  per seed / notes")
    print(hdr)
    print("-" * len(hdr))
    for v in variants:
        seeds = " ".join(f"{r['q']:.4g}" if r["ok"] else "x" for r in v["seeds"])
        mark = " (ref)" if v["is_ref"] else (" *" if v["real"] else "")
        print(f"{v['family']:<3} {v['knob']:<29} {fmt_value(v['shown_value']):>8} "
              f"{v['n_ok']:>2}/{len(v['seeds'])} {v['wall']:>8.1f} {v['wall_measured']:>8.1f} {v['q_mean']:>12.5g} {pct(v['error']):>7} "
              f"{pct(v['noise']):>7} {pct(v['ref_scatter']):>6}  [{seeds}]{mark}"
              + (f"  {v['note']}" if v["note"] else ""))
    print("  * error larger than twice its noise (a real difference)")
    print(f"  cost_s: {'median particle-steps / %.3g per s (%s)' % (COST_RATE, RATE_CPU) if COST_MODE == 'steps' else 'median wall time'}; "
          "wall_s: median measured wall time (depends on the machine's load)")
    print(f"  this machine: {cpu_model()}")


def write_csv(variants, runs, out: Path, quantity):
    path = out / f"study_{quantity}.csv"
    cols = ["family", "setting", "value", "is_reference", "seeds", "seeds_ok", "cost_s", "median_wall_s",
            "median_particle_steps", "q_per_seed",
            "q_mean", "q_std", "q_ref", "error", "error_noise_1sigma", "real_difference", "ref_seed_scatter",
            "within_2pct", "status"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([f"# {quantity}: q = results.{QUANTITY[quantity][0]}; error = |q_mean - q_ref| / q_ref"])
        f.write(f"# caption: mean over the seeds; error against the series' reference, noise 1 sigma; cost_s: "
                f"particle-steps / {COST_RATE:g} per s ({RATE_CPU}); collected {datetime.date.today()} on "
                f"{cpu_model()}.\n")
        w.writerow(cols)
        for v in variants:
            w.writerow([v["family"], v["knob"], fmt_value(v["shown_value"]), int(v["is_ref"]), len(v["seeds"]),
                        v["n_ok"], f"{v['wall']:.2f}", f"{v['wall_measured']:.2f}", f"{v['psteps']:.6g}",
                        ";".join(f"{r['q']:.6g}" if r["ok"] else "nan" for r in v["seeds"]),
                        f"{v['q_mean']:.6g}", f"{v['q_std']:.6g}", f"{v['q_ref']:.6g}", f"{v['error']:.6g}",
                        f"{v['noise']:.6g}", int(v["real"]), f"{v['ref_scatter']:.6g}",
                        int(math.isfinite(v["error"]) and v["error"] <= TOLERANCE), v["note"] or "ok"])
    rpath = out / f"study_{quantity}_runs.csv"
    with open(rpath, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "status", "valid", "q", "wall_s", "particle_steps", "steps", "grains_initial",
                    "broken_grains"])
        for rid, r in sorted(runs.items()):
            w.writerow([rid, r["status"], int(r["ok"]), f"{r['q']:.6g}", f"{r['wall']:.2f}",
                        f"{r.get('psteps', math.nan):.6g}", r.get("steps", ""),
                        r.get("grains", ""), r.get("broken", "")])
    return path


def plot(variants, out: Path, quantity, smoke: bool):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fams = list(dict.fromkeys(v["family"] for v in variants))
    ncol = 2 if len(fams) > 1 else 1
    nrow = (len(fams) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.2 * ncol, 4.6 * nrow), squeeze=False)
    axes = axes.ravel()
    for ax in axes[len(fams):]:
        ax.set_visible(False)
    colors = ["tab:blue", "tab:orange"]
    for ax, fam in zip(axes, fams):
        group = [v for v in variants if v["family"] == fam]
        knobs = list(dict.fromkeys(v["knob"] for v in group))
        errs = [e for v in group for e in [v["error"], *v["seed_errors"]] if math.isfinite(e) and e > 0]
        lo = min([1e-4] + [e / 3 for e in errs])
        hi = max([0.3] + [e * 3 for e in errs])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(lo, hi)
        ax.axhline(TOLERANCE, color="red", ls="--", lw=1)
        ax.text(0.02, TOLERANCE * 1.08, "2 %", color="red", transform=ax.get_yaxis_transform(), fontsize=8)
        walls = [v["wall"] for v in group if math.isfinite(v["wall"])]
        for i, knob in enumerate(knobs):
            c = colors[i % len(colors)]
            series = [v for v in group if v["knob"] == knob]
            ref = series[0]["ref"]
            if math.isfinite(series[0]["ref_scatter"]) and series[0]["ref_scatter"] > 0:
                ax.axhspan(lo, series[0]["ref_scatter"], color=c, alpha=0.12, lw=0,
                           label=f"seed scatter of ref ({100 * series[0]['ref_scatter']:.1f} %)")
            good = sorted([v for v in series if v["valid"] and not v["is_ref"] and math.isfinite(v["error"])],
                          key=lambda v: v["wall"])
            if good:
                x = np.array([v["wall"] for v in good])
                y = np.maximum([v["error"] for v in good], lo * 1.01)
                yerr = np.array([2 * v["noise"] if math.isfinite(v["noise"]) else 0.0 for v in good])
                ax.errorbar(x, y, yerr=[np.minimum(yerr, y - lo * 1.001), yerr], fmt="o-", color=c, ms=5,
                            capsize=2, lw=1.2, label=knob)
                for v in good:
                    ax.annotate(fmt_value(v["shown_value"]), (v["wall"], max(v["error"], lo * 1.01)),
                                textcoords="offset points", xytext=(4, 4), fontsize=7, color=c)
                    for e in v["seed_errors"]:
                        if math.isfinite(e):
                            ax.plot(v["wall"], max(e, lo * 1.01), ".", color=c, alpha=0.35, ms=4)
            if ref["valid"] and math.isfinite(ref["wall"]):
                ax.plot(ref["wall"], lo * 1.3, marker="*", color=c, ms=11, ls="none",
                        label=f"ref {knob} = {fmt_value(ref['shown_value'])}")
            else:
                ax.text(0.5, 0.8 - 0.1 * i, f"no valid reference yet ({knob} = {fmt_value(ref['shown_value'])});"
                        "\nopen circles: valid runs, wall time only", transform=ax.transAxes, ha="center",
                        fontsize=8, color=c)
            bad = [v for v in series if not v["valid"] and math.isfinite(v["wall"])]
            for v in bad:
                ax.plot(v["wall"], hi / 1.6, marker="x", color="red", ms=8, ls="none")
                what = (v["note"] or "incomplete").split(" (")[0]
                ax.annotate(f"{fmt_value(v['shown_value'])}: {what}", (v["wall"], hi / 1.6),
                            textcoords="offset points", xytext=(3, -10 - 8 * (bad.index(v) % 3)), fontsize=6,
                            color="red")
            # valid variants without a reference: their wall time only
            if not ref["valid"]:
                y0 = math.sqrt(lo * hi) / (3.0 if i else 1.0)
                for k, v in enumerate(u for u in series if u["valid"]):
                    ax.plot(v["wall"], y0, "o", mfc="none", color=c)
                    ax.annotate(fmt_value(v["shown_value"]), (v["wall"], y0), textcoords="offset points",
                                xytext=(0, 6 if k % 2 == 0 else -12), ha="center", fontsize=7, color=c)
        if walls:
            ax.set_xlim(min(walls) / 1.6, max(walls) * 1.6)
        ax.set_title(f"{fam}: {FAMILIES[fam][0]}", fontsize=10)
        ax.set_xlabel(f"cost per run: median particle-steps / {COST_RATE:.3g} per s (one-core s; {RATE_CPU})"
                      if COST_MODE == "steps" else f"median wall time per run (s, 1 thread, {cpu_model()})", fontsize=8)
        ax.grid(True, which="both", alpha=0.25)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right")
        ax.set_ylabel("|q - q_ref| / q_ref")
    seeds = max(len(v["seeds"]) for v in variants)
    fig.suptitle(f"{QUANTITY[quantity][1]} from {REFERENCE_CASES[quantity]}: error vs cost, {seeds} seed(s)"
                 f"{' (SMOKE settings)' if smoke else ''}\nstar: reference; bars: 2 sigma of the error; dots: single seeds; "
                 "x at top: failed or incomplete", fontsize=10)
    fig.tight_layout()
    path = out / f"study_{quantity}.png"
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------------------------


def main():
    global BIN, COST_MODE, COST_RATE, RATE_CPU
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quantity", choices=sorted(REFERENCE_CASES), default="compaction",
                   help="compaction: uniaxial_depletion.toml, compaction_rate_per_bar; "
                        "strength: triaxial_pc20.toml, peak_differential_stress_MPa")
    p.add_argument("--case", help="another reference case file (default: by --quantity)")
    p.add_argument("--families", default="a,b,c,d", help="comma-separated subset of a,b,c,d (default all)")
    p.add_argument("--seeds", type=int, default=3, help="packings per setting, seeds 1..N (default 3)")
    p.add_argument("--out", help="output folder (default out/study_rve, with --smoke out/study_rve_smoke)")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time, one thread each (default 2)")
    p.add_argument("--timeout", type=float, default=4 * 3600.0, help="seconds per run (default 14400)")
    p.add_argument("--dry-run", action="store_true", help="only write the case files and print the commands")
    p.add_argument("--collect", action="store_true", help="run nothing: collect, tabulate and plot what exists")
    p.add_argument("--only", help="run only the runs whose name contains one of these comma-separated strings "
                                  "(names: see --dry-run); the others are collected if they exist")
    p.add_argument("--bin", default=str(DEFAULT_BIN),
                   help="the sscm-rve binary (default build/bin/sscm-rve; a copy keeps a long study "
                        "independent of rebuilds)")
    p.add_argument("--cost", choices=["steps", "wall"], default="steps",
                   help="cost axis: particle-steps at --rate (default; independent of the machine's load) or the "
                        "measured median wall time")
    p.add_argument("--rate-cpu", default=RATE_CPU,
                   help="where --rate was measured (the CPU model), printed with every cost")
    p.add_argument("--rate", type=float, default=1.42e6,
                   help="particle-steps per second of one core for --cost steps (default 1.42e6: the 21.5 %% "
                        "depletion case measured alone on this machine)")
    p.add_argument("--coarse", action="store_true",
                   help="three values per series: the reference, the case's own setting and the cheapest")
    p.add_argument("--retry", action="store_true", help="run again the runs that timed out or failed to start")
    p.add_argument("--smoke", action="store_true",
                   help="tiny settings to test the script: size_factor 0.5 (family b: 0.5 x its values), "
                        "final_axial_MPa 37 (strength: stop at 0.2 %% axial strain)")
    p.add_argument("--a-strain-rate", type=float, default=1e5,
                   help="strain_rate_per_s of family a (default 1e5, i.e. no cap, so that max_inertial_number "
                        "sets the loading rate; 0 keeps the case's value, 10/s by default, which caps the rate "
                        "below the inertial-number limit and makes the family nearly inert)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="extra [numerics] key for every case (e.g. max_steps_per_stage=2000000); repeatable")
    args = p.parse_args()
    COST_MODE, COST_RATE, RATE_CPU = args.cost, args.rate, args.rate_cpu
    BIN = Path(args.bin).resolve()
    args.families = [f.strip() for f in args.families.split(",") if f.strip()]
    for f in args.families:
        if f not in FAMILIES:
            p.error(f"unknown family {f!r} (a, b, c, d)")
    if args.seeds < 1 or args.jobs < 1:
        p.error("--seeds and --jobs must be >= 1")
    extra = {}
    for item in args.set:
        k, _, v = item.partition("=")
        key = k.strip()
        if not _ or key in NUMERICS_DEFAULTS or key.split(".")[-1] in NUMERICS_DEFAULTS:
            p.error(f"--set {item}: want KEY=VALUE for a [numerics] key the study does not vary")
        if not key.replace("_", "").isalnum():
            p.error(f"--set {item}: the key must be a bare [numerics] key name (letters, digits, _), "
                    f"without a table prefix")
        extra[k.strip()] = parse_scalar(v.strip())

    os.chdir(REPO)
    case = (REPO / (args.case or REFERENCE_CASES[args.quantity])).resolve()
    out = Path(args.out or ("out/study_rve_smoke" if args.smoke else "out/study_rve")).resolve()
    tpl = Template(case, args.smoke, extra)
    variants, runs = build_plan(args, tpl)

    # case files; a run folder already holding a result of another case text is an error
    (out / "cases").mkdir(parents=True, exist_ok=True)
    for rid, r in runs.items():
        cf_path = out / "cases" / f"{rid}.toml"
        tomllib.loads(r["text"])  # well-formed TOML
        if cf_path.exists() and strip_comments(cf_path.read_text()) != strip_comments(r["text"]) and (out / "runs" / rid / "summary.json").exists():
            sys.exit(f"{cf_path} exists with other content and has a result: use another --out "
                     f"(or remove {out / 'runs' / rid})")
        cf_path.write_text(r["text"])
    pending = [r for r in runs.values() if not (out / "runs" / r["id"] / "summary.json").exists()
               and (args.retry or not (out / "runs" / r["id"] / "study_run.json").exists())]
    if args.only:
        keys = [s for s in args.only.split(",") if s]
        pending = [r for r in pending if any(k in r["id"] for k in keys)]
    # the cheapest first: results appear early (a rough cost: particles x 1 / dt x 1 / rate)
    def cost(r):
        s = r["settings"]
        return (s["size_factor"] ** 3 / (s["time_step_safety"] * math.sqrt(s["density_scaling"]))
                / min(s["max_inertial_number"] / 1e-3, s["strain_rate_per_s"] / 10.0)
                * (1e-3 / s["equilibrium_unbalanced_ratio"]) ** 0.3)
    pending.sort(key=cost)
    done = sum((out / "runs" / rid / "summary.json").exists() for rid in runs)
    print(f"{args.quantity}: {len(variants)} settings, {len(runs)} runs ({done} done), "
          f"{len(pending)} to run now, case files in {out / 'cases'}")

    if args.dry_run:
        for r in pending:
            d = out / "runs" / r["id"]
            print(f"timeout {args.timeout:g} {BIN.relative_to(REPO)} run {out / 'cases' / (r['id'] + '.toml')} "
                  f"--out {d} --threads 1 --quiet --no-plot")
        return 0
    if not args.collect and pending:
        if not BIN.exists():
            sys.exit(f"{BIN} not built")
        with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            futs = [pool.submit(run_one, r, out, args.timeout, args.retry) for r in pending]
            for k, fut in enumerate(cf.as_completed(futs), 1):
                rid, what = fut.result()
                print(f"[{k}/{len(futs)} {time.strftime('%H:%M:%S')}] {rid}: {what}", flush=True)

    runs_read = collect(variants, out, tpl, args.quantity)
    print_table(variants, args.quantity)
    print("\ncheapest setting within 2 % of the reference, per series:")
    for line in cheapest(variants):
        print(line)
    csv_path = write_csv(variants, runs_read, out, args.quantity)
    png = plot(variants, out, args.quantity, args.smoke)
    print(f"\n-> {png}\n-> {csv_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
