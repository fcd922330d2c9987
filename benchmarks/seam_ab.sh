#!/usr/bin/env bash
# The kernel of this tree against a base commit, paired in one run (issue 12: the law seam within
# 5 %; issue 30: its new form within 3 %). BASE_REV (default e7b00a4, the commit before issue 30's
# seam change) is checked out in a git worktree (created once, then reused), and both trees run
# the same benchmarks/engine_throughput.py on the 10,000-disk packing, for each contact model,
# PAIRS times; the tree that goes first alternates between pairs (A B, B A, ...: a drift of the
# host within a pair does not always favour the same tree), as benchmarks/paired.sh does. That
# script also times the UCS test and the threaded phase and knows one model only, so this one
# runs the throughput alone, per model, and summarises it itself.
#
# Usage: bash benchmarks/seam_ab.sh [BASE_REV] [PAIRS] [MODEL ...]
#   MODEL: parallel_bond (default) and/or flat_joint (engine_throughput.py --model)
#   env: STEPS (2000), REPEATS per run (3), BENCH_PACKING (../shared/bench/pack2d_N10000.txt),
#        SEAM_AB_OUT (benchmarks/results/seam_ab/<base>_vs_<head>), SEAM_AB_BASE_TREE
#        (/tmp/rocklab_seam_base_<base>)
# Prints, per model, the median contact-updates/s (wall and thread-CPU) of each tree over all
# its repeats and the ratio of the medians (this tree / base); the raw JSON stays in the output
# folder with the machine's load at the start and end of every run.
set -euo pipefail
cd "$(dirname "$0")/.."
BASE_REV=${1:-e7b00a4}
PAIRS=${2:-3}
shift $(( $# < 2 ? $# : 2 ))
MODELS=("${@:-parallel_bond}")
[ ${#MODELS[@]} -gt 0 ] || MODELS=(parallel_bond)
STEPS=${STEPS:-2000}
REPEATS=${REPEATS:-3}
REPO=$PWD
PACK=$(realpath "${BENCH_PACKING:-../shared/bench/pack2d_N10000.txt}")
BASE=$(git rev-parse --short "$BASE_REV")
HEAD_REV=$(git rev-parse --short HEAD)$([ -z "$(git status --porcelain rocklab plugins)" ] || echo "+dirty")
OUT=$(realpath -m "${SEAM_AB_OUT:-benchmarks/results/seam_ab/${BASE}_vs_${HEAD_REV}}")
TREE=${SEAM_AB_BASE_TREE:-/tmp/rocklab_seam_base_$BASE}
[ -d "$TREE" ] || git worktree add -q --detach "$TREE" "$BASE"
[ "$(git -C "$TREE" rev-parse --short HEAD)" = "$BASE" ] || {
  echo "seam_ab: $TREE is not at $BASE; remove it or set SEAM_AB_BASE_TREE" >&2; exit 2; }
mkdir -p "$OUT"

one() {  # tree tag model pair: one engine_throughput.py run, in its own tree and numba cache
  (cd "$1" && PYTHONPATH="$1:$1/plugins/rocklab-hertz/src" NUMBA_CACHE_DIR="$1/.numba_cache" \
     python benchmarks/engine_throughput.py --packing "$PACK" --model "$3" --steps "$STEPS" \
     --repeats "$REPEATS" --json > "$OUT/$2_$3_$4.json")
  # the script names the packing relative to its own tree: name it as this repository sees it
  python -m benchmarks.name_packing "$OUT/$2_$3_$4.json" "$(realpath --relative-to="$REPO" "$PACK")"
  echo "  pair $4 $3 $2 done" >&2
}

for model in "${MODELS[@]}"; do
  # compile (or load the cache) outside the pairs: the first run of a tree would pay for it
  for t in "$TREE" "$REPO"; do
    (cd "$t" && PYTHONPATH="$t:$t/plugins/rocklab-hertz/src" NUMBA_CACHE_DIR="$t/.numba_cache" \
       python benchmarks/engine_throughput.py --packing "$PACK" --model "$model" --steps 100 \
       --repeats 1 --json > /dev/null)
  done
  for k in $(seq 1 "$PAIRS"); do
    if [ $((k % 2)) -eq 1 ]; then
      one "$TREE" base "$model" "$k"; one "$REPO" head "$model" "$k"
    else
      one "$REPO" head "$model" "$k"; one "$TREE" base "$model" "$k"
    fi
  done
done

python - "$OUT" "$BASE" "$HEAD_REV" "${MODELS[@]}" <<'PY'
import glob, json, statistics as st, sys
out, base, head, *models = sys.argv[1:]
doc = {"base": base, "head": head, "models": {}}
for model in models:
    runs = {tag: [json.load(open(f)) for f in sorted(glob.glob(f"{out}/{tag}_{model}_*.json"))]
            for tag in ("base", "head")}
    row = {}
    for key, per in (("wall", "wall_s_all"), ("cpu", "cpu_s_all")):
        med = {}
        for tag, docs in runs.items():
            # every repeat of every run: n_contacts x steps / seconds
            rates = [d["n_contacts"] * d["steps"] / s for d in docs for s in d[per]]
            med[tag] = st.median(rates)
        row[key] = {"base_M_per_s": med["base"] / 1e6, "head_M_per_s": med["head"] / 1e6,
                    "ratio_head_over_base": med["head"] / med["base"]}
    row["n_runs"] = {tag: len(docs) for tag, docs in runs.items()}
    row["loadavg_start_end"] = [
        [d["machine"].get("loadavg_at_start"), d["machine"].get("loadavg_at_end")] for d in
        runs["base"] + runs["head"]]
    doc["models"][model] = row
    w, c = row["wall"], row["cpu"]
    print(f"{model}: base {base} {w['base_M_per_s']:.3f} M/s, head {head} {w['head_M_per_s']:.3f}"
          f" M/s, ratio {w['ratio_head_over_base']:.4f} (wall);  CPU {c['base_M_per_s']:.3f} vs "
          f"{c['head_M_per_s']:.3f}, ratio {c['ratio_head_over_base']:.4f}")
json.dump(doc, open(f"{out}/summary.json", "w"), indent=2)
print(f"raw and summary: {out}")
PY
