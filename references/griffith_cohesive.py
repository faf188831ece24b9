"""The Griffith plate's central crack with a linear-softening cohesive zone
ahead of each tip: the peak platen force of the continuum model that the
FDEM softening law discretises, for the crack lengths of the fracture
study, converged in the element size.

    pip install -r references/requirements-skfem.txt   # and gmsh==4.13.1
    python3 references/griffith_cohesive.py OUT.json

Why. Griffith's load (griffith_lefm.py) is the limit of a cohesive crack
as its characteristic length l_ch = E' G / f_t^2 goes to zero. At the
study's l_ch = a/10 and a/14 a cohesive crack runs below that limit by a
few percent, so the discretisation error of an FDEM run is its distance
from this model's load, not from Griffith's.

The plate, material and platens are griffith_lefm.py's (W = 0.05 m,
H = 0.1 m, t = 0.1 m, plane strain, E = 20 GPa, nu = 0.25; bottom held in
y, top held in y at delta, x free). The quarter X in [0, W/2], Y in
[0, H/2] with X = 0 held in x; the crack face 0 < X < a free. On the
ligament a < X < W/2 of Y = 0 the upper half is held to the lower one by
the cohesive law of the full opening w = 2 u_y,

    sigma(w) = f_t (1 - w / w_c)  for 0 <= w <= w_c,   0 beyond,
    w_c = 2 G / f_t,

and is rigid (w = 0) until the normal stress reaches f_t: the limit of the
FDEM law's end springs, whose elastic opening at strength (f_t / k per
unit area, k = 200 E / h for springs of 100 E t) is under 0.1% of w_c here.
Mode I only: the problem is symmetric about Y = 0, so shear carries no
load on the ligament.

The method is Petersson's fictitious crack with the zone's tip as the
control (Petersson, Crack growth and development of fracture zones in
plain concrete and similar materials, Lund TVBM-1006, 1981; Hillerborg,
Modeer & Petersson, Cem. Concr. Res. 6, 1976, 773). P1 triangles, the
ligament's nodes carrying lumped cohesive forces w_j sigma(2 u_j) with
w_j = t times half the adjacent ligament edges. For the zone's tip at the
ligament node k, nodes 0..k-1 (from the real tip at X = a) are open, node
k and beyond are held, and the tip's condition is that node k's reaction
is f_t w_k. The law is linear in the openings, so each k is one linear
system in the open openings and the platen displacement. The stiffness is
condensed once on to the ligament's nodes within WINDOW of the tip and the
platen (the rest of the ligament is held; the solution checks that the
zone stays inside the window). The peak force over k is the cohesive
crack's peak load P = 2 P_quarter. Nodes whose opening passes w_c carry
nothing (traction-free), found by iterating each k to a fixed set.

Checks, written with the results: (1) the levels halve the ligament's
edge h_lig (the grading and the far size with it) and the load's change
per halving is reported; (2) every held ligament node's stress stays
under f_t at the peak (the zone's tip is where the stress is highest);
(3) the same plate with f_t raised (l_ch smaller) approaches the LEFM
load of griffith-lefm.json, as a cohesive crack must when l_ch / a -> 0.
"""

import json
import os
import sys
import time

import numpy as np
import scipy.linalg
import scipy.sparse.linalg
from scipy.sparse import vstack as sp_vstack
from skfem import Basis, ElementTriP1, ElementVector, MeshTri, asm
from skfem.models.elasticity import linear_elasticity

from griffith_lefm import E_PRIME, GC, LAM, MU, H, T, W, graded_mesh, write_out

HERE = os.path.dirname(os.path.abspath(__file__))
LEFM = os.path.join(HERE, "..", "verification", "data", "griffith-lefm.json")

F_T = 1e6
A_VALUES = [0.0125, 0.0175]
# The part of the ligament, from the tip, that may open.
WINDOW = 6e-3
# Levels: (h_lig, grading g, h_far) of level 0, halved per level.
H_LIG0, GRADE0, H_FAR0 = 80e-6, 0.2, 4e-3
LEVELS = 4
# The high-strength check: f_t raised by these factors, l_ch and the
# zone divided by their squares, and so the window and the finest
# level's ligament edge with them.
STRENGTH_FACTORS = [2.0, 4.0]


def quarter_mesh(a, h_lig, grade, h_far, window=WINDOW):
    """gmsh mesh of the quarter [0, W/2] x [0, H/2] with nodes at (a, 0) and
    (a + window, 0), edge h_lig + grade d at distance d from the window's
    segment of the ligament; returns (points (2, n), triangles (3, m))."""
    corners = [(0, 0), (a, 0), (a + window, 0), (W / 2, 0), (W / 2, H / 2), (0, H / 2)]
    return graded_mesh(corners, 1, h_lig, grade, h_far, sampling=int(4 * window / h_lig))


