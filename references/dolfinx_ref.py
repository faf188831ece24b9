"""FEniCSx (dolfinx) reference solutions of the elastic problems of
verification/data/problems.json.

    /usr/bin/python3 dolfinx_ref.py MESH_DIR OUT_DIR

dolfinx comes from Debian's python3-dolfinx (0.5) and runs with the system
python3. The same problems, boundary conditions and meshes as skfem_ref.py
(see fdem_problems.py): P1 on every level's mesh (the FDEM triangles), P2 on
the fine mesh, linear systems solved directly by PETSc (LU). dolfinx numbers
nodes and cells its own way, so every field is read back by point
evaluation in a known cell: nodal values at the nodes themselves, element
stresses at the centroids, the fine solution at the same nudged points as
skfem_ref.py. Writes OUT_DIR/PROBLEM.dolfinx.json in the same format.
"""

import logging
import sys
import time

import numpy as np
import dolfinx
import dolfinx.fem.petsc
import petsc4py
import petsc4py.PETSc
import ufl
from dolfinx import fem, geometry
from dolfinx import mesh as dmesh
from mpi4py import MPI

import fdem_problems as fp

# FFCx logs every JIT compilation at INFO.
logging.disable(logging.INFO)


class UflMath:
    """The functions fdem_problems.exact needs, on UFL expressions."""

    cos = staticmethod(ufl.cos)
    sin = staticmethod(ufl.sin)
    arctan2 = staticmethod(ufl.atan_2)

    @staticmethod
    def hypot(a, b):
        return ufl.sqrt(a * a + b * b)


def build_mesh(m):
    cell = ufl.Cell("triangle")
    domain = ufl.Mesh(ufl.VectorElement("Lagrange", cell, 1))
    x = np.ascontiguousarray(m["points"])
    return dmesh.create_mesh(MPI.COMM_WORLD, m["triangles"], x, domain)


def group_facets(msh, m, name):
    """Boundary facets of dolfinx's mesh whose two vertices are nodes of the
    exported group (matched by their exact coordinates)."""
    keys = {(float(px), float(py)) for px, py in m["points"][np.unique(m["groups"][name].ravel())]}
    return dmesh.locate_entities_boundary(
        msh, 1, lambda x: np.array([(float(a), float(b)) in keys for a, b in zip(x[0], x[1])], dtype=bool))


def cells_at(msh, pts):
    """A cell of dolfinx's mesh that contains each point (n, 2): among the
    bounding-box candidates, the one whose smallest barycentric coordinate
    is largest. (dolfinx 0.5's compute_colliding_cells misses points 1e-8 m
    inside a cell of these centimetre meshes, so it is not used.)"""
    p3 = np.zeros((len(pts), 3))
    p3[:, :2] = pts
    tree = geometry.BoundingBoxTree(msh, msh.topology.dim)
    cand = geometry.compute_collisions(tree, p3)
    x = msh.geometry.x
    dofmap = msh.geometry.dofmap
    cells = np.empty(len(pts), dtype=np.int32)
    for i in range(len(pts)):
        best, best_c = -np.inf, -1
        for c in cand.links(i):
            v = x[dofmap.links(c)[:3], :2]
            T = np.array([v[1] - v[0], v[2] - v[0]]).T
            l12 = np.linalg.solve(T, pts[i] - v[0])
            lam = min(1.0 - l12.sum(), l12[0], l12[1])
            if lam > best:
                best, best_c = lam, c
        if best_c < 0 or best < -1e-9:
            raise RuntimeError(f"point {pts[i]} lies in no cell (best barycentric {best})")
        cells[i] = best_c
    return p3, cells


def solve_problem(p, m, order):
    mat = p["material"]
    lam, mu = fp.plane_lame(mat)
    th = mat["thickness"]
    t0 = time.perf_counter()
    msh = build_mesh(m)
    V = fem.VectorFunctionSpace(msh, ("Lagrange", order))
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)

    def sigma(w):
        eps = ufl.sym(ufl.grad(w))
        return lam * ufl.tr(eps) * ufl.Identity(2) + 2 * mu * eps

    a = th * ufl.inner(sigma(u), ufl.grad(v)) * ufl.dx
    X = ufl.SpatialCoordinate(msh)
    n = ufl.FacetNormal(msh)
    groups, points = fp.conditions(p)
    tags, values, bcs = [], [], []
    load = None
    for k, (name, what, bits) in enumerate(groups):
        facets = group_facets(msh, m, name)
        if what == "traction":
            tags.append(facets)
            values.append(np.full(len(facets), k + 1, dtype=np.int32))
        else:
            for c in range(2):
                if bits & (1 << c):
                    bcs.append(component_bc(p, msh, V, c, facets=facets))
    for (px, py), bits in points:
        for c in range(2):
            if bits & (1 << c):
                bcs.append(component_bc(p, msh, V, c, point=(px, py)))
    if tags:
        order_ = np.argsort(np.concatenate(tags))
        ft = dmesh.meshtags(msh, 1, np.concatenate(tags)[order_], np.concatenate(values)[order_])
        ds = ufl.Measure("ds", domain=msh, subdomain_data=ft, metadata={"quadrature_degree": 9})
        for k, (name, what, bits) in enumerate(groups):
            if what == "traction":
                tx, ty = fp.traction(p, X[0], X[1], n[0], n[1], UflMath)
                term = th * ufl.inner(ufl.as_vector([tx, ty]), v) * ds(k + 1)
                load = term if load is None else load + term
    if load is None:
        # No traction (flaw: held platens only): a zero right-hand side.
        load = ufl.inner(fem.Constant(msh, petsc4py.PETSc.ScalarType((0.0, 0.0))), v) * ufl.dx
    problem = fem.petsc.LinearProblem(a, load, bcs=bcs,
                                      petsc_options={"ksp_type": "preonly", "pc_type": "lu"})
    # The wall time counted is assembly and solve: form compilation (FFCx
    # JIT, cached across runs) and mesh building are left out.
    t1 = time.perf_counter()
    uh = problem.solve()
    sec = time.perf_counter() - t1
    print(f"  (dolfinx setup, mesh and form compilation: {t1 - t0:.3f} s)")
    s = sigma(uh)
    S = fem.VectorFunctionSpace(msh, ("DG", order - 1), dim=3)
    sh = fem.Function(S)
    sh.interpolate(fem.Expression(ufl.as_vector([s[0, 0], s[1, 1], s[0, 1]]), S.element.interpolation_points()))
    # The integral of sigma_yy over the body (for the platen force of flaw).
    syy = msh.comm.allreduce(fem.assemble_scalar(fem.form(s[1, 1] * ufl.dx)), op=MPI.SUM)
    return msh, V, uh, sh, sec, syy


