"""A 0.2 m square plate with a central 20 mm hole, graded 10:1 in edge
length (0.8 mm at the hole to 8 mm from 8 mm away from it), as a gmsh MSH
4.1 file with physical lines left, right, bottom, top and hole: the graded
mesh of the static-relaxation test (verification/tests/reference/
relaxation.rs), committed as verification/data/graded-plate.msh.

    pip install gmsh==4.13.1
    python3 references/graded_plate.py verification/data/graded-plate.msh
"""
import sys
import gmsh

out = sys.argv[1]
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.add("graded-plate")
occ = gmsh.model.occ
plate = occ.addRectangle(0, 0, 0, 0.2, 0.2)
hole = occ.addDisk(0.1, 0.1, 0, 0.01, 0.01)
occ.cut([(2, plate)], [(2, hole)])
occ.synchronize()
lines = {"left": [], "right": [], "bottom": [], "top": [], "hole": []}
for dim, tag in gmsh.model.getEntities(1):
    x0, y0, _, x1, y1, _ = gmsh.model.getBoundingBox(dim, tag)
    if x1 - x0 < 1e-5 and x0 < 1e-5:
        lines["left"].append(tag)
    elif x1 - x0 < 1e-5:
        lines["right"].append(tag)
    elif y1 - y0 < 1e-5 and y0 < 1e-5:
        lines["bottom"].append(tag)
    elif y1 - y0 < 1e-5:
        lines["top"].append(tag)
    else:
        lines["hole"].append(tag)
for name, tags in lines.items():
    gmsh.model.addPhysicalGroup(1, tags, name=name)
gmsh.model.addPhysicalGroup(2, [t for _, t in gmsh.model.getEntities(2)], name="plate")
dist = gmsh.model.mesh.field.add("Distance")
gmsh.model.mesh.field.setNumbers(dist, "CurvesList", lines["hole"])
gmsh.model.mesh.field.setNumber(dist, "Sampling", 200)
th = gmsh.model.mesh.field.add("Threshold")
gmsh.model.mesh.field.setNumber(th, "InField", dist)
gmsh.model.mesh.field.setNumber(th, "SizeMin", 0.8e-3)
gmsh.model.mesh.field.setNumber(th, "SizeMax", 8e-3)
gmsh.model.mesh.field.setNumber(th, "DistMin", 0.0)
gmsh.model.mesh.field.setNumber(th, "DistMax", 0.008)
gmsh.model.mesh.field.setAsBackgroundMesh(th)
for k in ["MeshSizeExtendFromBoundary", "MeshSizeFromPoints", "MeshSizeFromCurvature"]:
    gmsh.option.setNumber("Mesh." + k, 0)
gmsh.option.setNumber("Mesh.Algorithm", 6)
gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
gmsh.model.mesh.generate(2)
types, tags, _ = gmsh.model.mesh.getElements(2)
print(sum(len(t) for t in tags), "triangles", file=sys.stderr)
gmsh.write(out)
gmsh.finalize()
