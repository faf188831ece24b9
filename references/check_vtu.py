"""Read an fdem output folder back with meshio and VTK and check it is complete.

Usage: python check_vtu.py OUT_DIR

Checks that every frame listed in elements.pvd and interfaces.pvd reads,
that the element frames hold as many triangles as summary.json says, with
point data `displacement`, `velocity` and cell data `stress`, `strain`, and
that every value is finite. Each frame is also read with VTK's own XML
reader (the one ParaView uses), which must report no error and give the
same cells and the same arrays, value for value, as meshio. Exits non-zero
with a message otherwise.
"""

import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


class Errors:
    """Collects what a VTK reader reports as errors or warnings."""

    def __init__(self, reader):
        self.seen = []
        for event in ("ErrorEvent", "WarningEvent"):
            reader.AddObserver(event, self.note)
        # The XML parser reports through the reader's own output window.
        vtk.vtkObject.GlobalWarningDisplayOff()

    def note(self, obj, event):
        self.seen.append(event)


def vtk_read(f: Path, meshio_mesh) -> None:
    """Read frame f with VTK and compare it with meshio's reading."""
    reader = vtk.vtkXMLUnstructuredGridReader()
    errors = Errors(reader)
    reader.SetFileName(str(f))
    reader.Update()
    grid = reader.GetOutput()
    assert not errors.seen and reader.GetErrorCode() == 0, f"{f}: VTK reports {errors.seen}"
    n_cells = sum(len(c.data) for c in meshio_mesh.cells)
    assert grid.GetNumberOfCells() == n_cells, f"{f}: VTK reads {grid.GetNumberOfCells()} cells, meshio {n_cells}"
    points = vtk_to_numpy(grid.GetPoints().GetData())
    assert np.array_equal(points, meshio_mesh.points), f"{f}: VTK and meshio read different points"
    for data, ours in ((grid.GetPointData(), meshio_mesh.point_data), (grid.GetCellData(), meshio_mesh.cell_data)):
        names = [data.GetArrayName(i) for i in range(data.GetNumberOfArrays())]
        assert sorted(names) == sorted(ours), f"{f}: VTK reads arrays {names}, meshio {list(ours)}"
        for k in names:
            a = vtk_to_numpy(data.GetArray(k))
            b = ours[k] if data is grid.GetPointData() else np.concatenate(ours[k])
            assert np.array_equal(a.reshape(b.shape), b), f"{f}: VTK and meshio read {k} differently"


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
        vtk_read(f, m)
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
        vtk_read(f, m)
        lines = m.get_cells_type("line")
        assert len(lines) == n_if, f"{f}: {len(lines)} lines, summary says {n_if}"
        assert np.isfinite(m.cell_data["normal_force"][0]).all(), f"{f}: bad normal_force"
    last = meshio.read(el[-1])
    umax = np.abs(last.point_data["displacement"]).max()
    print(f"meshio {meshio.__version__} and VTK {vtk.vtkVersion.GetVTKVersion()} read {len(el)} + {len(itf)} frames of {out}: "
          f"{n_el} triangles, {n_if} interfaces, max |u| {umax:.3e} m at the last frame")
    return 0


if __name__ == "__main__":
    sys.exit(main())
