#!/usr/bin/env bash
# The engine against an earlier commit, measured in one run (issue 16 item 5: "reported paired
# with the old code in one run"): OLD_REV in a git worktree and the current tree, PAIRS times,
# the first tree of a pair alternating (old first in odd pairs), each time
#   engine_throughput.py on the 10,000-disk benchmark packing (Morton order, 2,000 steps x 3),
#   ucs_paper_specimen.py (the paper specimen's UCS test, constant 0.05 m/s, to 70 % post-peak),
#   threads.py at 10^5 disks (serial, threaded-1, threaded-2; one round of 300 steps).
# Usage: bash benchmarks/paired.sh OLD_REV OUT_DIR [PAIRS]
#   then: python -m benchmarks.summarize_paired OUT_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
OLD_REV=$1
OUT=$(realpath -m "$2")
PAIRS=${3:-2}
OLD=${PAIRED_OLD_TREE:-/tmp/rocklab_paired_$OLD_REV}
PACK=$(realpath "${BENCH_PACKING:-../shared/bench/pack2d_N10000.txt}")
[ -d "$OLD" ] || git worktree add -q --detach "$OLD" "$OLD_REV"
mkdir -p "$OUT"
REPO=$PWD
one() {  # tree tag pair
  (cd "$1" && export PYTHONPATH="$1" ROCKLAB_BENCH_PACKING="$PACK" &&
   python -m benchmarks.engine_throughput --packing "$PACK" --order morton --steps 2000 \
       --repeats 3 --json > "$OUT/throughput_$2_$3.json" &&
   # the script names the packing relative to its own tree: name it as this repository sees it
   (cd "$REPO" && python -m benchmarks.name_packing "$OUT/throughput_$2_$3.json" \
       "$(realpath --relative-to="$REPO" "$PACK")") &&
   python -m benchmarks.ucs_paper_specimen > "$OUT/ucs_$2_$3.json" &&
   python -m benchmarks.threads --n 100000 --steps 300 --rounds 1 \
       --out "$OUT/threads_$2_$3.json" > /dev/null)
}
# the tree that goes first alternates (ABBA...), so a drift of the host within a pair does not
# always favour the same tree
for k in $(seq 1 "$PAIRS"); do
  if [ $((k % 2)) -eq 1 ]; then
    one "$OLD" before "$k"; one "$REPO" after "$k"
  else
    one "$REPO" after "$k"; one "$OLD" before "$k"
  fi
done
echo "{\"old_rev\": \"$OLD_REV\", \"new_rev\": \"$(git rev-parse --short HEAD)\", \"dirty\": $([ -z "$(git status --porcelain rocklab)" ] && echo false || echo true), \"pairs\": $PAIRS}" > "$OUT/paired.json"
