"""The elastic reference problems of verification/data/problems.json, shared
by skfem_ref.py and dolfinx_ref.py (numpy only, so that it runs both in the
scikit-fem virtual environment and with Debian's python3 for dolfinx).

SI units (m, Pa, N); stresses [xx, yy, xy], tension positive. The boundary
conditions by kind, the same as verification/src/reference/problem.rs:

* uniaxial: bottom held in y, the corner (0, 0) also in x, top loaded by
  the traction (0, -p).
* cantilever (Timoshenko and Goodier): left held at the exact displacement
  (both components), right loaded by the exact parabolic shear traction.
* kirsch (quarter plate with a hole): left held in x, bottom held in y
  (symmetry), right and top loaded by the exact Kirsch traction.
* griffith (square plate with an inclined central slit): top and bottom
  loaded by the remote tension, (0, 0) held in x and y, (W, 0) in y; the
  slit's inner nodes are duplicated in the exported mesh.
* flaw (the paper's single-flaw specimen with its flaw cut as an open slot
  of width `aperture`, whose faces form the free group flaw0): the scene's
  frictionless platens, bottom held in y at 0, top held in y at -d
  (`displacement`), x free on both, the corner (0, 0) also held in x. The
  "exact" field is the uniform uniaxial one without the flaw (it sets the
  held displacements); the fine scalars are the platen force and the
  slot's closure at its centre (flaw_scalars).

Held components take the exact displacement, tractions are the exact
sigma n; so every problem converges to its exact solution.

Mesh files (written by `cargo run -p fdem-verification --bin export-mesh
-- --all DIR`) are DIR/PROBLEM.LEVEL.json and DIR/PROBLEM.fine.json.
"""

import json
import os
import platform
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
PROBLEMS = os.path.join(HERE, "..", "verification", "data", "problems.json")


def load_problems():
    with open(PROBLEMS) as f:
        return json.load(f)["problems"]


def load_mesh(mesh_dir, name, level):
    path = os.path.join(mesh_dir, f"{name}.{level}.json")
    with open(path) as f:
        m = json.load(f)
    m["points"] = np.array(m["points"], dtype=float)
    m["triangles"] = np.array(m["triangles"], dtype=np.int64)
    m["groups"] = {k: np.array(v, dtype=np.int64).reshape(-1, 2) for k, v in m["groups"].items()}
    return m


def plane_lame(mat):
    """In-plane Lame constants (lambda', mu): plane stress uses
    2 lambda mu / (lambda + 2 mu)."""
    e, nu = mat["youngs_modulus"], mat["poisson_ratio"]
    mu = e / (2 * (1 + nu))
    lam = e * nu / ((1 + nu) * (1 - 2 * nu))
    if mat["plane"] == "stress":
        lam = 2 * lam * mu / (lam + 2 * mu)
    return lam, mu


def conditions(p):
    """(groups, points): groups is a list of (name, 'held', bits) or
    (name, 'traction', None); points a list of ((x, y), bits); bit 0 is x,
    bit 1 is y."""
    k = p["kind"]
    if k == "uniaxial":
        return [("bottom", "held", 0b10), ("top", "traction", None)], [((0.0, 0.0), 0b01)]
    if k == "cantilever":
        return [("left", "held", 0b11), ("right", "traction", None)], []
    if k == "griffith":
        return [("bottom", "traction", None), ("top", "traction", None)], \
            [((0.0, 0.0), 0b11), ((p["side"], 0.0), 0b10)]
    if k == "flaw":
        return [("bottom", "held", 0b10), ("top", "held", 0b10)], [((0.0, 0.0), 0b01)]
    if k == "kirsch":
        return [
            ("left", "held", 0b01),
            ("bottom", "held", 0b10),
            ("right", "traction", None),
            ("top", "traction", None),
        ], []
    raise ValueError(f"unknown problem kind {k}")


