#!/usr/bin/env python3
"""Writes tests/data/prepro/wavebar22.msh: the manual's wave bar [0,5]x[0,0.02]x[0,0.02]
as 250 HEX8 elements on 251 x 2 x 2 nodes (Gmsh MSH 2.2 ASCII), node ids numbered with
the x index slowest like the built-in `box` shape, a Physical Volume "bar" and a Physical
Surface "fix_xyz" (one quad) at x = 5.  Run once; the output is committed."""
NX, NY, NZ, L, W = 251, 2, 2, 5.0, 0.02
def nid(ix, iy, iz): return (ix * NY + iy) * NZ + iz + 1
out = ["$MeshFormat", "2.2 0 8", "$EndMeshFormat",
       "$PhysicalNames", "2", '2 2 "fix_xyz"', '3 1 "bar"', "$EndPhysicalNames",
       "$Nodes", str(NX * NY * NZ)]
for ix in range(NX):
    for iy in range(NY):
        for iz in range(NZ):
            out.append("%d %.17g %.17g %.17g" % (nid(ix, iy, iz), L * ix / (NX - 1), W * iy, W * iz))
out.append("$EndNodes")
elems = []
for ix in range(NX - 1):
    n = [nid(ix, 0, 0), nid(ix + 1, 0, 0), nid(ix + 1, 1, 0), nid(ix, 1, 0),
         nid(ix, 0, 1), nid(ix + 1, 0, 1), nid(ix + 1, 1, 1), nid(ix, 1, 1)]
    elems.append("5 2 1 1 " + " ".join(map(str, n)))
elems.append("3 2 2 2 %d %d %d %d" % (nid(NX - 1, 0, 0), nid(NX - 1, 1, 0), nid(NX - 1, 1, 1), nid(NX - 1, 0, 1)))
out += ["$Elements", str(len(elems))] + ["%d %s" % (k + 1, e) for k, e in enumerate(elems)] + ["$EndElements"]
open(__file__.replace("gen_wavebar_msh.py", "wavebar22.msh"), "w").write("\n".join(out) + "\n")
