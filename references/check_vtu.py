"""Read an fdem output folder back with meshio and check it is complete.

Usage: python check_vtu.py OUT_DIR

Checks that every frame listed in elements.pvd and interfaces.pvd reads,
that the element frames hold as many triangles as summary.json says, with
point data `displacement`, `velocity` and cell data `stress`, `strain`, and
that every value is finite. Exits non-zero with a message otherwise.
"""

import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np


def frames(pvd: Path) -> list[Path]:
    root = ET.parse(pvd).getroot()
    return [pvd.parent / d.attrib["file"] for d in root.iter("DataSet")]


def main() -> int:
    out = Path(sys.argv[1])
    summary = json.loads((out / "summary.json").read_text())
    n_el, n_if = summary["elements"], summary["interfaces"]
    el = frames(out / "elements.pvd")
    itf = frames(out / "interfaces.pvd")
    if not el or len(el) != len(itf):
        print(f"{out}: {len(el)} element frames, {len(itf)} interface frames")
        return 1
    for f in el:
        m = meshio.read(f)
        tri = m.get_cells_type("triangle")
        assert len(tri) == n_el, f"{f}: {len(tri)} triangles, summary says {n_el}"
        for k in ("displacement", "velocity"):
            a = m.point_data[k]
            assert a.shape == (3 * n_el, 3) and np.isfinite(a).all(), f"{f}: bad {k}"
        for k in ("stress", "strain"):
            a = m.cell_data[k][0]
            assert a.shape == (n_el, 3) and np.isfinite(a).all(), f"{f}: bad {k}"
    for f in itf:
        m = meshio.read(f)
        lines = m.get_cells_type("line")
        assert len(lines) == n_if, f"{f}: {len(lines)} lines, summary says {n_if}"
        assert np.isfinite(m.cell_data["normal_force"][0]).all(), f"{f}: bad normal_force"
    last = meshio.read(el[-1])
    umax = np.abs(last.point_data["displacement"]).max()
    print(f"meshio {meshio.__version__} read {len(el)} + {len(itf)} frames of {out}: "
          f"{n_el} triangles, {n_if} interfaces, max |u| {umax:.3e} m at the last frame")
    return 0


if __name__ == "__main__":
    sys.exit(main())