def condensed(points, tri, a, window=WINDOW):
    """The quarter's stiffness condensed on to the window's ligament nodes'
    u_y and the platen's displacement U (all top u_y tied). Returns (S,
    x, w): S the (n + 1) x (n + 1) condensed stiffness (last row and column
    U), x the nodes' X from the tip, w their tributary areas (m^2)."""
    mesh = MeshTri(points, tri)
    basis = Basis(mesh, ElementVector(ElementTriP1()))
    K = (T * asm(linear_elasticity(LAM, MU), basis)).tocsr()
    px, py = mesh.p
    tol = 1e-12
    ux, uy = basis.nodal_dofs[0], basis.nodal_dofs[1]
    on_lig = (py < tol) & (px >= a - tol)
    beyond = np.flatnonzero(on_lig & (px > a + window + tol))
    window = np.flatnonzero(on_lig & (px <= a + window + tol))
    window = window[np.argsort(px[window])]
    top = np.flatnonzero(py > H / 2 - tol)
    left = np.flatnonzero(px < tol)
    held = np.concatenate([ux[left], uy[beyond]])
    b_lig = uy[window]
    b_top = uy[top]
    boundary = np.concatenate([b_lig, b_top])
    K = K.tocsc()
    interior = np.setdiff1d(np.arange(basis.N), np.concatenate([held, boundary]))
    # The condensed stiffness S = K_BB - K_BI K_II^-1 K_IB: the forces on
    # the boundary's dofs (the tied platen's summed) for unit boundary
    # displacements with the interior relaxed; a block of columns at a time.
    n = len(window)
    kbi = sp_vstack([K[b_lig][:, interior], scipy.sparse.csr_matrix(K[b_top][:, interior].sum(axis=0))]).tocsr()
    lu = scipy.sparse.linalg.splu(K[interior][:, interior].tocsc())
    s = np.zeros((n + 1, n + 1))
    for start in range(0, n + 1, 200):
        cols = range(start, min(n + 1, start + 200))
        kib = np.zeros((len(interior), len(cols)))
        kbb = np.zeros((n + 1, len(cols)))
        for j, c in enumerate(cols):
            dofs = b_lig[c : c + 1] if c < n else b_top
            col = np.asarray(K[:, dofs].sum(axis=1)).ravel()
            kib[:, j] = col[interior]
            kbb[:n, j] = col[b_lig]
            kbb[n, j] = col[b_top].sum()
        s[:, start : start + len(cols)] = kbb - kbi @ lu.solve(kib)
    s = 0.5 * (s + s.T)
    x = px[window] - a
    edges = np.diff(x)
    w = np.zeros(n)
    w[:-1] += 0.5 * edges
    w[1:] += 0.5 * edges
    return s, x, T * w, int(basis.N), int(tri.shape[1])


