"""Linear elastic fracture mechanics of the Griffith plate between platens:
the energy release rate of its central crack and the critical platen force.

    pip install -r references/requirements-skfem.txt   # and gmsh==4.13.1
    python3 references/griffith_lefm.py OUT.json

The plate of griffith_plate.py: W = 0.05 m wide, H = 0.1 m high, thickness
t = 0.1 m, plane strain, E = 20 GPa, nu = 0.25, a traction-free central
crack of half-length a on y = H/2. Loaded as in the FDEM scene, by
frictionless rigid platens: bottom held in y, top held in y at delta, x
free on both, the sides free. The problem is symmetric about x = W/2 and
y = H/2, so this solves the quarter x in [W/2, W], y in [H/2, H] (local
X = x - W/2, Y = y - H/2): X = 0 held in x, the ligament a < X < W/2 of
Y = 0 held in y, the crack face X < a free, the top held in y at delta/2.
The quarter's reaction is P/2 and C = delta / P of the whole plate is the
quarter's (delta/2) / (P/2).

Both tips grow together: the crack area is A = 2 a t, and
G = P^2 / 2 dC/dA = P^2 / (4 t) dC/da, so that G = G_c at
P_c = sqrt(4 t G_c / (dC/da)). dC/da is a central difference of C over
a +- da. The meshes of a +- da are the mesh of a with its nodes moved by
da e_x times a smooth cut-off that is 1 within R1 of the tip and 0 beyond
R2 (the same triangles, so the difference is free of remeshing noise);
the difference is checked against da / 2, and against independent gmsh
meshes of a +- da. Quadratic triangles (P2), Frontal-Delaunay meshes graded
from the tip (edge h_tip + g r up to h_far at distance r); the levels halve
h_tip, g and h_far.

Independent checks of G on every level's mesh of a itself: the J-integral
in its domain form (a ring R1 < r < R2 other than the cut-off's) and the
displacement correlation of the crack face opening, u_y = K_I (kappa + 1)
/ (2 mu) sqrt(r / (2 pi)), kappa = 3 - 4 nu, extrapolated linearly in r to
the tip; G = K_I^2 (1 - nu^2) / E. The same quarter under a uniform
traction on the top instead of the platens (C = mean top displacement
over P), finest level only, separates the effect of the platens from that
of the finite height.

Compared with Tada's centre crack in an infinite strip under uniform
remote stress: sigma_c = sqrt(E' G_c / (pi a)) / F(alpha), F = (1 -
0.025 alpha^2 + 0.06 alpha^4) sqrt(sec(pi alpha / 2)), alpha = 2a/W,
E' = E / (1 - nu^2), P_c = sigma_c W t. Linear systems are solved directly
(scipy's SuperLU). Versions pinned in requirements-skfem.txt.
"""

import json
import sys
import time

import gmsh
import numpy as np
import scipy
import skfem
from skfem import Basis, ElementTriP2, ElementVector, FacetBasis, LinearForm, MeshTri, asm, condense, solve
from skfem.models.elasticity import linear_elasticity

import fdem_problems as fp

W, H, T = 0.05, 0.1, 0.1
E, NU = 20e9, 0.25
GC = 0.0586
A_VALUES = [0.0125, 0.0175]
DA = 1e-4
# Levels: (h_tip, grading g, h_far) of level 0, halved per level.
H_TIP0, GRADE0, H_FAR0 = 1e-6, 0.4, 4e-3
LEVELS = 4
MU = E / (2 * (1 + NU))
LAM = E * NU / ((1 + NU) * (1 - 2 * NU))
E_PRIME = E / (1 - NU ** 2)
KAPPA = 3 - 4 * NU


def quarter_mesh(a, h_tip, grade, h_far):
    """gmsh mesh of the quarter [0, W/2] x [0, H/2] with a node at the tip
    (a, 0); returns (points (2, n), triangles (3, m))."""
    return graded_mesh([(0, 0), (a, 0), (W / 2, 0), (W / 2, H / 2), (0, H / 2)], 1, h_tip, grade, h_far)


