"""The LEFM critical load of the Griffith plate computed on the fracture
study's own meshes: how much of an FDEM run's distance from Griffith's
load the mesh's elastic discretisation can account for.

    pip install -r references/requirements-skfem.txt   # and gmsh==4.13.1
    python3 references/griffith_mesh_lefm.py OUT.json

Why. On the fracture study's meshes (griffith_plate.py A H_LIG 0.004 OUT
straight: edge h_lig in a band of +-8 h_lig about the crack's line, growing
to 4 mm over 25 mm beyond it) the band narrows as h_lig is refined while
the size far from the line stays, so the levels are not nested. If the
coarse far field made the finer levels' elastic solutions stiffer, the
critical load computed on those meshes would stop falling with h_lig.

What. For each crack half-length a of the study and each level h_lig of
it (0.8, 0.4, 0.2 mm, and the 0.1 mm level of its short-window run,
reports/fracture-griffith-window/), the study's mesh is generated again
by griffith_plate.py (the same gmsh version makes the same mesh) and its
upper half (the triangles above the crack's line) solved by scikit-fem
with P1 and with P2 triangles: the plate of griffith_lefm.py (W = 0.05 m,
H = 0.1 m, t = 0.1 m, plane strain, E = 20 GPa, nu = 0.25, G_c = 0.0586
J/m^2), the top held in y at a platen displacement, x held at the top
left corner only (frictionless platens), the ligament |x - W/2| > a of
the crack's line held in y (symmetry), the crack face free. G at each tip
is the J-integral in its domain form over a ring 0.18 to 0.54 min(a, W/2 -
a) about the tip (griffith_lefm.py's ring and cut-off), doubled for the
lower half; the critical load is P sqrt(G_c / G), with G the mean of the
two tips (they differ by under 0.3%). Compared with Tada's width-corrected
load (griffith_lefm.py).
"""

import json
import os
import subprocess
import sys
import tempfile
import time

import gmsh
import numpy as np
import scipy
import skfem
from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, MeshTri, asm, condense, solve
from skfem.models.elasticity import linear_elasticity

import fdem_problems as fp

W, H, T = 0.05, 0.1, 0.1
E, NU, GC = 20e9, 0.25, 0.0586
H_FAR = 0.004
A_VALUES = [0.0125, 0.0175]
LEVELS = [0.0008, 0.0004, 0.0002, 0.0001]
MU = E / (2 * (1 + NU))
LAM = E * NU / ((1 + NU) * (1 - 2 * NU))
E_PRIME = E / (1 - NU ** 2)
HERE = os.path.dirname(os.path.abspath(__file__))


def study_mesh(a, h, path):
    """The fracture study's mesh of a and h (griffith_plate.py, straight)."""
    subprocess.run([sys.executable, os.path.join(HERE, "griffith_plate.py"), str(a), str(h), str(H_FAR), path,
                    "straight"], check=True, capture_output=True)


def read_mesh(path):
    """Node coordinates (2, n) and triangles (3, m) of a gmsh file."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(path)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = {t: i for i, t in enumerate(tags)}
    points = coords.reshape(-1, 3)[:, :2].T
    _, _, nodes = gmsh.model.mesh.getElements(2)
    tri = np.array([index[n] for n in nodes[0]]).reshape(-1, 3).T
    gmsh.finalize()
    return points, tri


def cutoff_slope(r, r1, r2):
    """d/dr of griffith_lefm.py's cut-off (1 inside r1, 0 beyond r2)."""
    s = np.clip((r - r1) / (r2 - r1), 0.0, 1.0)
    inside = (r > r1) & (r < r2)
    return np.where(inside, -0.5 * np.pi / (r2 - r1) * np.sin(np.pi * s), 0.0)


def tada(a):
    alpha = 2 * a / W
    f = (1 - 0.025 * alpha ** 2 + 0.06 * alpha ** 4) * np.sqrt(1 / np.cos(np.pi * alpha / 2))
    return float(np.sqrt(E_PRIME * GC / (np.pi * a)) / f * W * T)


