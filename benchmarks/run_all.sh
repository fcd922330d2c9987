#!/usr/bin/env bash
# Run every engine benchmark and keep the raw JSON under benchmarks/results/ (see README.md).
#
#   bash benchmarks/run_all.sh            # all (about 12-15 min on an idle 2-core box)
#   ONLY="throughput yade" bash benchmarks/run_all.sh
#   MAX_LOAD=1.5 WAIT_S=600 bash ...      # wait (up to WAIT_S) for the 1-min load average
#                                         # to fall below MAX_LOAD before each group
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
OUT="${OUT:-$HERE/results}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-/tmp/nb_bench}"
export ROCKLAB_CACHE_DIR="${ROCKLAB_CACHE_DIR:-/tmp/rocklab_bench_cache}"
PACK="${PACK:-$(cd "$(dirname "$0")/../.." && pwd)/shared/bench/pack2d_N10000.txt}"
ONLY="${ONLY:-throughput yade yade3d scaling ucs profile}"
MAX_LOAD="${MAX_LOAD:-100}"
WAIT_S="${WAIT_S:-0}"
PY="${PYTHON:-python}"
cd "$HERE/.."  # the benchmarks are modules of the repository's `benchmarks` package

wait_quiet() {
  local t0=$SECONDS
  while :; do
    local l; l=$(cut -d' ' -f1 /proc/loadavg)
    if awk -v l="$l" -v m="$MAX_LOAD" 'BEGIN{exit !(l < m)}'; then break; fi
    if (( SECONDS - t0 >= WAIT_S )); then echo "load $l still >= $MAX_LOAD after ${WAIT_S}s; running anyway" >&2; break; fi
    sleep 10
  done
  echo "[$(date +%T)] load: $(cat /proc/loadavg)" >&2
}

has() { [[ " $ONLY " == *" $1 "* ]]; }

if has throughput; then
  wait_quiet
  $PY -m benchmarks.engine_throughput --steps 2000 --repeats 5 --json > "$OUT/throughput_paper_1proc.json"
  $PY -m benchmarks.engine_throughput --packing "$PACK" --order file --steps 2000 --repeats 5 --json > "$OUT/throughput_pack10k_file_1proc.json"
  $PY -m benchmarks.engine_throughput --packing "$PACK" --order morton --steps 2000 --repeats 5 --json > "$OUT/throughput_pack10k_morton_1proc.json"
  wait_quiet
  $PY -m benchmarks.engine_throughput --steps 2000 --repeats 5 --threads 2 --json > "$OUT/throughput_paper_2proc.json"
  $PY -m benchmarks.engine_throughput --packing "$PACK" --order file --steps 2000 --repeats 5 --threads 2 --json > "$OUT/throughput_pack10k_file_2proc.json"
fi

if has yade && command -v yade >/dev/null; then
  # YADE baseline, same packing, right after rocklab (run from a scratch copy: the script
  # regenerates the packing only if the file is missing)
  wait_quiet
  tmp=$(mktemp -d); cp "$(dirname "$PACK")/yade_bench2d.py" "$PACK" "$tmp/"
  : > "$OUT/yade_cohfrict_1thread.txt"
  : > "$OUT/throughput_pack10k_morton_next_to_yade.jsonl"
  : > "$OUT/throughput_pack10k_file_next_to_yade.jsonl"
  # interleaved, so each YADE run has a rocklab run next to it on the same host state (the
  # host's speed drifts by up to 1.7x within minutes): compare the ratios of pairs
  for i in 1 2 3 4; do
    (cd "$tmp" && yade -j1 -n -x yade_bench2d.py 2>&1 | grep -E "^RESULT") >> "$OUT/yade_cohfrict_1thread.txt"
    $PY -m benchmarks.engine_throughput --packing "$PACK" --order morton --steps 2000 --repeats 1 --json >> "$OUT/throughput_pack10k_morton_next_to_yade.jsonl"
    $PY -m benchmarks.engine_throughput --packing "$PACK" --order file --steps 2000 --repeats 1 --json >> "$OUT/throughput_pack10k_file_next_to_yade.jsonl"
  done
  rm -rf "$tmp"
fi

if has yade3d && command -v yade >/dev/null; then
  # the 3D baseline (issue 31): yade_bench3d.py on pack3d_N10000 and rocklab's 3D loop on the
  # same spheres, interleaved as the 2D pairs are
  wait_quiet
  PACK3="$(dirname "$PACK")/pack3d_N10000.txt"
  tmp=$(mktemp -d); cp "$(dirname "$PACK")/yade_bench3d.py" "$PACK3" "$tmp/"
  : > "$OUT/yade3d_cohfrict_1thread.txt"
  : > "$OUT/throughput3d_pack10k_morton_next_to_yade.jsonl"
  for i in 1 2 3 4; do
    (cd "$tmp" && yade -j1 -n -x yade_bench3d.py 2>&1 | grep -E "^RESULT") >> "$OUT/yade3d_cohfrict_1thread.txt"
    $PY -m benchmarks.engine_throughput --packing "$PACK3" --order morton --steps 1000 --repeats 1 --json >> "$OUT/throughput3d_pack10k_morton_next_to_yade.jsonl"
  done
  rm -rf "$tmp"
fi

if has scaling; then
  wait_quiet
  $PY -m benchmarks.engine_scaling --repeats 3 > "$OUT/scaling_morton.jsonl"
  $PY -m benchmarks.engine_scaling --repeats 3 --order file --sizes 1000,10000,100000 > "$OUT/scaling_file.jsonl"
  $PY -m benchmarks.engine_scaling --repeats 3 --generator genesis --sizes 1000 > "$OUT/scaling_genesis_1k.jsonl"
fi

if has ucs; then
  for i in 1 2 3; do
    wait_quiet
    $PY -m benchmarks.ucs_paper_specimen --curve "$OUT/ucs_curve_$i.csv" > "$OUT/ucs_$i.json"
  done
fi

if has profile; then
  wait_quiet
  $PY -m benchmarks.profile_engine --sections a,b,c --steps 1000 --rounds 9 > "$OUT/profile_abc.jsonl"
fi
echo "done: $OUT" >&2
