#!/usr/bin/env bash
# How close the two-thread step comes to what this machine gives two
# threads that share nothing: per round, one thread alone, then two
# one-thread processes side by side (one per CPU), then one two-thread
# process, all on the same model. Prints each round's throughput of the
# pair of processes (t_alone / t_a + t_alone / t_b) and the two-thread
# speed-up (t_alone / t_two). Run from the workspace root:
# bash benches/ceiling.sh [intact|cracked] [steps] [rounds]
set -euo pipefail
variant=${1:-intact}; steps=${2:-300}; rounds=${3:-8}
cargo build --release -q -p fdem-benches --example steps
bin=target/release/examples/steps
ns() { sed -n 's/.*: \([0-9.]*\) ns per element-step.*/\1/p'; }
for _ in $(seq "$rounds"); do
  alone=$(RAYON_NUM_THREADS=1 "$bin" "$variant" 100k "$steps" | ns)
  pair=$( (RAYON_NUM_THREADS=1 taskset -c 0 "$bin" "$variant" 100k "$steps" | ns &
           RAYON_NUM_THREADS=1 taskset -c 1 "$bin" "$variant" 100k "$steps" | ns; wait) | tr '\n' ' ')
  two=$(RAYON_NUM_THREADS=2 "$bin" "$variant" 100k "$steps" | ns)
  read -r a b <<< "$pair"
  python3 -c "a, x, y, p = $alone, $a, $b, $two; print(f'$variant 100k: alone {a:.1f} ns, side by side {x:.1f} and {y:.1f} (throughput {a / x + a / y:.2f}x), two threads {p:.1f} ({a / p:.2f}x)')"
done
