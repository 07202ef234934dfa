#!/usr/bin/env bash
# A/B timing on a noisy machine: runs each benchmark binary in turn, N rounds, and prints the
# minimum and the median of each benchmark's real time per binary, and every round's figure in
# order. Interleaving the binaries exposes both to the same drift of the machine's speed (on the shared development VM the same
# binary differs by up to 40 % over minutes); the minimum is the least disturbed run.
#   scripts/ab_bench.sh FILTER N BINARY...
#   scripts/ab_bench.sh 'BM_pipeline_pass/pass:4/threads:1' 6 /tmp/bench_before build/bin/bench_step
# Binaries are told apart by file name, so copy them to distinct names first.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 FILTER ROUNDS BINARY..." >&2
  exit 2
fi
filter=$1
rounds=$2
shift 2
python=/usr/bin/python3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# JSON, not CSV: Google Benchmark's CSV reporter aborts when the selected benchmarks do not all
# have the same counters.
for ((k = 0; k < rounds; k++)); do
  for b in "$@"; do
    "$b" --benchmark_filter="$filter" --benchmark_min_time=0.3 --benchmark_format=json \
      > "$out/$(printf %03d "$k")_$(basename "$b").json" 2>/dev/null
  done
done
"$python" - "$out" <<'PY'
import collections, glob, json, os, statistics, sys
times = collections.defaultdict(list)
for path in sorted(glob.glob(os.path.join(sys.argv[1], "*.json"))):
    binary = os.path.basename(path)[4:-5]
    for b in json.load(open(path))["benchmarks"]:
        if b.get("run_type", "iteration") == "iteration":
            times[(b["name"], binary)].append(float(b["real_time"]))
for (name, binary), v in sorted(times.items()):
    rounds = " ".join(f"{t:.3f}" for t in v)
    print(f"{name:60s} {binary:20s} min {min(v):9.3f} median {statistics.median(v):9.3f} (n={len(v)}; rounds {rounds})")
PY
