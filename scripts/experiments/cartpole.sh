#!/usr/bin/env bash
# The cartpole runs of docs/results.md. Usage: scripts/experiments/cartpole.sh [BIN] [OUT] [unconstrained|safe|all]
set -u
BIN=${1:-build/safesac}
OUT=${2:-runs/results/cartpole}
EXPERIMENT=cartpole_fast
mkdir -p "$OUT"
. "$(dirname "$0")/common.sh"
case "${3:-all}" in
  unconstrained|all)
    # cartpole_fast decides every 4 physics steps: 12,500 decisions are 50,000 physics steps.
    run balance-sac algo=sac env=cartpole_balance train.total_steps=12500 train.eval_every=2500 \
      algo.actor_hidden=[128,128] algo.critic_hidden=[128,128]
    run swingup-sac algo=sac env=cartpole_swingup ;;&
  safe|all)
    # The session-3 table: final policies re-evaluated on 20 episodes.
    EVAL_EPISODES=20
    run safe-sac algo=sac env=cartpole_swingup_safe
    run safe-safesac algo=safesac env=cartpole_swingup_safe
    run safe-saclag algo=saclag env=cartpole_swingup_safe
    run safe-safesac-lr05 algo=safesac env=cartpole_swingup_safe algo.beta_lr=0.05
    run safe-saclag-lr05 algo=saclag env=cartpole_swingup_safe algo.lambda_lr=0.05
    run safe-safesac-cls algo=safesac env=cartpole_swingup_safe algo.safety_model=classifier algo.p_min=0.3679 ;;
esac
