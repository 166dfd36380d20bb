#!/usr/bin/python3
"""render_damage.py - the damage patterns of a CorTuf run (the manual's Fig. 41) from its
VTK output, read with VTK's own XML reader (python3-vtk9; for checking only, the code has
no VTK dependency).  The machine has no display and no off-screen OpenGL, so the picture
is drawn as an SVG: one square per panel particle of the chosen face, at its initial
(y, z), coloured by its damage.

    /usr/bin/python3 examples/cortuf_panel/render_damage.py RUN/out/nmap_NNNNNN.vtu OUT_PREFIX [HALF_WIDTH]

writes OUT_PREFIX_impact_shear.svg (shear damage, DISP column 5, of the impact face
x0 = 0) and OUT_PREFIX_exit_tension.svg (tension damage, column 10, of the exit face
x0 = 0.0127), over |y0|, |z0| <= HALF_WIDTH (default: the whole panel).  The panel is
body 2 (the VTK array "body" holds 1-based body numbers).
"""
import sys
import vtk

T = 0.0127


def load(path):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    g = r.GetOutput()
    if g.GetNumberOfPoints() == 0:
        sys.exit("render_damage: %s: no points" % path)
    pd = g.GetPointData()
    pts, u = g.GetPoints(), pd.GetArray("displacement")
    X = [tuple(pts.GetPoint(i)[k] - u.GetTuple3(i)[k] for k in range(3)) for i in range(g.GetNumberOfPoints())]
    arr = [pd.GetArray(name) for name in ("body", "damage", "damage_tension")]
    body, ds, dt = ([a.GetValue(i) for i in range(g.GetNumberOfPoints())] for a in arr)
    t = g.GetFieldData().GetArray("TimeValue")
    return X, body, ds, dt, t.GetValue(0) if t else 0.0


def colour(d):
    """white (0) -> yellow -> red -> black (1)"""
    d = min(max(float(d), 0.0), 1.0)
    stops = [(0.0, (255, 255, 255)), (0.33, (255, 220, 60)), (0.66, (210, 40, 20)), (1.0, (40, 0, 0))]
    for (a, ca), (b, cb) in zip(stops, stops[1:]):
        if d <= b:
            f = (d - a) / (b - a)
            return "#%02x%02x%02x" % tuple(int(round(ca[k] + f * (cb[k] - ca[k]))) for k in range(3))
    return "#280000"


def svg(path, pts, title, half):
    size, margin = 480, 60
    ys = sorted(set(round(p[0], 9) for p in pts))
    step = min(b - a for a, b in zip(ys, ys[1:])) if len(ys) > 1 else 2 * half
    sc = size / (2 * half)
    cell = max(step * sc, 1.0)
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="12">'
           % (size + 2 * margin + 70, size + 2 * margin),
           '<rect width="100%" height="100%" fill="white"/>',
           '<text x="%d" y="%d">%s</text>' % (margin, margin - 25, title)]
    for y, z, d in pts:
        px = margin + (y + half) * sc - cell / 2
        py = margin + (half - z) * sc - cell / 2
        out.append('<rect x="%.2f" y="%.2f" width="%.2f" height="%.2f" fill="%s"/>' % (px, py, cell, cell, colour(d)))
    out.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="black"/>' % (margin, margin, size, size))
    for k in range(5):
        v = -half + k * half / 2
        out.append('<text x="%.1f" y="%d" text-anchor="middle">%.0f</text>' % (margin + (v + half) * sc, margin + size + 18, 1e3 * v))
        out.append('<text x="%d" y="%.1f" text-anchor="end">%.0f</text>' % (margin - 6, margin + (half - v) * sc + 4, 1e3 * v))
    out.append('<text x="%d" y="%d" text-anchor="middle">y (mm)</text>' % (margin + size / 2, margin + size + 38))
    out.append('<text x="%d" y="%d" text-anchor="middle">z (mm)</text>' % (margin - 40, margin - 8))
    for k in range(11):
        d = 1.0 - k / 10.0
        out.append('<rect x="%d" y="%.1f" width="16" height="%.1f" fill="%s"/>' % (margin + size + 20, margin + k * size / 11.0, size / 11.0, colour(d)))
        out.append('<text x="%d" y="%.1f">%.1f</text>' % (margin + size + 40, margin + (k + 0.6) * size / 11.0, d))
    out.append('</svg>')
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    X, body, ds, dt, time = load(sys.argv[1])
    half = float(sys.argv[3]) if len(sys.argv) > 3 else max(abs(X[i][1]) for i in range(len(X)) if body[i] == 2)
    lim = half * (1 + 1e-9)
    for face, x0, dmg, kind in (("impact", 0.0, ds, "shear"), ("exit", T, dt, "tension")):
        pts = [(X[i][1], X[i][2], dmg[i]) for i in range(len(X))
               if body[i] == 2 and abs(X[i][0] - x0) < 1e-6 and abs(X[i][1]) <= lim and abs(X[i][2]) <= lim]
        if not pts:
            sys.exit("render_damage: no panel particle on the %s face x0 = %g" % (face, x0))
        title = "CorTuf panel, %s face (x0 = %g mm): %s damage at t = %.1f us (%d particles, max %.3g)" % (
            face, 1e3 * x0, kind, 1e6 * time, len(pts), max(p[2] for p in pts))
        svg("%s_%s_%s.svg" % (sys.argv[2], face, kind), pts, title, half)
        print("%s_%s_%s.svg: %d particles, %s damage in [%.3g, %.3g], %d at 1" % (
            sys.argv[2], face, kind, len(pts), kind, min(p[2] for p in pts), max(p[2] for p in pts),
            sum(1 for p in pts if p[2] >= 1.0)))


main()
