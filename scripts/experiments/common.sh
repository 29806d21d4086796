# Shared by the experiment scripts (sourced): run NAME [overrides...] trains seeds $SEEDS (default
# 0 1 2) of `$BIN train experiment=$EXPERIMENT` into $OUT/NAME-sS, skipping finished runs, and,
# with EVAL_EPISODES set, re-evaluates each final policy on that many episodes (DIR/eval.json).
run() {
  local name=$1; shift
  for s in ${SEEDS:-0 1 2}; do
    local dir="$OUT/$name-s$s"
    if [ ! -f "$dir/summary.json" ]; then
      "$BIN" train experiment="$EXPERIMENT" seed="$s" train.progress=off --out "$dir" --overwrite "$@" 2>&1 | tail -1
    fi
    if [ -n "${EVAL_EPISODES:-}" ] && [ ! -f "$dir/eval.json" ]; then
      "$BIN" eval "$dir" --episodes "$EVAL_EPISODES" > /dev/null
    fi
  done
}
