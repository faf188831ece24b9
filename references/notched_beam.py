"""The half-notched beam of Gregoire, Rojas-Solano & Pijaudier-Cabot (2013,
Int. J. Numer. Anal. Meth. Geomech. 37:1434), size D = 50 mm: 175 x 50 mm,
supports 125 mm apart, a central notch of depth D/2 from the bottom edge.

The notch is a slit (physical line flaw0, pre-broken) from (L/2, 0) to
(L/2, D/2); the ligament above it, up to the top edge, is meshed on (in
no physical group: bonded), so that a mode I crack can run straight
along element edges. The middle of each support, (25, 0) and (150, 0) mm,
is a node of the mesh (the beam rests on it). Element edge h_lig in a band of +-8 h_lig about the
ligament, h_far away from it. Physical lines: support_left and
support_right (bottom, S_HALF either side of x = 25 and 150 mm), load
(top, S_HALF either side of mid-span); the rest of the boundary is in no
group (traction-free).

    pip install gmsh==4.13.1
    python3 references/notched_beam.py H_LIG H_FAR OUT.msh
    python3 references/notched_beam.py 0.001 0.0025 beam.msh
"""
import sys

import gmsh

from gmsh_plate import mesh_and_write

L, D, SPAN, S_HALF = 0.175, 0.05, 0.125, 0.0025
if len(sys.argv) != 4:
    sys.exit("usage: notched_beam.py H_LIG H_FAR OUT.msh")
h_lig, h_far, out = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
if not 0 < h_lig <= h_far <= D / 4:
    sys.exit(f"notched_beam.py: need 0 < H_LIG <= H_FAR <= {D / 4}, not {h_lig} and {h_far}")
xc, x_left, x_right = L / 2, (L - SPAN) / 2, (L + SPAN) / 2
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.add("notched-beam")
occ = gmsh.model.occ
beam = occ.addRectangle(0, 0, 0, L, D)
mouth, tip, top = occ.addPoint(xc, 0, 0), occ.addPoint(xc, D / 2, 0), occ.addPoint(xc, D, 0)
curves = [(1, occ.addLine(mouth, tip)), (1, occ.addLine(tip, top))]
# Points that cut the supports and the loading strip out of the edges, and
# the supports' middles, where the beam rests (on a node of the mesh).
cuts = [(0, occ.addPoint(x, y, 0)) for x, y in [
    (x_left - S_HALF, 0), (x_left, 0), (x_left + S_HALF, 0),
    (x_right - S_HALF, 0), (x_right, 0), (x_right + S_HALF, 0),
    (xc - S_HALF, D), (xc + S_HALF, D)]]
occ.fragment([(2, beam)], curves + cuts)
occ.synchronize()
tol = 1e-6
groups = {"support_left": [], "support_right": [], "load": [], "flaw0": []}
for dim, tag in gmsh.model.getEntities(1):
    x0, y0, _, x1, y1, _ = gmsh.model.getBoundingBox(dim, tag)
    xm = (x0 + x1) / 2
    if y1 - y0 < tol and abs(y0) < tol and abs(xm - x_left) < S_HALF:
        groups["support_left"].append(tag)
    elif y1 - y0 < tol and abs(y0) < tol and abs(xm - x_right) < S_HALF:
        groups["support_right"].append(tag)
    elif y1 - y0 < tol and abs(y0 - D) < tol and abs(xm - xc) < S_HALF:
        groups["load"].append(tag)
    elif x1 - x0 < tol and abs(x0 - xc) < tol and y1 < D / 2 + tol:
        groups["flaw0"].append(tag)
for name, tags in groups.items():
    if not tags:
        sys.exit(f"notched_beam.py: no curve for {name}")
    gmsh.model.addPhysicalGroup(1, tags, name=name)
gmsh.model.addPhysicalGroup(2, [t for _, t in gmsh.model.getEntities(2)], name="beam")
box = gmsh.model.mesh.field.add("Box")
gmsh.model.mesh.field.setNumber(box, "VIn", h_lig)
gmsh.model.mesh.field.setNumber(box, "VOut", h_far)
gmsh.model.mesh.field.setNumber(box, "XMin", xc - 8 * h_lig)
gmsh.model.mesh.field.setNumber(box, "XMax", xc + 8 * h_lig)
gmsh.model.mesh.field.setNumber(box, "YMin", 0)
gmsh.model.mesh.field.setNumber(box, "YMax", D)
gmsh.model.mesh.field.setNumber(box, "Thickness", D / 2)
mesh_and_write(box, out)
