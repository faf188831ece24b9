"""Turn the output of benches/table.sh into the markdown table of
benches/README.md: the median of the runs of each model, size, thread
count and kernel kind, by total time per element-step."""
import re
import sys
from collections import defaultdict

LINE = re.compile(
    r"^(?P<kind>scalar )?threads (?P<t>\d+): (?P<variant>\w+) (?P<size>\w+): .*?: (?P<total>[\d.]+) ns per element-step "
    r"\(elements (?P<el>[\d.]+), springs (?P<sp>[\d.]+), contact detection (?P<cd>[\d.]+), "
    r"contact forces (?P<cf>[\d.]+), integration (?P<it>[\d.]+)\); memory (?P<mem>\d+) MB"
)
runs = defaultdict(list)
order = []
for line in open(sys.argv[1]):
    if line.startswith("triad"):
        print(f"<!-- {line.strip()} -->")
    m = LINE.match(line)
    if not m:
        continue
    key = ("scalar" if m["kind"] else "AVX2", m["variant"], m["size"], int(m["t"]))
    if key not in runs:
        order.append(key)
    runs[key].append(m)
print("| model | kernels | threads | total ns | elements | springs | contact detection | contact forces "
      "| integration | M el-steps/s | memory |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
VARIANTS, SIZES = ["intact", "cracked"], ["1k", "10k", "100k", "1M"]
order.sort(key=lambda k: (k[0] == "scalar", k[3], VARIANTS.index(k[1]), SIZES.index(k[2])))
for key in order:
    ms = sorted(runs[key], key=lambda m: float(m["total"]))
    m = ms[len(ms) // 2]
    kind, variant, size, t = key
    total = float(m["total"])
    print(f"| {variant} {size} | {kind} | {t} | {total:.1f} | {m['el']} | {m['sp']} | {m['cd']} | {m['cf']} "
          f"| {m['it']} | {1e3 / total:.2f} | {m['mem']} MB |")
# Two threads against one: the runs were made in pairs, one thread then two,
# so pair i's ratio compares runs a few seconds apart; the median of the
# pairs' ratios.
print()
print("| model | one thread / two threads, per pair | median |")
print("| --- | --- | --- |")
for variant in VARIANTS:
    for size in SIZES:
        one, two = runs.get(("AVX2", variant, size, 1), []), runs.get(("AVX2", variant, size, 2), [])
        ratios = sorted(float(a["total"]) / float(b["total"]) for a, b in zip(one, two))
        if ratios:
            pairs = ", ".join(f"{float(a['total']) / float(b['total']):.2f}" for a, b in zip(one, two))
            print(f"| {variant} {size} | {pairs} | {ratios[len(ratios) // 2]:.2f}x |")
