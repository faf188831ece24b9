#!/usr/bin/env bash
# The README's table: element-steps per second by stage, size, variant
# and thread count, from `examples/steps` (median of 3 runs each), plus
# the triad bandwidth. Run from the workspace root: bash benches/table.sh
set -euo pipefail
cargo build --release -q -p fdem-benches --examples
bin=target/release/examples
"$bin/bandwidth"
for threads in 1 2; do
  for variant in intact cracked; do
    for spec in 1k:20000 10k:2000 100k:200 1M:20; do
      size=${spec%%:*}; steps=${spec##*:}
      for _ in 1 2 3; do
        RAYON_NUM_THREADS=$threads "$bin/steps" "$variant" "$size" "$steps" | sed "s/^/threads $threads: /"
      done
    done
  done
done
