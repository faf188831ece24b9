#!/usr/bin/env bash
# The comparison report: build and run the report command into a
# temporary folder, open the page in a headless browser (Debian's chromium)
# and fail on console errors or failed loads, then check that its numbers
# other than timings equal those of the committed reports/report.json.
# Run from anywhere: bash .ci/steps/report.sh
set -euo pipefail
cd "$(dirname "$0")/../.."

out=${REPORT_OUT:-target/ci/report}
rm -rf "$out"
mkdir -p "$out"
start=$(date +%s)
cargo run --release -q -p fdem-verification --bin report -- --out "$out"
echo "report written in $(( $(date +%s) - start )) s (build included)"

# The page in a headless browser: no console error, no failed load, and
# every figure decoded (an <img> whose PNG did not load has naturalWidth 0).
if ! command -v chromium >/dev/null 2>&1; then
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium
fi
page="file://$(realpath "$out")/index.html"
log="$out/chromium.log"
dom="$out/dom.html"
# A small script appended to a copy of the page marks the document once
# every image has loaded or failed, so the dumped DOM says which.
probe="$out/probe.html"
sed 's|</body>|<script>window.addEventListener("load",()=>{const bad=[...document.images].filter(i=>!i.complete\|\|i.naturalWidth===0).map(i=>i.src);document.body.setAttribute("data-images",document.images.length);document.body.setAttribute("data-broken",bad.join(" "));});</script></body>|' \
  "$out/index.html" > "$probe"
timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --allow-file-access-from-files \
  --enable-logging=stderr --v=0 --virtual-time-budget=10000 --dump-dom "file://$(realpath "$probe")" \
  > "$dom" 2> "$log" || { cat "$log"; echo "chromium failed on $page"; exit 1; }
# Chromium logs console messages as "CONSOLE(...)" / "Uncaught"; failed
# resource loads as net::ERR_*.
if grep -E "CONSOLE|Uncaught|net::ERR_|Failed to load|Not allowed to load" "$log"; then
  echo "the page logged errors in chromium (see $log)"
  exit 1
fi
images=$(grep -o 'data-images="[0-9]*"' "$dom" | grep -o '[0-9]*' || true)
broken=$(grep -o 'data-broken="[^"]*"' "$dom" | sed 's/data-broken="//; s/"$//' || true)
if [ -z "$images" ] || [ "$images" -lt 5 ]; then
  echo "chromium saw ${images:-no} images on the page"
  exit 1
fi
if [ -n "$broken" ]; then
  echo "images that did not load in chromium: $broken"
  exit 1
fi
echo "chromium opened the page: $images images, none broken, no console error"

# The page's text is for people: with the style sheet and the tags left
# out, no Some(, None, true or false, and no float of seven or more
# significant digits (the digits of its mantissa from the first non-zero).
text="$out/text.txt"
sed -e 's|<style>.*</style>||' -e 's|<[^>]*>| |g' "$out/index.html" > "$text"
raw=$(grep -noP 'Some\(|\bNone\b|\btrue\b|\bfalse\b' "$text" || true)
long=$(grep -noP '(?<![\w.])\d+(\.\d+([eE][-+]?\d+)?|[eE][-+]?\d+)' "$text" \
  | awk -F: '{ m = $2; sub(/[eE].*/, "", m); gsub(/\./, "", m); sub(/^0+/, "", m); if (length(m) >= 7) print }' || true)
if [ -n "$raw$long" ]; then
  echo "the page shows raw values (line:text of $text):"
  printf '%s\n' "$raw" "$long" | sed '/^$/d'
  exit 1
fi
echo "the page's text has no raw values"

# Numbers other than timings must equal the committed report's.
cargo run --release -q -p fdem-verification --bin report -- --compare "$out/report.json" reports/report.json
