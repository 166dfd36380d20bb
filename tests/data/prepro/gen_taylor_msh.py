#!/usr/bin/env python3
"""Writes tests/data/prepro/taylor22.msh: the manual's Taylor bar (radius 3.91 mm, height
23.46 mm, axis z, SI units) as a structured HEX8 mesh (Gmsh MSH 2.2 ASCII): the cross-
section is an N x N square grid mapped onto the disk by the elliptical grid mapping
x = R u sqrt(1 - v^2/2), y = R v sqrt(1 - u^2/2), and NZ layers along z.  Physical Volume
"bar" and Physical Surface "fix_z" (the impact face z = 0, frictionless rigid wall).
Run once; the output is committed."""
import math
R, H, N, NZ = 0.00391, 0.02346, 9, 27
def nid(i, j, k): return (k * N + j) * N + i + 1
nodes = []
for k in range(NZ):
    for j in range(N):
        for i in range(N):
            u = -1 + 2.0 * i / (N - 1); v = -1 + 2.0 * j / (N - 1)
            nodes.append((nid(i, j, k), R * u * math.sqrt(1 - v * v / 2), R * v * math.sqrt(1 - u * u / 2), H * k / (NZ - 1)))
elems = []
for k in range(NZ - 1):
    for j in range(N - 1):
        for i in range(N - 1):
            n = [nid(i, j, k), nid(i + 1, j, k), nid(i + 1, j + 1, k), nid(i, j + 1, k),
                 nid(i, j, k + 1), nid(i + 1, j, k + 1), nid(i + 1, j + 1, k + 1), nid(i, j + 1, k + 1)]
            elems.append("5 2 1 1 " + " ".join(map(str, n)))
for j in range(N - 1):
    for i in range(N - 1):
        elems.append("3 2 2 2 %d %d %d %d" % (nid(i, j, 0), nid(i, j + 1, 0), nid(i + 1, j + 1, 0), nid(i + 1, j, 0)))
out = ["$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$PhysicalNames", "2", '2 2 "fix_z"', '3 1 "bar"',
       "$EndPhysicalNames", "$Nodes", str(len(nodes))]
out += ["%d %.10g %.10g %.10g" % p for p in nodes]
out += ["$EndNodes", "$Elements", str(len(elems))] + ["%d %s" % (e + 1, s) for e, s in enumerate(elems)] + ["$EndElements"]
open(__file__.replace("gen_taylor_msh.py", "taylor22.msh"), "w").write("\n".join(out) + "\n")
