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
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for ((k = 0; k < rounds; k++)); do
  for b in "$@"; do
    "$b" --benchmark_filter="$filter" --benchmark_min_time=0.3 --benchmark_format=csv 2>/dev/null |
      grep '^"' | awk -F, -v b="$(basename "$b")" '{print b, $1, $3}' >> "$out"
  done
done
"$python" - "$out" <<'PY'
import collections, statistics, sys
times = collections.defaultdict(list)
for line in open(sys.argv[1]):
    binary, name, t = line.split()
    times[(name.strip('"'), binary)].append(float(t))
for (name, binary), v in sorted(times.items()):
    rounds = " ".join(f"{t:.3f}" for t in v)
    print(f"{name:60s} {binary:20s} min {min(v):9.3f} median {statistics.median(v):9.3f} (n={len(v)}; rounds {rounds})")
PY
