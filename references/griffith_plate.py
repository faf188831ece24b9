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

from gmsh_plate import mesh_and_write, name_curves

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
name_curves(W, H, "flaw0")
box = gmsh.model.mesh.field.add("Box")
gmsh.model.mesh.field.setNumber(box, "VIn", h_lig)
gmsh.model.mesh.field.setNumber(box, "VOut", h_far)
gmsh.model.mesh.field.setNumber(box, "XMin", 0)
gmsh.model.mesh.field.setNumber(box, "XMax", W)
gmsh.model.mesh.field.setNumber(box, "YMin", H / 2 - 8 * h_lig)
gmsh.model.mesh.field.setNumber(box, "YMax", H / 2 + 8 * h_lig)
gmsh.model.mesh.field.setNumber(box, "Thickness", 0.25 * H)
mesh_and_write(box, out)