def graded_mesh(corners, near, h_near, grade, h_far, sampling=None):
    """Frontal-Delaunay gmsh mesh of the polygon `corners` with edge
    h_near + grade d at distance d from corner `near`, or (with `sampling`
    points) from the polygon's side from corner `near` to the next, up to
    h_far; returns generated_arrays()."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.NumThreads", 1)
    gmsh.model.add("quarter")
    geo = gmsh.model.geo
    pts = [geo.addPoint(x, y, 0) for x, y in corners]
    lines = [geo.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
    geo.addPlaneSurface([geo.addCurveLoop(lines)])
    geo.synchronize()
    dist = gmsh.model.mesh.field.add("Distance")
    if sampling is None:
        gmsh.model.mesh.field.setNumbers(dist, "PointsList", [pts[near]])
    else:
        gmsh.model.mesh.field.setNumbers(dist, "CurvesList", [lines[near]])
        gmsh.model.mesh.field.setNumber(dist, "Sampling", sampling)
    size = gmsh.model.mesh.field.add("MathEval")
    gmsh.model.mesh.field.setString(size, "F", f"Min({h_far!r}, {h_near!r} + {grade!r} * F{dist})")
    gmsh.model.mesh.field.setAsBackgroundMesh(size)
    for k in ["MeshSizeExtendFromBoundary", "MeshSizeFromPoints", "MeshSizeFromCurvature"]:
        gmsh.option.setNumber("Mesh." + k, 0)
    gmsh.option.setNumber("Mesh.Algorithm", 6)
    gmsh.model.mesh.generate(2)
    return generated_arrays()


def generated_arrays():
    """The triangles gmsh has generated as (points (2, n), triangles (3, m)),
    counter-clockwise, with unused nodes dropped; finalises gmsh."""
    tags, coords, _ = gmsh.model.mesh.getNodes()
    _, _, conn = gmsh.model.mesh.getElements(2)
    gmsh.finalize()
    index = np.zeros(int(tags.max()) + 1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(len(tags))
    tri = index[np.asarray(conn[0], dtype=np.int64)].reshape(-1, 3)
    p = coords.reshape(-1, 3)[:, :2]
    used = np.unique(tri)
    renum = np.full(len(p), -1, dtype=np.int64)
    renum[used] = np.arange(len(used))
    p, tri = p[used], renum[tri]
    d = p[tri]
    area = (d[:, 1, 0] - d[:, 0, 0]) * (d[:, 2, 1] - d[:, 0, 1]) - (d[:, 2, 0] - d[:, 0, 0]) * (d[:, 1, 1] - d[:, 0, 1])
    tri[area < 0] = tri[area < 0][:, [0, 2, 1]]
    return p.T.copy(), tri.T.copy()


def radii(a):
    """(R1, R2) of the cut-off and of the J ring: within the quarter and
    clear of X = 0 and of the right edge."""
    r2 = 0.6 * min(a, W / 2 - a)
    return 0.5 * r2, r2


def cutoff(r, r1, r2):
    """1 for r < r1, 0 for r > r2, a cosine between; and its derivative."""
    s = np.clip((r - r1) / (r2 - r1), 0.0, 1.0)
    inside = (r > r1) & (r < r2)
    return 0.5 * (1 + np.cos(np.pi * s)), np.where(inside, -0.5 * np.pi / (r2 - r1) * np.sin(np.pi * s), 0.0)


def morphed(points, a, da):
    """The nodes moved by da e_x near the tip (a, 0): the tip goes to a + da."""
    r1, r2 = radii(a)
    q, _ = cutoff(np.hypot(points[0] - a, points[1]), r1, r2)
    out = points.copy()
    out[0] += da * q
    return out


def solve_quarter(points, tri, tip, traction=False):
    """The quarter with its tip at (tip, 0), top held in y at 1 (or loaded
    by a uniform traction 1 Pa when `traction`). Returns (C, basis, u, P_q,
    dofs): C = top displacement / P (mean top displacement for the traction
    load), P_q the quarter's top force."""
    mesh = MeshTri(points, tri)
    elem = ElementVector(ElementTriP2())
    basis = Basis(mesh, elem, intorder=4)
    K = T * asm(linear_elasticity(LAM, MU), basis)
    tol = 1e-9
    left = mesh.facets_satisfying(lambda x: x[0] < tol, boundaries_only=True)
    top = mesh.facets_satisfying(lambda x: x[1] > H / 2 - tol, boundaries_only=True)
    lig = mesh.facets_satisfying(lambda x: (x[1] < tol) & (x[0] > tip), boundaries_only=True)
    x = np.zeros(basis.N)
    f = np.zeros(basis.N)
    top_y = basis.get_dofs(facets=top).all(["u^2"])
    held = [basis.get_dofs(facets=left).all(["u^1"]), basis.get_dofs(facets=lig).all(["u^2"])]
    if traction:
        fb = FacetBasis(mesh, elem, facets=top, intorder=4)
        f = asm(LinearForm(lambda v, w: T * v.value[1]), fb)
    else:
        x[top_y] = 1.0
        held.append(top_y)
    D = np.unique(np.concatenate(held))
    u = solve(*condense(K, f, x=x, D=D))
    if traction:
        p_q = T * (W / 2)
        # the work conjugate of a uniform traction: the mean displacement
        disp = (f @ u) / p_q
    else:
        p_q = float((K @ u)[top_y].sum())
        disp = 1.0
    return disp / p_q, basis, u, p_q, basis.N


