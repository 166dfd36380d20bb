#!/usr/bin/env python3
"""Writes the small test meshes of tests/test_prepro.c (run once; the outputs are
committed).  The block [0,2]x[0,1]x[0,1] as 2 HEX8 or 12 TET4, in Patran neutral and
Gmsh 2.2 / 4.1 form, with the same boundary conditions:
  x = 0 face fixed in x, y, z; x = 2 face: prescribed ux = 0.1; node (2,1,1): fz = -1000.
"""
import itertools

P = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1, 2)]  # 12 nodes
def nid(x, y, z): return P.index((x, y, z)) + 1
HEX = [[nid(i, 0, 0), nid(i + 1, 0, 0), nid(i + 1, 1, 0), nid(i, 1, 0),
        nid(i, 0, 1), nid(i + 1, 0, 1), nid(i + 1, 1, 1), nid(i, 1, 1)] for i in (0, 1)]

def det(a, b, c, d):
    u = [b[k] - a[k] for k in range(3)]; v = [c[k] - a[k] for k in range(3)]
    w = [d[k] - a[k] for k in range(3)]
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0]))

TET = []
for i in (0, 1):  # Kuhn split: conforming between the two cubes
    for perm in itertools.permutations(range(3)):
        p = [i, 0, 0]; path = [tuple(p)]
        for a in perm:
            p[a] += 1; path.append(tuple(p))
        t = [nid(*q) for q in path]
        if det(*[P[n - 1] for n in t]) < 0: t[1], t[2] = t[2], t[1]
        TET.append(t)

FIX = [nid(0, y, z) for z in (0, 1) for y in (0, 1)]
DISP = [nid(2, y, z) for z in (0, 1) for y in (0, 1)]
FORCE = nid(2, 1, 1)

def e16(v): return "%16.9E" % v

def patran(elems, shape, name, idbase=100):
    L = []
    hdr = lambda it, i, iv, kc, *n: L.append("%2d%8d%8d%8d" % (it, i, iv, kc) + "".join("%8d" % k for k in (list(n) + [0] * 5)[:5]))
    hdr(25, 0, 0, 1); L.append("NMAP-C test block " + name)
    hdr(26, 0, 0, 1, len(P), len(elems), 1, 0, 0); L.append("13-Dec-25   10:00:00        3.0")
    for k, p in enumerate(P):
        hdr(1, idbase + k + 1, 0, 2); L.append("".join(e16(c) for c in p))
        L.append("1G       6       0       0  000000")
    hdr(3, 1, 1, 2); L.append(e16(1.0) * 5); L.append(e16(0.3) * 5)   # a packet to skip
    for k, e in enumerate(elems):
        hdr(2, k + 1, shape, 1 + (len(e) + 9) // 10)
        L.append("%8d%8d%8d%8d" % (len(e), 0, 1, 0) + e16(0) * 3)
        L.append("".join("%8d" % (idbase + n) for n in e))
    for n in FIX:
        hdr(8, idbase + n, 1, 2); L.append("%8d%s" % (0, "111000"))
        L.append(e16(0) * 3)
    for n in DISP:
        hdr(8, idbase + n, 1, 2); L.append("%8d%s" % (0, "100000")); L.append(e16(0.1))
    hdr(7, idbase + FORCE, 1, 2); L.append("%8d%s" % (0, "001000")); L.append(e16(-1000.0))
    hdr(99, 0, 0, 1)
    return "\n".join(L) + "\n"

def faces_on(elems, pred):
    """Boundary faces (node lists) whose nodes all satisfy pred (triangles for tets)."""
    out = []
    for e in elems:
        for f in (itertools.combinations(e, 3) if len(e) == 4 else
                  [(e[0], e[1], e[5], e[4]), (e[1], e[2], e[6], e[5]), (e[2], e[3], e[7], e[6]),
                   (e[3], e[0], e[4], e[7]), (e[0], e[3], e[2], e[1]), (e[4], e[5], e[6], e[7])]):
            if all(pred(P[n - 1]) for n in f): out.append(list(f))
    return out

def gmsh_groups(elems):
    fix = faces_on(elems, lambda p: p[0] == 0)
    disp = faces_on(elems, lambda p: p[0] == 2)
    return fix, disp

def gmsh22(elems, etype):
    fix, disp = gmsh_groups(elems)
    ft = 2 if len(elems[0]) == 4 else 3
    L = ["$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$PhysicalNames", "4",
         '0 4 "force_z=-1000"', '2 2 "fix_xyz"', '2 3 "disp_x=0.1"', '3 1 "block"',
         "$EndPhysicalNames", "$Nodes", str(len(P))]
    L += ["%d %s" % (k + 1, " ".join("%g" % c for c in p)) for k, p in enumerate(P)]
    L += ["$EndNodes", "$Elements"]
    els = [(15, 4, 4, [FORCE])] + [(ft, 2, 1, f) for f in fix] + [(ft, 3, 2, f) for f in disp] \
        + [(etype, 1, 1, e) for e in elems]
    L.append(str(len(els)))
    L += ["%d %d 2 %d %d %s" % (k + 1, t, ph, geo, " ".join(map(str, ns)))
          for k, (t, ph, geo, ns) in enumerate(els)]
    L.append("$EndElements")
    return "\n".join(L) + "\n"

def gmsh41(elems, etype):
    fix, disp = gmsh_groups(elems)
    ft = 2 if len(elems[0]) == 4 else 3
    L = ["$MeshFormat", "4.1 0 8", "$EndMeshFormat", "$PhysicalNames", "4",
         '0 4 "force_z=-1000"', '2 2 "fix_xyz"', '2 3 "disp_x=0.1"', '3 1 "block"',
         "$EndPhysicalNames", "$Entities", "1 0 2 1",
         "4 2 1 1 1 4",
         "1 0 0 0 0 1 1 1 2 0", "2 2 0 0 2 1 1 1 3 0",
         "1 0 0 0 2 1 1 1 1 2 1 -2"]
    L.append("$EndEntities")
    # every node in the volume block (allowed: nodes are listed once, any entity)
    L += ["$Nodes", "1 %d 1 %d" % (len(P), len(P)), "3 1 0 %d" % len(P)]
    L += [str(k + 1) for k in range(len(P))]
    L += [" ".join("%g" % c for c in p) for p in P]
    L.append("$EndNodes")
    blocks = [(0, 4, 15, [[FORCE]]), (2, 1, ft, fix), (2, 2, ft, disp), (3, 1, etype, elems)]
    n = sum(len(b[3]) for b in blocks)
    L += ["$Elements", "%d %d 1 %d" % (len(blocks), n, n)]
    k = 1
    for dim, tag, t, els in blocks:
        L.append("%d %d %d %d" % (dim, tag, t, len(els)))
        for e in els:
            L.append("%d %s" % (k, " ".join(map(str, e)))); k += 1
    L.append("$EndElements")
    return "\n".join(L) + "\n"

open("block_hex.neu", "w").write(patran(HEX, 8, "HEX8"))
open("block_tet.neu", "w").write(patran(TET, 5, "TET4"))
open("block_hex22.msh", "w").write(gmsh22(HEX, 5))
open("block_tet22.msh", "w").write(gmsh22(TET, 4))
open("block_hex41.msh", "w").write(gmsh41(HEX, 5))
open("block_tet41.msh", "w").write(gmsh41(TET, 4))
