#!/usr/bin/env bash
# The main job (README, first command): the Zeerijp-3a compaction column (cases/zeerijp3a/)
# computed from the digital sandstone through NAM's pressure history, with the linear and RTiCM
# points NAM and TNO use beside it, and its figures. The DEM samples run on two MPI ranks
# (SSCM_MPI_RANKS); their consolidated states are cached ($SSCM_RVE_CACHE_DIR, else
# ~/.cache/sscm/rve_fmu), so a second run skips the consolidation. Outputs under
# OUT/zeerijp3a (OUT: $SSCM_OUT, default out). The lab samples: cases/lab/run_samples.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${SSCM_OUT:-out}
[ -x build/bin/sscm-column ] || { echo "main.sh: build first (see README.md)"; exit 1; }
SSCM_MPI_RANKS=${SSCM_MPI_RANKS:-2} bash cases/zeerijp3a/run.sh cases/zeerijp3a/column.toml "$out/zeerijp3a"
