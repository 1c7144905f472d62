#!/usr/bin/env bash
# The CMA "to capacity" run of issue 16: BC warm start then DAgger, 24 rounds, ~54k training env
# steps at 32 px, validated after every round on val_unseen episodes 200-249 (disjoint from the
# first 100 that comparison tables report). Resumable: re-run the same line (it passes --resume).
#   bash baselines/cma/train_capacity.sh SEED [OUT]      e.g.  bash baselines/cma/train_capacity.sh 0
# GEN picks the instruction generator version of the train and validation text (default 3, the
# benchmark); the shipped seed-0 run is v2 text: GEN=2 bash baselines/cma/train_capacity.sh 0 runs/cma_cap_wp_s0
# One core, low priority, as run on the shared 2-core machine:
set -euo pipefail
SEED=${1:?usage: train_capacity.sh SEED [OUT]}
OUT=${2:-runs/cma_s$SEED}
PY=${PYTHON:-python}
GEN=${GEN:-3}
rep() { local v=$1 n=$2; printf "$v%.0s," $(seq "$n"); }
BETAS="1,0.75,0.5,0.3,0.2,0.1,$(rep 0 18)"
EPISODES="400,$(rep 250 9)$(rep 400 14)"
EPOCHS="6,4,$(rep 3 6)$(rep 2 16)"
OMP_NUM_THREADS=1 exec nice -n 15 "$PY" -m scripts.train_cma --out "$OUT" --resolution 32 --seed "$SEED" \
  --betas "${BETAS%,}" --episodes "${EPISODES%,}" --epochs "${EPOCHS%,}" \
  --train-split "train@v$GEN" --val-split "val_unseen@v$GEN" --val-episodes 50 --val-start 200 --quiet --resume
