#!/usr/bin/env bash
# The force loop of this tree against a base commit, paired in one run (issue 32 item 2): the
# base commit in a git worktree (created once, then reused), then benchmarks/force_loop_ab.py,
# which keeps one worker process per tree and alternates them round by round (ABBA), for the
# parallel bond and the flat joint on the 10,000-disk packing.
# Usage: bash benchmarks/force_loop_ab.sh [BASE_REV] [ROUNDS]
#   env: FORCE_AB_BASE_TREE (/tmp/rocklab_force_ab_<base>), STEPS (300), CALLS (60),
#        MODELS (parallel_bond,flat_joint), FORCE_AB_OUT (benchmarks/results/force_loop_ab/...)
set -euo pipefail
cd "$(dirname "$0")/.."
BASE_REV=${1:-1ea2078}
ROUNDS=${2:-15}
BASE=$(git rev-parse --short "$BASE_REV")
TREE=${FORCE_AB_BASE_TREE:-/tmp/rocklab_force_ab_$BASE}
[ -d "$TREE" ] || git worktree add -q --detach "$TREE" "$BASE"
[ "$(git -C "$TREE" rev-parse --short HEAD)" = "$BASE" ] || {
  echo "force_loop_ab: $TREE is not at $BASE; remove it or set FORCE_AB_BASE_TREE" >&2; exit 2; }
args=(--rounds "$ROUNDS" --steps "${STEPS:-300}" --calls "${CALLS:-60}"
      --models "${MODELS:-parallel_bond,flat_joint}")
[ -z "${FORCE_AB_OUT:-}" ] || args+=(--out "$FORCE_AB_OUT")
python -m benchmarks.force_loop_ab "$TREE" "${args[@]}"
