"""A 50 mm x 100 mm plate with a central horizontal slit of length 2a
(physical line flaw0, pre-broken), meshed finely (edge h_lig) in a band
of +-8 h_lig about the crack's line y = H/2, where mode I growth runs, and
coarser (h_far) away from it; physical lines left, right, bottom, top.
For mode I crack growth under the softening law against Griffith.

    pip install gmsh==4.13.1
    python3 references/griffith_plate.py A H_LIG H_FAR OUT.msh
    python3 references/griffith_plate.py 0.0125 0.0004 0.004 plate.msh
"""
import sys
import gmsh

W, H, a, h_lig, h_far, out = 0.05, 0.1, float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.add("griffith")
occ = gmsh.model.occ
plate = occ.addRectangle(0, 0, 0, W, H)
p0 = occ.addPoint(W / 2 - a, H / 2, 0)
p1 = occ.addPoint(W / 2 + a, H / 2, 0)
crack = occ.addLine(p0, p1)
occ.fragment([(2, plate)], [(1, crack)])
occ.synchronize()
lines = {"left": [], "right": [], "bottom": [], "top": [], "flaw0": []}
for dim, tag in gmsh.model.getEntities(1):
    x0, y0, _, x1, y1, _ = gmsh.model.getBoundingBox(dim, tag)
    if abs(y0 - H / 2) < 1e-6 and abs(y1 - H / 2) < 1e-6:
        lines["flaw0"].append(tag)
    elif x1 - x0 < 1e-5 and x0 < 1e-5:
        lines["left"].append(tag)
    elif x1 - x0 < 1e-5:
        lines["right"].append(tag)
    elif y1 - y0 < 1e-5 and y0 < 1e-5:
        lines["bottom"].append(tag)
    else:
        lines["top"].append(tag)
for name, tags in lines.items():
    gmsh.model.addPhysicalGroup(1, tags, name=name)
gmsh.model.addPhysicalGroup(2, [t for _, t in gmsh.model.getEntities(2)], name="plate")
# Distance to the whole crack line y = H/2 (the slit and its ligaments).
q0 = gmsh.model.occ.addPoint(0, H / 2, 0)
q1 = gmsh.model.occ.addPoint(W, H / 2, 0)
gmsh.model.occ.synchronize()
box = gmsh.model.mesh.field.add("Box")
gmsh.model.mesh.field.setNumber(box, "VIn", h_lig)
gmsh.model.mesh.field.setNumber(box, "VOut", h_far)
gmsh.model.mesh.field.setNumber(box, "XMin", 0)
gmsh.model.mesh.field.setNumber(box, "XMax", W)
gmsh.model.mesh.field.setNumber(box, "YMin", H / 2 - 8 * h_lig)
gmsh.model.mesh.field.setNumber(box, "YMax", H / 2 + 8 * h_lig)
gmsh.model.mesh.field.setNumber(box, "Thickness", 0.25 * H)
gmsh.model.mesh.field.setAsBackgroundMesh(box)
for k in ["MeshSizeExtendFromBoundary", "MeshSizeFromPoints", "MeshSizeFromCurvature"]:
    gmsh.option.setNumber("Mesh." + k, 0)
gmsh.option.setNumber("Mesh.Algorithm", 6)
gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
gmsh.model.mesh.generate(2)
types, tags, _ = gmsh.model.mesh.getElements(2)
print(sum(len(t) for t in tags), "triangles", file=sys.stderr)
gmsh.write(out)
gmsh.finalize()
