"""scikit-fem reference solutions of the elastic problems of
verification/data/problems.json.

    python skfem_ref.py MESH_DIR OUT_DIR

MESH_DIR holds the meshes exported by `cargo run -p fdem-verification --bin
export-mesh -- --all MESH_DIR`. For every problem this solves linear
elasticity (sigma = lambda' tr(eps) I + 2 mu eps, the in-plane Lame
constants of plane strain or plane stress, thickness t) with P1 on every
level's mesh (the same triangles as the FDEM model) and with P2 on the fine
mesh, and writes OUT_DIR/PROBLEM.scikit-fem.json: per level the P1 nodal
displacements (m) and element stresses (Pa), the P2 solution sampled at the
level's nodes and element centroids, and the assembly-and-solve wall times
(s). Linear systems are solved directly (scipy's SuperLU). Versions pinned
in requirements-skfem.txt.
"""

import sys
import time

import numpy as np
import scipy
import skfem
from skfem import (Basis, ElementTriDG, ElementTriP1, ElementTriP2, ElementVector, FacetBasis, LinearForm,
                   MeshTri, asm, condense, solve)
from skfem.models.elasticity import linear_elasticity

import fdem_problems as fp


def facets_of(mesh, pairs):
    """Facet indices of the node pairs (any order)."""
    lookup = {(int(a), int(b)): i for i, (a, b) in enumerate(mesh.facets.T)}
    return np.array([lookup[(min(a, b), max(a, b))] for a, b in pairs], dtype=np.int64)


def solve_problem(p, m, order):
    """Assemble and solve on mesh dict m with P1 or P2. Returns (basis, u,
    seconds)."""
    mat = p["material"]
    lam, mu = fp.plane_lame(mat)
    th = mat["thickness"]
    t0 = time.perf_counter()
    mesh = MeshTri(m["points"].T.copy(), m["triangles"].T.copy())
    elem = ElementVector(ElementTriP1() if order == 1 else ElementTriP2())
    basis = Basis(mesh, elem, intorder=2 * order)
    K = th * asm(linear_elasticity(lam, mu), basis)
    f = np.zeros(basis.N)
    held = []
    x = np.zeros(basis.N)
    groups, points = fp.conditions(p)
    for name, what, bits in groups:
        facets = facets_of(mesh, m["groups"][name])
        if what == "traction":
            fb = FacetBasis(mesh, elem, facets=facets, intorder=9)

            @LinearForm
            def load(v, w):
                tx, ty = fp.traction(p, w.x[0], w.x[1], w.n[0], w.n[1])
                return th * (tx * v.value[0] + ty * v.value[1])

            f += asm(load, fb)
        else:
            dofs = basis.get_dofs(facets=facets)
            for c, comp in enumerate(["u^1", "u^2"]):
                if bits & (1 << c):
                    held.append((dofs.all([comp]), c))
    for (px, py), bits in points:
        node = int(np.argmin(np.hypot(m["points"][:, 0] - px, m["points"][:, 1] - py)))
        dofs = basis.get_dofs(nodes=np.array([node]))
        for c, comp in enumerate(["u^1", "u^2"]):
            if bits & (1 << c):
                held.append((dofs.all([comp]), c))
    D = []
    for dofs, c in held:
        loc = basis.doflocs[:, dofs]
        x[dofs] = fp.exact(p, loc[0], loc[1])[0][c]
        D.append(dofs)
    D = np.unique(np.concatenate(D))
    u = solve(*condense(K, f, x=x, D=D))
    return basis, u, time.perf_counter() - t0


def stress_at_quadrature(p, basis, u):
    """Stress components (3, nelem, nqp) of the solution u."""
    lam, mu = fp.plane_lame(p["material"])
    uh = basis.interpolate(u)
    g = uh.grad
    exx, eyy, exy = g[0, 0], g[1, 1], 0.5 * (g[0, 1] + g[1, 0])
    tr = exx + eyy
    return np.array([lam * tr + 2 * mu * exx, lam * tr + 2 * mu * eyy, 2 * mu * exy])


def p1_fields(p, basis, u):
    nd = basis.nodal_dofs
    disp = np.stack([u[nd[0]], u[nd[1]]], axis=1)
    s = stress_at_quadrature(p, basis, u).mean(axis=2).T
    return disp, s


class FineSampler:
    """The fine P2 solution evaluated at arbitrary points: displacements
    directly, stresses through their exact projection onto discontinuous
    P1 (the stress of a P2 field is linear in each element)."""

    def __init__(self, p, basis, u):
        self.basis, self.u = basis, u
        dg = basis.with_element(ElementTriDG(ElementTriP1()))
        s = stress_at_quadrature(p, basis, u)
        self.dg = dg
        self.s = [dg.project(s[c]) for c in range(3)]

    def u_at(self, pts):
        return (self.basis.probes(pts.T) @ self.u).reshape(2, -1).T

    def stress_at(self, pts):
        P = self.dg.probes(pts.T)
        return np.stack([P @ sc for sc in self.s], axis=1)


def main():
    mesh_dir, out_dir = fp.main_args(sys.argv, "skfem_ref.py")
    for p in fp.load_problems():
        name = p["name"]
        fine_mesh = fp.load_mesh(mesh_dir, name, "fine")
        fbasis, fu, fsec = solve_problem(p, fine_mesh, 2)
        fine = FineSampler(p, fbasis, fu)
        scalars = {}
        for key, (pt, (what, c)) in fp.probe_points(p).items():
            q = np.array([pt])
            scalars[key] = float((fine.u_at(q) if what == "u" else fine.stress_at(q))[0, c])
        scalars.update(fp.crack_scalars(p, fine.u_at))
        # sigma_yy is linear in each P2 element: the rule of order 4 is exact.
        syy = float((stress_at_quadrature(p, fbasis, fu)[1] * fbasis.dx).sum())
        scalars.update(fp.flaw_scalars(p, fine.u_at, syy))
        levels = []
        for i in range(len(p["levels"])):
            m = fp.load_mesh(mesh_dir, name, i)
            basis, u, sec = solve_problem(p, m, 1)
            disp, s = p1_fields(p, basis, u)
            nodes, cent = fp.sample_points(m)
            levels.append({
                "h": m["h"],
                "fingerprint": m["fingerprint"],
                "dofs": int(basis.N),
                "seconds": sec,
                "u": fp.rows(disp),
                "stress": fp.rows(s),
                "fine_u": fp.rows(fine.u_at(nodes)),
                "fine_stress": fp.rows(fine.stress_at(cent)),
            })
            print(f"scikit-fem {name} level {i}: {len(m['triangles'])} P1 triangles, {basis.N} dofs, {sec:.3f} s")
        print(f"scikit-fem {name} fine: {len(fine_mesh['triangles'])} P2 triangles, {fbasis.N} dofs, {fsec:.3f} s, "
              f"{scalars}")
        out = fp.meta("scikit-fem", skfem.__version__, {"scipy": scipy.__version__, "problem": name})
        out["levels"] = levels
        out["fine"] = {"h": fine_mesh["h"], "element": "P2", "fingerprint": fine_mesh["fingerprint"],
                       "dofs": int(fbasis.N), "seconds": fsec, "scalars": scalars}
        fp.write_json(f"{out_dir}/{name}.scikit-fem.json", out)


if __name__ == "__main__":
    main()
