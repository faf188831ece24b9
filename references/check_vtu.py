"""Read an fdem output folder back with meshio and VTK and check it is complete.

Usage: python check_vtu.py OUT_DIR

Checks that every frame listed in elements.pvd and interfaces.pvd reads,
that the frames are zlib-compressed or raw as summary.json's
`scene.output.compress` says, that the element frames hold as many
triangles as summary.json says, with point data `displacement` (and
`velocity` exactly when summary.json's `scene.output.velocity` says so)
and cell data `stress`, `strain`, `von_mises`, `principal_max`,
`principal_min`, and that every value is finite. The derived stresses must
be those of `stress` (to 1e-12 of the largest stress): the in-plane
principal stresses, and von Mises with sigma_zz = nu (sxx + syy) in plane
strain (nu = lambda' / (2 (lambda' + mu)) from summary.json's
`params.elastic.lame`), zero in plane stress. Each frame is also read with
VTK's own XML reader (the one ParaView uses), which must report no error,
name the components of `stress` and `strain` xx, yy, xy, and give the
same cells and the same arrays, value for value, as meshio. Exits non-zero
with a message otherwise.
"""

import json
import re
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


TENSORS = ("stress", "strain")
COMPONENTS = ["xx", "yy", "xy"]


def compressor(f: Path) -> str | None:
    """The compressor named in frame f's VTKFile element, if any."""
    head = f.read_bytes()[:4096]
    m = re.search(rb"<VTKFile[^>]*>", head)
    assert m, f"{f}: no VTKFile element"
    c = re.search(rb' compressor="([^"]*)"', m.group(0))
    return c.group(1).decode() if c else None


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
            if k in TENSORS:
                arr = data.GetArray(k)
                got = [arr.GetComponentName(i) for i in range(arr.GetNumberOfComponents())]
                assert got == COMPONENTS, f"{f}: VTK names the components of {k} {got}"
            a = vtk_to_numpy(data.GetArray(k))
            b = ours[k] if data is grid.GetPointData() else np.concatenate(ours[k])
            assert np.array_equal(a.reshape(b.shape), b), f"{f}: VTK and meshio read {k} differently"


def frames(pvd: Path) -> list[Path]:
    root = ET.parse(pvd).getroot()
    return [pvd.parent / d.attrib["file"] for d in root.iter("DataSet")]


def check_derived(f: Path, m, plane: str, lame) -> None:
    """The derived stress fields of element frame f (read by meshio as m)
    are those of its stress."""
    s = m.cell_data["stress"][0]
    sxx, syy, sxy = s[:, 0], s[:, 1], s[:, 2]
    tol = 1e-12 * max(np.abs(s).max(), 1.0)
    mean, radius = 0.5 * (sxx + syy), np.hypot(0.5 * (sxx - syy), sxy)
    lam, mu = lame
    szz = lam / (2 * (lam + mu)) * (sxx + syy) if plane == "Strain" else np.zeros_like(sxx)
    vm = np.sqrt(0.5 * ((sxx - syy) ** 2 + (syy - szz) ** 2 + (szz - sxx) ** 2) + 3 * sxy**2)
    p1, p2 = m.cell_data["principal_max"][0], m.cell_data["principal_min"][0]
    assert (p1 >= p2).all(), f"{f}: principal_max < principal_min"
    for k, want in (("principal_max", mean + radius), ("principal_min", mean - radius), ("von_mises", vm)):
        got = m.cell_data[k][0]
        err = np.abs(got - want).max() if len(got) else 0.0
        assert err <= tol, f"{f}: {k} differs from that of stress by {err:.3e} Pa"


def main() -> int:
    out = Path(sys.argv[1])
    summary = json.loads((out / "summary.json").read_text())
    n_el, n_if = summary["elements"], summary["interfaces"]
    compress = summary["scene"]["output"]["compress"]
    velocity = summary["scene"]["output"]["velocity"]
    plane = summary["scene"]["material"]["plane"]
    lame = summary["params"]["elastic"]["lame"]
    el = frames(out / "elements.pvd")
    itf = frames(out / "interfaces.pvd")
    if not el or len(el) != len(itf):
        print(f"{out}: {len(el)} element frames, {len(itf)} interface frames")
        return 1
    want = "vtkZLibDataCompressor" if compress else None
    for f in el + itf:
        assert compressor(f) == want, f"{f}: compressor {compressor(f)}, summary.json's output.compress is {compress}"
    for f in el:
        m = meshio.read(f)
        vtk_read(f, m)
        tri = m.get_cells_type("triangle")
        assert len(tri) == n_el, f"{f}: {len(tri)} triangles, summary says {n_el}"
        assert ("velocity" in m.point_data) == velocity, f"{f}: velocity written is not {velocity}, as summary.json says"
        for k in ("displacement", "velocity") if velocity else ("displacement",):
            a = m.point_data[k]
            assert a.shape == (3 * n_el, 3) and np.isfinite(a).all(), f"{f}: bad {k}"
        for k in TENSORS:
            a = m.cell_data[k][0]
            assert a.shape == (n_el, 3) and np.isfinite(a).all(), f"{f}: bad {k}"
        for k in ("von_mises", "principal_max", "principal_min"):
            a = m.cell_data[k][0]
            assert a.shape == (n_el,) and np.isfinite(a).all(), f"{f}: bad {k}"
        check_derived(f, m, plane, lame)
    for f in itf:
        m = meshio.read(f)
        vtk_read(f, m)
        lines = m.get_cells_type("line")
        assert len(lines) == n_if, f"{f}: {len(lines)} lines, summary says {n_if}"
        assert np.isfinite(m.cell_data["normal_force"][0]).all(), f"{f}: bad normal_force"
    last = meshio.read(el[-1])
    umax = np.abs(last.point_data["displacement"]).max()
    vmax = last.cell_data["von_mises"][0].max()
    form = "zlib-compressed" if compress else "raw"
    print(f"meshio {meshio.__version__} and VTK {vtk.vtkVersion.GetVTKVersion()} read {len(el)} + {len(itf)} {form} frames of {out}: "
          f"{n_el} triangles, {n_if} interfaces, max |u| {umax:.3e} m, max von Mises {vmax:.3e} Pa at the last frame")
    return 0


if __name__ == "__main__":
    sys.exit(main())