def component_bc(p, msh, V, c, facets=None, point=None):
    Vc, _ = V.sub(c).collapse()
    g = fem.Function(Vc)
    g.interpolate(lambda x: fp.exact(p, x[0], x[1])[0][c] + 0.0 * x[0])
    if facets is not None:
        dofs = fem.locate_dofs_topological((V.sub(c), Vc), 1, facets)
    else:
        px, py = point
        tol = 1e-12 * (1 + abs(px) + abs(py))
        dofs = fem.locate_dofs_geometrical(
            (V.sub(c), Vc), lambda x: (np.abs(x[0] - px) < tol) & (np.abs(x[1] - py) < tol))
    return fem.dirichletbc(g, dofs, V.sub(c))


def evaluate(msh, f, pts, cells=None):
    """Values of f at the points (n, 2), in the given cells or in cells found."""
    p3, found = cells_at(msh, pts)
    return np.asarray(f.eval(p3, found if cells is None else cells)).reshape(len(pts), -1)


def main():
    mesh_dir, out_dir = fp.main_args(sys.argv, "dolfinx_ref.py")
    for p in fp.load_problems():
        name = p["name"]
        fm = fp.load_mesh(mesh_dir, name, "fine")
        fmsh, fV, fu, fs, fsec, fsyy = solve_problem(p, fm, 2)
        fdofs = fV.dofmap.index_map.size_global * fV.dofmap.index_map_bs
        scalars = {}
        for key, (pt, (what, c)) in fp.probe_points(p).items():
            q = np.array([pt])
            scalars[key] = float(evaluate(fmsh, fu if what == "u" else fs, q)[0, c])
        scalars.update(fp.crack_scalars(p, lambda q: evaluate(fmsh, fu, q)))
        scalars.update(fp.flaw_scalars(p, lambda q: evaluate(fmsh, fu, q), fsyy))
        levels = []
        for i in range(len(p["levels"])):
            m = fp.load_mesh(mesh_dir, name, i)
            msh, V, uh, sh, sec, _ = solve_problem(p, m, 1)
            pts, tri = m["points"], m["triangles"]
            cent = pts[tri].mean(axis=1)
            _, cell_of_tri = cells_at(msh, cent)
            owner = np.full(len(pts), -1, dtype=np.int64)
            for e in range(len(tri) - 1, -1, -1):
                owner[tri[e]] = e
            p3 = np.zeros((len(pts), 3))
            p3[:, :2] = pts
            disp = uh.eval(p3, cell_of_tri[owner]).reshape(len(pts), 2)
            stress = sh.eval(np.hstack([cent, np.zeros((len(cent), 1))]), cell_of_tri).reshape(len(tri), 3)
            nodes, _ = fp.sample_points(m)
            dofs = V.dofmap.index_map.size_global * V.dofmap.index_map_bs
            levels.append({
                "h": m["h"],
                "fingerprint": m["fingerprint"],
                "dofs": int(dofs),
                "seconds": sec,
                "u": fp.rows(disp),
                "stress": fp.rows(stress),
                "fine_u": fp.rows(evaluate(fmsh, fu, nodes)),
                "fine_stress": fp.rows(evaluate(fmsh, fs, cent)),
            })
            print(f"dolfinx {name} level {i}: {len(tri)} P1 triangles, {dofs} dofs, {sec:.3f} s")
        print(f"dolfinx {name} fine: {len(fm['triangles'])} P2 triangles, {fdofs} dofs, {fsec:.3f} s, {scalars}")
        out = fp.meta("dolfinx", dolfinx.__version__,
                      {"ufl": ufl.__version__, "petsc4py": petsc4py.__version__, "problem": name})
        out["levels"] = levels
        out["fine"] = {"h": fm["h"], "element": "P2", "fingerprint": fm["fingerprint"],
                       "dofs": int(fdofs), "seconds": fsec, "scalars": scalars}
        fp.write_json(f"{out_dir}/{name}.dolfinx.json", out)


if __name__ == "__main__":
    main()
