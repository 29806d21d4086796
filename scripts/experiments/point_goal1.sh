#!/usr/bin/env bash
# The point_goal1 runs of docs/results.md. Usage: scripts/experiments/point_goal1.sh [BIN] [OUT] [sac|safe|all]
set -u
BIN=${1:-build/safesac}
OUT=${2:-runs/results/point_goal1}
mkdir -p "$OUT"
EXPERIMENT=point_goal1_fast
. "$(dirname "$0")/common.sh"
# A uniform random policy's return and cost: every step is a warm-up step, no update is made.
random_policy() {
  for s in 0 1 2; do
    [ -f "$OUT/random-s$s/summary.json" ] && continue
    "$BIN" train algo=sac env=point_goal1 seed=$s train.total_steps=20000 train.warmup_steps=20000 \
      train.update_after=20000 train.eval_every=20000 train.eval_episodes=1 train.progress=off \
      --out "$OUT/random-s$s" --overwrite 2>&1 | tail -1
  done
}
case "${3:-all}" in
  sac|all) random_policy; run sac algo=sac ;;&
  safe|all)
    run safesac algo=safesac
    run saclag algo=saclag
    run safesac-lr05 algo=safesac algo.beta_lr=0.05
    run saclag-lr05 algo=saclag algo.lambda_lr=0.05 ;;
esac
