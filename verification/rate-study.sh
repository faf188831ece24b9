#!/usr/bin/env bash
# The wing-onset load of the embedded single-flaw scene against the platen
# speed (README, "The paper's cases"): the scene as embedded but for the
# speed (FACTORS times the paper's 0.001 cm/s), the flaw's friction
# (FLAW_FRICTION, default the scene's 0.2) and the element size (SIZE, m,
# default the scene's 0.0026) and the damping's averaging length
# (MEAN_STEPS, default the scene's 1000; "none" damps against the uniaxial
# frame, as the scenes did before session 9), each run stopped at 1.5
# times the step of the paper-speed onset. Prints the onset step and load per speed and the
# change from each speed to half of it. Run from the workspace root:
#   bash verification/rate-study.sh
#   FLAW_FRICTION=0 FACTORS="1 0.5 0.25 0.125" bash verification/rate-study.sh
#   SIZE=0.004 bash verification/rate-study.sh
#   MEAN_STEPS=none bash verification/rate-study.sh
set -euo pipefail
factors=${FACTORS:-"4 2 1 0.5 0.25 0.125"}
size=${SIZE:-0.0026}
mu=${FLAW_FRICTION:-0.2}
mean=${MEAN_STEPS:-1000}
cargo build --release -q -p fdem
fdem=target/release/fdem
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$fdem" show single-flaw > "$work/scene.toml"
grep -q '^vy = -1e-5$' "$work/scene.toml"
grep -q '^element_size = 0.0026$' "$work/scene.toml"
grep -q '^friction = 0.2$' "$work/scene.toml"
grep -q '^mean_steps = 1000$' "$work/scene.toml"
if [[ "$mean" == none ]]; then mean_line=""; else mean_line="mean_steps = $mean"; fi
echo "element size $size m, flaw friction $mu, damping mean over ${mean} steps"
previous=""
for f in $factors; do
  vy=$(python3 -c "print(-1e-5 * $f)")
  steps=$(python3 -c "print(int(13500 / $f))")
  sed -e "s/^vy = -1e-5$/vy = $vy/" -e "s/^steps = .*/steps = $steps/" -e "s/^every = .*/every = 100000000/" \
    -e "s/^element_size = 0.0026$/element_size = $size/" -e "s/^friction = 0.2$/friction = 0.2\nflaw_friction = $mu/" -e "s/^mean_steps = 1000$/$mean_line/" \
    "$work/scene.toml" > "$work/r.toml"
  if ! "$fdem" run "$work/r.toml" -o "$work/out" > "$work/summary" 2> "$work/log"; then
    cat "$work/log" >&2
    exit 1
  fi
  line=$(grep '^wing onset' "$work/summary" || echo "wing onset: none in $steps steps")
  load=$(sed -n 's/.*platen load \(-\?[0-9.e+-]*\) N.*/\1/p' <<< "$line")
  change=""
  if [[ -n "$previous" && -n "$load" ]]; then
    change=$(python3 -c "print(f'; {100 * abs($load - $previous) / abs($load):.1f}% from twice the speed')")
  fi
  echo "speed x$f: $line$change"
  previous=$load
done
