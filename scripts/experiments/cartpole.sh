#!/usr/bin/env bash
# The cartpole runs of docs/results.md. Usage: scripts/experiments/cartpole.sh [BIN] [OUT]
set -u
BIN=${1:-build/safesac}
OUT=${2:-runs/results/cartpole}
mkdir -p "$OUT"
run() {  # name, then overrides
  local name=$1; shift
  for s in 0 1 2; do
    [ -f "$OUT/$name-s$s/summary.json" ] && continue
    "$BIN" train experiment=cartpole_fast seed=$s train.progress=off --out "$OUT/$name-s$s" --overwrite "$@" 2>&1 | tail -1
  done
}
case "${3:-all}" in
  unconstrained|all)
    run balance-sac algo=sac env=cartpole_balance train.total_steps=50000 train.eval_every=10000 \
      algo.actor_hidden=[128,128] algo.critic_hidden=[128,128]
    run swingup-sac algo=sac env=cartpole_swingup ;;&
  safe|all)
    run safe-sac algo=sac env=cartpole_swingup_safe
    run safe-safesac algo=safesac env=cartpole_swingup_safe
    run safe-saclag algo=saclag env=cartpole_swingup_safe algo.lambda_lr=0.05 ;;
esac
