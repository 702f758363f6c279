#!/usr/bin/env bash
# The main job (README, first command). For now the richest lab case that exists: the three
# digital samples of Mehranpour et al. (2021) generated and plotted, and the uniaxial-strain
# depletion of the 21.5 % sample (35 -> 67 MPa, the paper's Fig. 13/14 path) with its figure.
# It becomes the Zeerijp-3a column once that exists. Outputs under out/ (override with SSCM_OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${SSCM_OUT:-out}
[ -x build/bin/sscm-rve ] || { echo "main.sh: build first (see README.md)"; exit 1; }
for sample in phi134 phi215 phi264; do
  build/bin/sscm-rve pack cases/lab/$sample/sample.toml --out "$out/lab/$sample"
  /usr/bin/python3 cases/lab/plot_packing.py "$out/lab/$sample"
done
/usr/bin/python3 cases/lab/samples_table.py "$out/lab" | tee "$out/lab/samples_table.md"
build/bin/sscm-rve run cases/lab/phi215/uniaxial_depletion.toml --out "$out/lab/phi215/uniaxial_depletion"
# The Zeerijp-3a column (cases/zeerijp3a/) with the two continuum points NAM and TNO use, through
# NAM's pressure history (a few seconds); the DEM column joins when its window rate is resolved
# (issue 13: cases/zeerijp3a/README.md).
[ -x build/bin/sscm-column ] || { echo "main.sh: build first (see README.md)"; exit 1; }
for kind in linear rticm; do
  build/bin/sscm-column cases/zeerijp3a/column.toml --out "$out/zeerijp3a/$kind" --set material.kind=$kind \
    --set material.class_porosity_width=0 --quiet --no-plot
done
/usr/bin/python3 cases/zeerijp3a/plot.py "$out/zeerijp3a"
