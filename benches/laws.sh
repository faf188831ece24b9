#!/usr/bin/env bash
# The softening law's cost per element-step against the brittle law's:
# `examples/steps` on the `law/` benchmark's two models, one thread,
# alternated ROUNDS times (default 7) so that both see the same drift of a
# shared host; prints each pair's ratio and the median of the ratios.
# Run from the workspace root: bash benches/laws.sh [ROUNDS]
set -euo pipefail
rounds=${1:-7}
cargo build --release -q -p fdem-benches --examples
bin=${CARGO_TARGET_DIR:-target}/release/examples
for spec in 10k:2000 100k:200; do
  size=${spec%%:*}; steps=${spec##*:}
  ratios=()
  for _ in $(seq "$rounds"); do
    b=$(RAYON_NUM_THREADS=1 "$bin/steps" brittle "$size" "$steps" | sed -E 's/.*: ([0-9.]+) ns per element-step.*/\1/')
    s=$(RAYON_NUM_THREADS=1 "$bin/steps" softening "$size" "$steps" | sed -E 's/.*: ([0-9.]+) ns per element-step.*/\1/')
    r=$(python3 -c "print(f'{$s / $b:.3f}')")
    echo "$size: brittle $b ns, softening $s ns per element-step, ratio $r"
    ratios+=("$r")
  done
  python3 -c "import statistics, sys; print(f'$size: median ratio {statistics.median(map(float, sys.argv[1:])):.3f} over ${rounds} pairs')" "${ratios[@]}"
done
