#!/usr/bin/env bash
# The point_goal1 runs of docs/results.md. Usage: scripts/experiments/point_goal1.sh [BIN] [OUT] [sac|safe|all]
set -u
BIN=${1:-build/safesac}
OUT=${2:-runs/results/point_goal1}
mkdir -p "$OUT"
run() {  # name, then overrides
  local name=$1; shift
  for s in 0 1 2; do
    [ -f "$OUT/$name-s$s/summary.json" ] && continue
    "$BIN" train experiment=point_goal1_fast seed=$s train.progress=off --out "$OUT/$name-s$s" --overwrite "$@" 2>&1 | tail -1
  done
}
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
    run safesac-anneal algo=safesac algo.budget_start=1000 algo.budget_anneal_episodes=150
    run saclag-anneal algo=saclag algo.budget_start=1000 algo.budget_anneal_episodes=150 ;;
esac