def j_integral(basis, u, a):
    """J (J/m^2) at the tip (a, 0) by the domain integral over a ring of the
    quarter, doubled for the lower half of the ring."""
    r1, r2 = 0.3 * radii(a)[1], 0.9 * radii(a)[1]
    ip = basis.interpolate(u)
    g = ip.grad
    xq = basis.mapping.F(basis.X)
    dx, dy = xq[0] - a, xq[1]
    r = np.hypot(dx, dy)
    _, dq = cutoff(r, r1, r2)
    with np.errstate(invalid="ignore", divide="ignore"):
        qx = np.where(r > 0, dq * dx / r, 0.0)
        qy = np.where(r > 0, dq * dy / r, 0.0)
    exx, eyy, exy = g[0, 0], g[1, 1], 0.5 * (g[0, 1] + g[1, 0])
    tr = exx + eyy
    sxx, syy, sxy = LAM * tr + 2 * MU * exx, LAM * tr + 2 * MU * eyy, 2 * MU * exy
    wd = 0.5 * (sxx * exx + syy * eyy + 2 * sxy * exy)
    # (sigma_ij u_i,1 - W delta_1j) q,j
    integrand = (sxx * g[0, 0] + sxy * g[1, 0] - wd) * qx + (sxy * g[0, 0] + syy * g[1, 0]) * qy
    return 2.0 * float((integrand * basis.dx).sum())


def k_displacement(basis, u, a):
    """K_I (Pa m^0.5) from the crack face opening: K(r) = 2 mu / (kappa + 1)
    sqrt(2 pi / r) u_y at the face's dofs with r = a - X in [a/2000, a/20],
    fitted linearly in r and taken at r = 0."""
    face = basis.mesh.facets_satisfying(lambda x: (x[1] < 1e-9) & (x[0] < a), boundaries_only=True)
    dofs = basis.get_dofs(facets=face).all(["u^2"])
    loc = basis.doflocs[:, dofs]
    r = a - loc[0]
    on = (r > a / 2000) & (r < a / 20)
    k = 2 * MU / (KAPPA + 1) * np.sqrt(2 * np.pi / r[on]) * u[dofs[on]]
    _, k0 = np.polyfit(r[on], k, 1)
    return float(k0), int(on.sum())


def tada(a):
    alpha = 2 * a / W
    f = (1 - 0.025 * alpha ** 2 + 0.06 * alpha ** 4) * np.sqrt(1 / np.cos(np.pi * alpha / 2))
    sigma = np.sqrt(E_PRIME * GC / (np.pi * a)) / f
    return {"alpha": alpha, "F": f, "sigma_c": sigma, "P_c": sigma * W * T,
            "G_per_P2": (f / (W * T)) ** 2 * np.pi * a / E_PRIME}


def p_crit(dcda):
    return float(np.sqrt(4 * T * GC / dcda))


def derivative(points, tri, a, da, traction=False):
    c_plus = solve_quarter(morphed(points, a, da), tri, a + da, traction)[0]
    c_minus = solve_quarter(morphed(points, a, -da), tri, a - da, traction)[0]
    return (c_plus - c_minus) / (2 * da)


def study(a):
    rows = []
    for lev in range(LEVELS):
        s = 0.5 ** lev
        t0 = time.perf_counter()
        points, tri = quarter_mesh(a, H_TIP0 * s, GRADE0 * s, H_FAR0 * s)
        c, basis, u, p_q, ndofs = solve_quarter(points, tri, a)
        dcda = derivative(points, tri, a, DA)
        dcda_half = derivative(points, tri, a, DA / 2)
        # G at the quarter's load: the whole plate's force is 2 P_q
        g_per_p2 = dcda / (4 * T)
        j = j_integral(basis, u, a) / (2 * p_q) ** 2
        k0, nk = k_displacement(basis, u, a)
        g_dc = k0 ** 2 / E_PRIME / (2 * p_q) ** 2
        row = {"level": lev, "h_tip": H_TIP0 * s, "grade": GRADE0 * s, "h_far": H_FAR0 * s,
               "triangles": int(tri.shape[1]), "dofs": int(ndofs), "C": c, "dC_da": dcda,
               "dC_da_half_da": dcda_half, "G_per_P2": g_per_p2, "P_c": p_crit(dcda),
               "P_c_half_da": p_crit(dcda_half), "G_per_P2_J": j, "G_per_P2_K_disp": g_dc,
               "K_I_per_P_disp": k0 / (2 * p_q), "K_disp_dofs": nk, "K_I_per_P_J": float(np.sqrt(j * E_PRIME)),
               "seconds": time.perf_counter() - t0}
        rows.append(row)
        print(f"a = {a} level {lev}: {row['triangles']} P2 triangles, {ndofs} dofs, C = {c:.9e} m/N, "
              f"P_c = {row['P_c']:.4f} N (da/2: {row['P_c_half_da']:.4f}), G_J/G = {j / g_per_p2:.5f}, "
              f"G_Kdisp/G = {g_dc / g_per_p2:.5f}, {row['seconds']:.1f} s", flush=True)
    return rows, points, tri