def critical_load(points, tri, a, order):
    """(triangles of the upper half, P_c, G at the right and left tips for
    a unit platen displacement)."""
    above = tri[:, points[1][tri].mean(axis=0) > H / 2]
    used = np.unique(above)
    renumber = -np.ones(points.shape[1], dtype=int)
    renumber[used] = np.arange(len(used))
    mesh = MeshTri(points[:, used], renumber[above])
    basis = Basis(mesh, ElementVector(ElementTriP2() if order == 2 else ElementTriP1()), intorder=4)
    K = T * asm(linear_elasticity(LAM, MU), basis)
    tol = 1e-9
    top = mesh.facets_satisfying(lambda x: x[1] > H - tol, boundaries_only=True)
    lig = mesh.facets_satisfying(lambda x: (x[1] < H / 2 + tol) & (np.abs(x[0] - W / 2) > a), boundaries_only=True)
    top_y = basis.get_dofs(facets=top).all(["u^2"])
    lig_y = basis.get_dofs(facets=lig).all(["u^2"])
    corner = basis.get_dofs(nodes=mesh.nodes_satisfying(lambda x: (x[0] < tol) & (x[1] > H - tol))).all(["u^1"])
    x = np.zeros(basis.N)
    x[top_y] = 1.0
    held = np.unique(np.concatenate([top_y, lig_y, corner]))
    u = solve(*condense(K, np.zeros(basis.N), x=x, D=held))
    p = float((K @ u)[top_y].sum())
    g = basis.interpolate(u).grad
    xq = basis.mapping.F(basis.X)
    exx, eyy, exy = g[0, 0], g[1, 1], 0.5 * (g[0, 1] + g[1, 0])
    tr = exx + eyy
    sxx, syy, sxy = LAM * tr + 2 * MU * exx, LAM * tr + 2 * MU * eyy, 2 * MU * exy
    wd = 0.5 * (sxx * exx + syy * eyy + 2 * sxy * exy)
    r2 = 0.6 * min(a, W / 2 - a)
    r1, r2 = 0.3 * r2, 0.9 * r2
    g_tips = []
    for tip, s in [(W / 2 + a, 1.0), (W / 2 - a, -1.0)]:
        # The tip's own frame: X = s (x - tip) runs ahead of the crack.
        dx, dy = s * (xq[0] - tip), xq[1] - H / 2
        r = np.hypot(dx, dy)
        dq = cutoff_slope(r, r1, r2)
        with np.errstate(invalid="ignore", divide="ignore"):
            qx, qy = np.where(r > 0, dq * dx / r, 0.0), np.where(r > 0, dq * dy / r, 0.0)
        ux_X, uy_X = g[0, 0], s * g[1, 0]
        integrand = (sxx * ux_X + s * sxy * uy_X - wd) * qx + (s * sxy * ux_X + syy * uy_X) * qy
        g_tips.append(2.0 * float((integrand * basis.dx).sum()))
    return mesh.t.shape[1], p * float(np.sqrt(GC / np.mean(g_tips))), g_tips


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: griffith_mesh_lefm.py OUT.json")
    start = time.time()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for a in A_VALUES:
            p_tada = tada(a)
            for h in LEVELS:
                path = os.path.join(tmp, f"griffith-a{a * 1e3:.1f}-h{h * 1e3:.2f}.msh")
                study_mesh(a, h, path)
                points, tri = read_mesh(path)
                row = {"a": a, "h": h, "triangles": int(tri.shape[1]), "P_tada": p_tada}
                for order in (1, 2):
                    n, p_c, g_tips = critical_load(points, tri, a, order)
                    row[f"P{order}"] = {"P_c": p_c, "error": p_c / p_tada - 1, "G_tips": g_tips}
                row["upper_triangles"] = n
                results.append(row)
                print(f"a = {a * 1e3:.1f} mm, h = {h * 1e3:.1f} mm ({tri.shape[1]} triangles): P1 "
                      f"{row['P1']['P_c']:.2f} N ({100 * row['P1']['error']:+.2f}%), P2 {row['P2']['P_c']:.2f} N "
                      f"({100 * row['P2']['error']:+.2f}%) against Tada's {p_tada:.2f} N", flush=True)
    out = fp.meta("scikit-fem", skfem.__version__, {"scipy": scipy.__version__, "gmsh": gmsh.__version__})
    out.update({
        "problem": {"W": W, "H": H, "thickness": T, "E": E, "nu": NU, "plane": "strain", "G_c": GC, "h_far": H_FAR,
                    "meshes": "griffith_plate.py A H_LIG 0.004 OUT straight, the upper half",
                    "load": "frictionless platens: top u_y = delta, x held at the top left corner; ligament "
                            "u_y = 0 (symmetry)"},
        "seconds": time.time() - start,
        "results": results,
    })
    with open(sys.argv[1], "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
