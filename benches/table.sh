#!/usr/bin/env bash
# The README's table: element-steps per second by stage, size, variant
# and thread count, from `examples/steps` (median of 3 runs each; one and
# two threads interleaved, with the speed-up of each pair), plus
# the triad bandwidth, and the scalar kernels (FDEM_SIMD=off) on one
# thread for the same run's ratio. Run from the workspace root:
# bash benches/table.sh | tee table.txt; python3 benches/table.py table.txt
set -euo pipefail
cargo build --release -q -p fdem-benches --examples
bin=target/release/examples
"$bin/bandwidth"
# One and two threads back to back, three times: the host's speed drifts
# over minutes, and runs side by side see the same drift (table.py pairs
# them for the speed-up).
for variant in intact cracked; do
  for spec in 1k:20000 10k:2000 100k:200 1M:20; do
    size=${spec%%:*}; steps=${spec##*:}
    for _ in 1 2 3; do
      for threads in 1 2; do
        RAYON_NUM_THREADS=$threads "$bin/steps" "$variant" "$size" "$steps" | sed "s/^/threads $threads: /"
      done
    done
  done
done
for variant in intact cracked; do
  for spec in 10k:2000 100k:200; do
    size=${spec%%:*}; steps=${spec##*:}
    for _ in 1 2 3; do
      FDEM_SIMD=off RAYON_NUM_THREADS=1 "$bin/steps" "$variant" "$size" "$steps" | sed "s/^/scalar threads 1: /"
    done
  done
done
