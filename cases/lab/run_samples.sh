#!/usr/bin/env bash
# The digital lab's showcase: the three digital samples
# of Mehranpour et al. (2021) generated and plotted, and the uniaxial-strain depletion of the
# 21.5 % sample (35 -> 67 MPa, the paper's Fig. 13/14 path) with its figure (~4 min on 2 cores).
# Outputs under OUT/lab (OUT: $SSCM_OUT, default out). The other lab cases: cases/lab/README.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${SSCM_OUT:-out}
[ -x build/bin/sscm-rve ] || { echo "run_samples.sh: build first (see README.md)"; exit 1; }
for sample in phi134 phi215 phi264; do
  build/bin/sscm-rve pack cases/lab/$sample/sample.toml --out "$out/lab/$sample"
  /usr/bin/python3 cases/lab/plot_packing.py "$out/lab/$sample"
done
/usr/bin/python3 cases/lab/samples_table.py "$out/lab" | tee "$out/lab/samples_table.md"
build/bin/sscm-rve run cases/lab/phi215/uniaxial_depletion.toml --out "$out/lab/phi215/uniaxial_depletion"
