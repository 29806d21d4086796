#!/usr/bin/env bash
# The pendulum_safe runs of docs/results.md (session 3): 50k steps, 200 evaluation episodes, seeds 0-5.
# Usage: scripts/experiments/pendulum_safe.sh [BIN] [OUT]
set -u
BIN=${1:-build/safesac}
OUT=${2:-runs/results/pendulum_safe}
EXPERIMENT=demo
SEEDS="0 1 2 3 4 5"
mkdir -p "$OUT"
. "$(dirname "$0")/common.sh"
common=(train.total_steps=50000 train.eval_episodes=200)
run sac algo=sac "${common[@]}"
run safesac algo=safesac "${common[@]}"
run safesac-lr05 algo=safesac algo.beta_lr=0.05 "${common[@]}"
run safesac-cls algo=safesac algo.safety_model=classifier algo.p_min=0.3679 "${common[@]}"
run saclag algo=saclag "${common[@]}"
