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

from gmsh_plate import mesh_and_write, name_curves

out = sys.argv[1]
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.add("graded-plate")
occ = gmsh.model.occ
plate = occ.addRectangle(0, 0, 0, 0.2, 0.2)
hole = occ.addDisk(0.1, 0.1, 0, 0.01, 0.01)
occ.cut([(2, plate)], [(2, hole)])
occ.synchronize()
lines = name_curves(0.2, 0.2, "hole")
dist = gmsh.model.mesh.field.add("Distance")
gmsh.model.mesh.field.setNumbers(dist, "CurvesList", lines["hole"])
gmsh.model.mesh.field.setNumber(dist, "Sampling", 200)
th = gmsh.model.mesh.field.add("Threshold")
gmsh.model.mesh.field.setNumber(th, "InField", dist)
gmsh.model.mesh.field.setNumber(th, "SizeMin", 0.8e-3)
gmsh.model.mesh.field.setNumber(th, "SizeMax", 8e-3)
gmsh.model.mesh.field.setNumber(th, "DistMin", 0.0)
gmsh.model.mesh.field.setNumber(th, "DistMax", 0.008)
mesh_and_write(th, out)
