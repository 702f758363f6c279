#!/usr/bin/python3
"""Blocks of the measured ZRP-3A core-plug porosity for the column (column_core_porosity.toml).

  /usr/bin/python3 cases/zeerijp3a/make_core_blocks.py [PLUGS.csv] [OUT.csv]

The plugs (core_plug_porosity_zrp3a.csv beside this script, NAM core analysis: measured depth along hole, MD) have no
deviation survey beside them, so they cannot be placed at their true vertical depth. The blocks
are placed by position in the cored interval instead: the column's 31 blocks of 7 m (2940-3157 m
TVD, the DSS zones of porosity_log_reconstructed.csv) are mapped linearly, top to bottom, onto
the MD span of the plugs (3521.02-3671.0 m), and each block takes the mean porosity of the plugs
in its share of that span (about 4.8 m MD). A block whose share holds no plug takes the mean of
its two neighbours' shares. Writes block, depth_top_m, depth_bottom_m, porosity, plugs, md_top_m,
md_bottom_m (comment lines say how it was made).
"""
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
plugs_csv = Path(sys.argv[1]) if len(sys.argv) > 1 else here / "core_plug_porosity_zrp3a.csv"
out_csv = Path(sys.argv[2]) if len(sys.argv) > 2 else here / "core_plug_blocks.csv"

md, phi = [], []
for line in open(plugs_csv):
    if line.startswith("#") or line.startswith("depth"):
        continue
    a, b = line.strip().split(",")
    md.append(float(a))
    phi.append(float(b))
top_tvd, n, h = 2940.0, 31, 7.0
md0, md1 = min(md), max(md)
share = (md1 - md0) / n
rows = []
for k in range(n):
    lo, hi = md0 + k * share, md0 + (k + 1) * share
    inside = [p for d, p in zip(md, phi) if lo <= d < hi or (k == n - 1 and d == hi)]
    rows.append([k + 1, top_tvd + k * h, top_tvd + (k + 1) * h, sum(inside) / len(inside) if inside else None,
                 len(inside), lo, hi])
for k, r in enumerate(rows):  # empty shares: mean of the neighbours' porosity
    if r[3] is None:
        nb = [rows[j][3] for j in (k - 1, k + 1) if 0 <= j < n and rows[j][3] is not None]
        r[3] = sum(nb) / len(nb)
with open(out_csv, "w") as f:
    f.write("# MEASURED core-plug porosity of ZRP-3A (NAM core analysis, NLOG document 3484333644; see\n"
            "# core_plug_porosity_zrp3a.csv), averaged per block by POSITION IN THE CORED\n"
            f"# INTERVAL: the 31 blocks of 7 m from {top_tvd:.0f} m TVD are mapped linearly onto the plugs' MD span\n"
            f"# {md0:.2f}-{md1:.2f} m (no deviation survey here to place them at their true vertical depth).\n"
            "# Plug porosity (measured at laboratory conditions), not well-log porosity. Made by make_core_blocks.py.\n")
    f.write("block,depth_top_m,depth_bottom_m,porosity,plugs,md_top_m,md_bottom_m\n")
    for r in rows:
        f.write(f"{r[0]},{r[1]:.1f},{r[2]:.1f},{r[3]:.4f},{r[4]},{r[5]:.2f},{r[6]:.2f}\n")
print(f"-> {out_csv}: porosity {min(r[3] for r in rows):.3f}-{max(r[3] for r in rows):.3f}, "
      f"{sum(1 for r in rows if r[4] == 0)} blocks without a plug")
