#!/usr/bin/env python3
"""Fills the results tables of the project's markdown files from their results files.

A table in a README is a block between two markers; the first names the CSV it comes from
(relative to the markdown file) and, optionally, the columns to show and their headings:

    <!-- table: results/speed.csv columns=case,wall_s:wall (s),cpu -->
    ...generated, do not edit...
    <!-- end table -->

The CSV may start with '#' comment lines (units, the CPU, the date): they are not shown, but
a comment line 'caption: TEXT' puts TEXT under the table. Every other line is data with one
header row. Numbers are shown as written in the CSV.

    cases/tables.py            rewrite every marked table in the repository's markdown files
    cases/tables.py --check    exit 1, naming the file, when a table differs from its CSV
"""
import csv
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
BEGIN = re.compile(r"^<!-- table: (?P<csv>\S+)(?: columns=(?P<cols>.*?))? -->\s*$")
END = "<!-- end table -->"


def read_csv(path):
    comments, data = [], []
    with open(path, newline="", encoding="utf-8") as f:
        for line in f:
            if line.startswith("#"):
                comments.append(line[1:].strip())
            elif line.strip():
                data.append(line)
    rows = list(csv.reader(data))
    if not rows:
        raise ValueError(f"{path}: no header row")
    return comments, rows[0], rows[1:]


def render(md_path, csv_rel, cols_spec):
    path = (md_path.parent / csv_rel).resolve()
    if not path.is_file():
        raise ValueError(f"{md_path}: table file {csv_rel} not found")
    comments, header, rows = read_csv(path)
    if cols_spec:
        pairs = [c.split(":", 1) if ":" in c else (c, c) for c in cols_spec.split(",")]
    else:
        pairs = [(c, c) for c in header]
    index = []
    for name, _ in pairs:
        if name not in header:
            raise ValueError(f"{md_path}: {csv_rel} has no column '{name}' (has {', '.join(header)})")
        index.append(header.index(name))
    out = ["| " + " | ".join(h for _, h in pairs) + " |", "|" + "---|" * len(pairs)]
    for r in rows:
        out.append("| " + " | ".join(r[i] if i < len(r) else "" for i in index) + " |")
    for c in comments:
        if c.startswith("caption:"):
            out += ["", c[len("caption:"):].strip()]
    return out


def process(md_path):
    lines = md_path.read_text(encoding="utf-8").split("\n")
    result, i, changed = [], 0, False
    while i < len(lines):
        m = BEGIN.match(lines[i])
        if not m:
            result.append(lines[i])
            i += 1
            continue
        j = i + 1
        while j < len(lines) and lines[j].strip() != END:
            j += 1
        if j == len(lines):
            raise ValueError(f"{md_path}:{i + 1}: table marker without '{END}'")
        body = render(md_path, m.group("csv"), m.group("cols"))
        if lines[i + 1:j] != body:
            changed = True
        result += [lines[i]] + body + [lines[j]]
        i = j + 1
    return "\n".join(result), changed


def markdown_files():
    try:
        listed = subprocess.run(["git", "ls-files", "*.md"], cwd=ROOT, capture_output=True, text=True, check=True)
        return [ROOT / p for p in listed.stdout.split()]
    except (OSError, subprocess.CalledProcessError):
        return sorted(ROOT.glob("**/*.md"))


def main(argv):
    check = "--check" in argv
    stale = []
    for md in markdown_files():
        try:
            text, changed = process(md)
        except ValueError as e:
            print(f"tables.py: {e}", file=sys.stderr)
            return 1
        if changed:
            stale.append(md.relative_to(ROOT))
            if not check:
                md.write_text(text, encoding="utf-8")
    if check and stale:
        print("tables.py: tables differ from their results files in: " + ", ".join(map(str, stale))
              + " (run cases/tables.py)", file=sys.stderr)
        return 1
    if not check:
        print(f"tables.py: {len(stale)} file(s) rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