def remesh_check(a, lev, da):
    """dC/da from independent gmsh meshes of a + da and a - da, against the
    morphed mesh of a at the same da (level lev)."""
    s = 0.5 ** lev
    args = (H_TIP0 * s, GRADE0 * s, H_FAR0 * s)
    cp = solve_quarter(*quarter_mesh(a + da, *args), a + da)[0]
    cm = solve_quarter(*quarter_mesh(a - da, *args), a - da)[0]
    points, tri = quarter_mesh(a, *args)
    return {"level": lev, "da": da, "dC_da_remeshed": (cp - cm) / (2 * da),
            "dC_da_morphed": derivative(points, tri, a, da)}


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: python3 griffith_lefm.py OUT.json")
    t_start = time.perf_counter()
    results = []
    for a in A_VALUES:
        rows, points, tri = study(a)
        fine, prev = rows[-1], rows[-2]
        ref = tada(a)
        traction = derivative(points, tri, a, DA, traction=True)
        rc = remesh_check(a, 1, 5e-4)
        res = {
            "a": a,
            "P_c": fine["P_c"],
            "P_c_change_finest": fine["P_c"] / prev["P_c"] - 1,
            "P_c_change_half_da": fine["P_c_half_da"] / fine["P_c"] - 1,
            "P_c_tada": ref["P_c"],
            "ratio_to_tada": fine["P_c"] / ref["P_c"],
            "G_per_P2": fine["G_per_P2"],
            "G_per_P2_tada": ref["G_per_P2"],
            "K_I_per_P_J": fine["K_I_per_P_J"],
            "K_I_per_P_disp": fine["K_I_per_P_disp"],
            "G_J_over_G": fine["G_per_P2_J"] / fine["G_per_P2"],
            "G_K_disp_over_G": fine["G_per_P2_K_disp"] / fine["G_per_P2"],
            "uniform_traction": {"dC_da": traction, "P_c": p_crit(traction),
                                 "ratio_to_tada": p_crit(traction) / ref["P_c"]},
            "remesh_check": rc,
            "tada": ref,
            "levels": rows,
        }
        results.append(res)
    print()
    print(f"{'a (m)':>8} {'P_c (N)':>10} {'change':>9} {'da/2':>9} {'Tada (N)':>10} {'ratio':>7} "
          f"{'G/P^2 (1/(N m))':>16} {'G_J/G':>8} {'G_K/G':>8} {'P_c trac':>9} {'remesh':>8}")
    for r in results:
        rc = r["remesh_check"]
        print(f"{r['a']:8.4f} {r['P_c']:10.3f} {r['P_c_change_finest']:9.1e} {r['P_c_change_half_da']:9.1e} "
              f"{r['P_c_tada']:10.3f} {r['ratio_to_tada']:7.4f} {r['G_per_P2']:16.6e} {r['G_J_over_G']:8.5f} "
              f"{r['G_K_disp_over_G']:8.5f} {r['uniform_traction']['P_c']:9.3f} "
              f"{rc['dC_da_remeshed'] / rc['dC_da_morphed']:8.5f}")
    write_out(sys.argv[1], {"G": "P^2 / (4 t) dC/da, both tips, crack area 2 a t", "element": "P2", "da": DA},
              results, time.perf_counter() - t_start)


def write_out(path, problem, results, seconds):
    """The results as JSON in `path`, with the versions, the plate and its
    load, the script's own `problem` keys, and the run time."""
    out = fp.meta("scikit-fem", skfem.__version__, {"scipy": scipy.__version__, "gmsh": gmsh.__version__})
    out.update({
        "problem": {"W": W, "H": H, "thickness": T, "E": E, "nu": NU, "plane": "strain", "G_c": GC,
                    "load": "frictionless platens: bottom u_y = 0, top u_y = delta, x free; sides free", **problem},
        "seconds": seconds,
        "results": results,
    })
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
