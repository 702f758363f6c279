"""What the study scripts share: the CPU model and code version their results files name, the
writing of such a results file, the rows of an sscm output CSV, a column run's log and summary,
and one run of the sscm_rve FMU through sscm-fmu-run.

    sys.path.insert(0, <cases/study>); import study_tools
"""
import csv
import datetime
import json
import os
import subprocess

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def cpu_model():
    """lscpu's model name, or "unknown"."""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return "unknown"


def code_version():
    """git describe of the checkout (with -dirty), or "unknown"."""
    try:
        return subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], capture_output=True,
                              text=True, check=True).stdout.strip() or "unknown"
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def write_results(path, description, caption, header, rows):
    """A study's results CSV: '# <description>', '# caption: <caption>. <CPU model>, code <code
    version>, run <today>.' (the line cases/tables.py prints under a README table), the header row
    and the rows."""
    with open(path, "w", newline="") as f:
        f.write("# %s\n" % description)
        f.write("# caption: %s. %s, code %s, run %s.\n"
                % (caption, cpu_model(), code_version(), datetime.date.today().isoformat()))
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def csv_rows(path):
    """The rows of a CSV whose comment lines start with '#', as dicts."""
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def column_run(folder, who):
    """An sscm-column output folder: its compaction_log.csv rows and its summary.json; exits naming
    `who` (the calling script) unless the run's status is ok."""
    rows = csv_rows(os.path.join(folder, "compaction_log.csv"))
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    if summary.get("status") != "ok":
        raise SystemExit(f"{who}: {folder}: status {summary.get('status')}, not ok")
    return rows, summary


def run_rve_fmu(settings, eps, out, check=True):
    """build/fmu/sscm_rve.fmu through build/bin/sscm-fmu-run: each of `settings` ("NAME=VALUE") set
    before initialisation, then the eps_zz targets `eps` (a sequence of strains); the output CSV
    `out`'s rows. With check=False a run that stops early (a refused step) keeps the rows it wrote."""
    subprocess.run(rve_fmu_command(settings, eps, out), check=check, stdout=subprocess.DEVNULL)
    return csv_rows(out)


def rve_fmu_command(settings, eps, out):
    """The sscm-fmu-run command line of run_rve_fmu (for a caller that reads the FMU's log: add
    --verbose)."""
    cmd = [os.path.join(ROOT, "build/bin/sscm-fmu-run"), os.path.join(ROOT, "build/fmu/sscm_rve.fmu")]
    for s in settings:
        cmd += ["--set", s]
    return cmd + ["--eps", ",".join("%.10g" % e for e in eps), "--out", out]