def peak(s, x, w, f_t, gc):
    """Sweep the zone's tip over the window's nodes; returns the peak
    (whole plate's) force and the state there."""
    wc = 2 * gc / f_t
    n = len(x)
    su = n  # the platen's index in s
    free = np.zeros(n, dtype=bool)  # open past w_c: traction-free
    best = None
    falling = 0
    for k in range(1, n - 1):
        for _ in range(50):
            o = np.flatnonzero(~free[:k])
            c = np.flatnonzero(free[:k])
            # Unknowns: u at the open nodes (cohesive and free), then U.
            idx = np.concatenate([o, c])
            m = len(idx)
            a_mat = np.zeros((m + 1, m + 1))
            rhs = np.zeros(m + 1)
            a_mat[:m, :m] = s[np.ix_(idx, idx)]
            a_mat[:m, m] = s[idx, su]
            # Cohesive forces on the upper half: -w f_t (1 - 2u / w_c).
            a_mat[np.arange(len(o)), np.arange(len(o))] -= 2 * w[o] * f_t / wc
            rhs[: len(o)] = -w[o] * f_t
            # The tip's condition: node k's reaction pulls down at f_t w_k.
            a_mat[m, :m] = s[k, idx]
            a_mat[m, m] = s[k, su]
            rhs[m] = -f_t * w[k]
            sol = scipy.linalg.solve(a_mat, rhs)
            u = np.zeros(n)
            u[idx] = sol[:m]
            big = (2 * u[:k] > wc) & ~free[:k]
            if not big.any():
                break
            free[:k] |= big
        else:
            raise RuntimeError(f"tip {k}: the traction-free set did not settle")
        U = sol[m]
        react = s[:, idx] @ sol[:m] + s[:, su] * U
        p = 2 * react[su]
        held = np.arange(k, n - 1)
        stress = -react[held] / w[held]
        state = {"k": k, "P": p, "zone": x[k], "U": U, "opening_tip": 2 * u[0],
                 "free_length": x[np.flatnonzero(free)].max() if free.any() else 0.0,
                 "max_held_stress_ratio": float(stress.max() / f_t), "min_opening": float(2 * u[:k].min())}
        if best is None or p > best["P"]:
            best = state
            falling = 0
        else:
            falling += 1
        # Past the peak: falling for a quarter as many tips again, by more
        # than a part in 1e3 (a long crack's load falls slowly past it).
        if falling > max(20, k // 4) and p < (1 - 1e-3) * best["P"]:
            return best, state
    raise RuntimeError(f"the load did not pass its peak inside the window (last tip at {x[k]:.3e} m)")


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: python3 griffith_cohesive.py OUT.json")
    with open(LEFM) as f:
        lefm = {r["a"]: r["P_c"] for r in json.load(f)["results"]}
    t_start = time.perf_counter()
    results = []
    for a in A_VALUES:
        rows = []
        for lev in range(LEVELS):
            sc = 0.5 ** lev
            t0 = time.perf_counter()
            points, tri = quarter_mesh(a, H_LIG0 * sc, GRADE0 * sc, H_FAR0 * sc)
            s, x, w, dofs, ntri = condensed(points, tri, a)
            best, last = peak(s, x, w, F_T, GC)
            if best["max_held_stress_ratio"] > 1 + 1e-6:
                raise RuntimeError(f"a = {a}, level {lev}: a held node is over f_t ({best['max_held_stress_ratio']})")
            if best["min_opening"] < 0:
                raise RuntimeError(f"a = {a}, level {lev}: an open node closes ({best['min_opening']})")
            row = {"level": lev, "h_lig": H_LIG0 * sc, "grade": GRADE0 * sc, "h_far": H_FAR0 * sc,
                   "triangles": ntri, "dofs": dofs, "ligament_nodes": len(x), "P_peak": best["P"],
                   "zone_at_peak": best["zone"], "tip_opening_at_peak": best["opening_tip"],
                   "free_length_at_peak": best["free_length"],
                   "max_held_stress_ratio": best["max_held_stress_ratio"],
                   "last_zone": last["zone"], "seconds": time.perf_counter() - t0}
            if lev == LEVELS - 1:
                row["strength_check"] = []
                for fac in STRENGTH_FACTORS:
                    f2 = fac * fac
                    pts, tr = quarter_mesh(a, H_LIG0 * sc / f2, GRADE0 * sc, H_FAR0 * sc, WINDOW / f2)
                    b, _ = peak(*condensed(pts, tr, a, WINDOW / f2)[:3], F_T * fac, GC)
                    lch = E_PRIME * GC / (F_T * fac) ** 2
                    row["strength_check"].append({"f_t": F_T * fac, "l_ch": lch, "P_peak": b["P"],
                                                  "ratio_to_lefm": b["P"] / lefm[a],
                                                  "zone_at_peak": b["zone"]})
            rows.append(row)
            change = "" if lev == 0 else f", change {row['P_peak'] / rows[-2]['P_peak'] - 1:+.2e}"
            print(f"a = {a} level {lev}: h_lig = {row['h_lig'] * 1e6:.1f} um, {ntri} P1 triangles, "
                  f"{len(x)} window nodes, P = {row['P_peak']:.3f} N{change} (LEFM ratio "
                  f"{row['P_peak'] / lefm[a]:.5f}), zone {row['zone_at_peak'] * 1e3:.3f} mm, "
                  f"tip opening / w_c {row['tip_opening_at_peak'] / (2 * GC / F_T):.3f}, "
                  f"{row['seconds']:.1f} s", flush=True)
        fine, prev = rows[-1], rows[-2]
        # Richardson on the three finest levels with the fitted order.
        p1, p2, p3 = (r["P_peak"] for r in rows[-3:])
        order = float(np.log2(abs((p1 - p2) / (p2 - p3))))
        extrap = p3 + (p3 - p2) / (2 ** order - 1)
        for c in fine["strength_check"]:
            print(f"  f_t = {c['f_t'] / 1e6:.0f} MPa (l_ch = {c['l_ch'] * 1e3:.4f} mm): P = {c['P_peak']:.3f} N, "
                  f"LEFM ratio {c['ratio_to_lefm']:.5f}")
        results.append({"a": a, "l_ch": E_PRIME * GC / F_T ** 2, "P_peak": fine["P_peak"],
                        "P_peak_change_finest": fine["P_peak"] / prev["P_peak"] - 1,
                        "order": order, "P_peak_extrapolated": extrap,
                        "P_lefm": lefm[a], "ratio_to_lefm": fine["P_peak"] / lefm[a], "levels": rows})
        print(f"a = {a}: P = {fine['P_peak']:.3f} N, fitted order {order:.2f}, extrapolated {extrap:.3f} N, "
              f"{fine['P_peak'] / lefm[a] - 1:+.4f} from LEFM", flush=True)
    write_out(sys.argv[1], {"f_t": F_T, "law": "linear softening, sigma = f_t (1 - w / w_c), w_c = 2 G / f_t; "
                            "rigid before", "method": "fictitious crack, zone tip as control, P1, lumped ligament "
                            "forces", "window": WINDOW}, results, time.perf_counter() - t_start)


if __name__ == "__main__":
    main()
