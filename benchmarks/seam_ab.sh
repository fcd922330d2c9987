#!/usr/bin/env bash
# Paired A/B of the kernel before and after the contact-law seam (issue 12: within 5 % on the
# 10,000-disk benchmark packing): the pre-seam commit d1d0fce in a git worktree and the current
# tree, interleaved A B A B ..., each `engine_throughput.py --packing ... --json`.
# Usage: bash benchmarks/seam_ab.sh [ROUNDS] [STEPS]   (writes benchmarks/results/session4/seam_ab/)
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-3}; STEPS=${2:-1000}
OUT=benchmarks/results/session4/seam_ab
OLD=${SEAM_AB_OLD_TREE:-/tmp/rocklab_pre_seam}
PACK=${BENCH_PACKING:-../shared/bench/pack2d_N10000.txt}
[ -d "$OLD" ] || git worktree add -q --detach "$OLD" d1d0fce
mkdir -p "$OUT"
for r in $(seq 1 "$ROUNDS"); do
  (cd "$OLD" && PYTHONPATH="$OLD" python -m benchmarks.engine_throughput --packing "$(realpath -m "$OLDPWD/$PACK")" \
      --steps "$STEPS" --repeats 3 --json) > "$OUT/pre_seam_$r.json"
  python -m benchmarks.engine_throughput --packing "$PACK" --steps "$STEPS" --repeats 3 --json \
      > "$OUT/seam_$r.json"
done
python - "$OUT" <<'PY'
import json, sys, glob, statistics as st
out = sys.argv[1]
def load(pattern, key):
    return [json.load(open(f))[key] for f in sorted(glob.glob(f"{out}/{pattern}"))]
doc = {}
# wall-time rates, and CPU-time rates (thread CPU: robust to descheduling on a loaded host)
for key in ("contact_updates_per_s", "contact_updates_per_cpu_s"):
    a, b = load("pre_seam_*.json", key), load("seam_*.json", key)
    ratios = [y / x for x, y in zip(a, b)]
    doc[key] = {"pre_seam_M": [x / 1e6 for x in a], "seam_M": [y / 1e6 for y in b],
                "ratio_per_round": ratios, "median_ratio": st.median(ratios)}
doc["loadavg_at_start"] = load("*.json", "machine")
json.dump(doc, open(f"{out}/summary.json", "w"), indent=2)
print(json.dumps(doc, indent=2))
PY