def exact(p, x, y, xp=np):
    """Exact displacement (ux, uy) and stress (sxx, syy, sxy) at x, y:
    numpy arrays, or with xp a namespace of cos, sin, hypot, arctan2 on
    other types (UFL expressions in dolfinx_ref.py)."""
    mat = p["material"]
    e, nu = mat["youngs_modulus"], mat["poisson_ratio"]
    zero = 0.0 * x
    k = p["kind"]
    if k == "uniaxial":
        pr = p["pressure"]
        if mat["plane"] == "stress":
            ep, nup = e, nu
        else:
            ep, nup = e / (1 - nu * nu), nu / (1 - nu)
        return (nup * pr / ep * x, -pr / ep * y), (zero, zero - pr, zero)
    if k == "griffith":
        # The uncracked far field: it sets the loads and the supports.
        S = p["stress"]
        if mat["plane"] == "stress":
            ep, nup = e, nu
        else:
            ep, nup = e / (1 - nu * nu), nu / (1 - nu)
        return (-nup * S / ep * x, S / ep * y), (zero, zero + S, zero)
    if k == "flaw":
        # The uniform field without the flaw: it sets the held platens.
        if mat["plane"] == "stress":
            ep, nup = e, nu
        else:
            ep, nup = e / (1 - nu * nu), nu / (1 - nu)
        eyy = -p["displacement"] / p["height"]
        return (-nup * eyy * x, eyy * y), (zero, zero + ep * eyy, zero)
    if k == "cantilever":
        L, D, P = p["length"], p["depth"], p["load"]
        inertia = mat["thickness"] * D**3 / 12
        yy = y - D / 2
        c = P / (6 * e * inertia)
        ux = c * yy * ((6 * L - 3 * x) * x + (2 + nu) * (yy * yy - D * D / 4))
        uy = -c * (3 * nu * yy * yy * (L - x) + (4 + 5 * nu) * D * D * x / 4 + (3 * L - x) * x * x)
        s = (P * (L - x) * yy / inertia, zero, -P / (2 * inertia) * (D * D / 4 - yy * yy))
        return (ux, uy), s
    if k == "kirsch":
        a, S = p["radius"], p["stress"]
        mu = e / (2 * (1 + nu))
        kappa = 3 - 4 * nu if mat["plane"] == "strain" else (3 - nu) / (1 + nu)
        cos, sin = xp.cos, xp.sin
        r = xp.hypot(x, y)
        t = xp.arctan2(y, x)
        q2, q4 = (a / r) ** 2, (a / r) ** 4
        sxx = S * (1 - q2 * (1.5 * cos(2 * t) + cos(4 * t)) + 1.5 * q4 * cos(4 * t))
        syy = S * (-q2 * (0.5 * cos(2 * t) - cos(4 * t)) - 1.5 * q4 * cos(4 * t))
        sxy = S * (-q2 * (0.5 * sin(2 * t) + sin(4 * t)) + 1.5 * q4 * sin(4 * t))
        c = S * a / (8 * mu)
        ar, ar3 = a / r, (a / r) ** 3
        ux = c * (r / a * (kappa + 1) * cos(t) + 2 * ar * ((1 + kappa) * cos(t) + cos(3 * t))
                  - 2 * ar3 * cos(3 * t))
        uy = c * (r / a * (kappa - 3) * sin(t) + 2 * ar * ((1 - kappa) * sin(t) + sin(3 * t))
                  - 2 * ar3 * sin(3 * t))
        return (ux, uy), (sxx, syy, sxy)
    raise ValueError(f"unknown problem kind {k}")


def traction(p, x, y, nx, ny, xp=np):
    """Exact traction sigma n at (x, y) for the outward normal (nx, ny)."""
    _, (sxx, syy, sxy) = exact(p, x, y, xp)
    return sxx * nx + sxy * ny, sxy * nx + syy * ny


def probe_points(p):
    """The problem's probes: name -> ((x, y), (field, component)), where
    the fine P2 solution is sampled for the analytical checks."""
    return {k: (tuple(v["at"]), (v["field"], v["component"])) for k, v in p.get("probes", {}).items()}


def crack_scalars(p, u_at):
    """For griffith: the crack-face jumps of a solution u_at(points (n, 2))
    -> (n, 2), sampled 1e-4 a either side of the slit: the opening at the
    centre, and K_I, K_II at tip 1 (centre + a t) by displacement
    correlation, K = E' / 8 sqrt(2 pi / r) [u](r), fitted linearly in r over
    r = 0.2 a .. 0.6 a and extrapolated to r = 0 (plane strain E' = E / (1
    - nu^2)). The window leaves out the two fine elements (h = 0.1 a) next
    to the tip, where P2 cannot follow the sqrt(r) profile: with r from
    0.05 a the fit gives K_I 4% and K_II 9% low on the fine mesh, from 0.2 a
    1.3% high and 0.6% low."""
    if p["kind"] != "griffith":
        return {}
    mat = p["material"]
    e, nu = mat["youngs_modulus"], mat["poisson_ratio"]
    ep = e / (1 - nu * nu) if mat["plane"] == "strain" else e
    W, a = p["side"], p["half_length"]
    ang = np.radians(90.0 - p["inclination"])
    t = np.array([np.cos(ang), np.sin(ang)])
    n = np.array([-np.sin(ang), np.cos(ang)])
    c = np.array([W / 2, W / 2])
    eps = 1e-4 * a

    def jump(q):
        q = np.atleast_2d(q)
        d = u_at(q + eps * n) - u_at(q - eps * n)
        return d @ n, d @ t

    out = {"opening_centre": float(jump(c)[0][0])}
    r = np.linspace(0.2, 0.6, 11) * a
    dn, dt = jump(c + np.outer(a - r, t))
    k1 = ep / 8 * np.sqrt(2 * np.pi / r) * dn
    k2 = ep / 8 * np.sqrt(2 * np.pi / r) * dt
    out["K_I"] = float(np.polyfit(r, k1, 1)[1])
    out["K_II"] = float(np.polyfit(r, k2, 1)[1])
    return out


def flaw_scalars(p, u_at, syy_integral):
    """For flaw: the platen force, N (y force of the top platen on the
    body, compression negative), and the slot's closure at its centre, m.

    The platen force is t / H times the integral of sigma_yy over the body:
    the virtual work of the solution's stress on w = (0, y / H), which is in
    the finite-element space, is 1 on the top and 0 on the bottom, so it
    sums the nodal reactions of the top exactly (syy_integral is that
    integral, m^2 Pa, computed by the script). The closure is the relative
    displacement of the two long faces along the slot's normal n (the flaw
    direction turned counter-clockwise), sampled 1e-4 of the aperture
    inside the material at the centre: u_n(lower face) - u_n(upper face),
    positive when the slot closes."""
    if p["kind"] != "flaw":
        return {}
    th, H = p["material"]["thickness"], p["height"]
    ang = np.radians(p["angle"])
    n = np.array([-np.sin(ang), np.cos(ang)])
    c = np.array(p["center"])
    off = 0.5 * p["aperture"] * (1 + 1e-4)
    up, lo = u_at(np.atleast_2d(c + off * n)), u_at(np.atleast_2d(c - off * n))
    return {"platen_force": float(th / H * syy_integral), "closure_centre": float((lo - up)[0] @ n)}


def sample_points(mesh):
    """Where the fine solution is sampled on a coarse mesh: each node, moved
    1e-6 of the way to the centroid of the first triangle that has it (so
    that a node on a crack face samples its own side), and each centroid."""
    pts, tri = mesh["points"], mesh["triangles"]
    cent = pts[tri].mean(axis=1)
    owner = np.full(len(pts), -1, dtype=np.int64)
    for e in range(len(tri) - 1, -1, -1):
        owner[tri[e]] = e
    nodes = pts + 1e-6 * (cent[owner] - pts)
    return nodes, cent


def fingerprint(mesh):
    return mesh["fingerprint"]


def meta(library, version, extra):
    out = {
        "library": library,
        "version": version,
        "python": platform.python_version(),
        "numpy": np.__version__,
    }
    out.update(extra)
    return out


def write_json(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(data, f, separators=(",", ":"))
        f.write("\n")
    os.replace(tmp, path)


def rows(a):
    """An (n, k) array as a list of lists of floats (exact round trip)."""
    return [[float(v) for v in r] for r in np.asarray(a)]


def main_args(argv, script):
    if len(argv) != 3:
        sys.exit(f"usage: {script} MESH_DIR OUT_DIR   (MESH_DIR from export-mesh --all)")
    os.makedirs(argv[2], exist_ok=True)
    return argv[1], argv[2]
