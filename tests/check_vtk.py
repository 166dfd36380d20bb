#!/usr/bin/env python3
"""check_vtk.py - open NMAP-C's VTK output with VTK's own XML reader (the one ParaView
uses) and check it.  Run by tests/check_vtk.sh (make check-vtk), not by make test.

    python3 tests/check_vtk.py DIR [--driver]

Every .pvd found under DIR is parsed (Python's XML parser) and every .vtu it lists is
read with vtkXMLUnstructuredGridReader.  Checked for each file:
  - the reader reports no error or warning (a wrong offset, header size or truncated
    array shows up here);
  - NumberOfPoints > 0, one VERTEX cell per point;
  - every announced point array is present with its component count and type, no NaN
    or Inf in any array (points included);
  - the FieldData TimeValue equals the .pvd timestep;
and for each .pvd: at least one DataSet, timesteps strictly increasing, file names
relative to the .pvd.  --driver also checks the known values that check_vtk.sh's small
C driver wrote (see the formulas there).
Exit status 0 when all checks pass, 1 otherwise, 2 when VTK cannot be imported.
"""
import math
import os
import sys
import xml.etree.ElementTree as ET

try:
    import vtk
except ImportError as e:
    print("check_vtk: cannot import the vtk module (%s); install python3-vtk9 "
          "(Debian/Ubuntu: apt-get install python3-vtk9)" % e)
    sys.exit(2)

# name: (components, VTK data type)
POINT_ARRAYS = {
    "displacement": (3, vtk.VTK_DOUBLE),
    "velocity": (3, vtk.VTK_DOUBLE),
    "stress": (6, vtk.VTK_DOUBLE),
    "strain": (6, vtk.VTK_DOUBLE),
    "von_mises": (1, vtk.VTK_DOUBLE),
    "eps_p": (1, vtk.VTK_DOUBLE),
    "damage": (1, vtk.VTK_DOUBLE),
    "damage_tension": (1, vtk.VTK_DOUBLE),
    "body": (1, vtk.VTK_INT),
    "material": (1, vtk.VTK_INT),
}

failures = []


def fail(msg):
    failures.append(msg)
    print("  FAIL " + msg)


class ErrorCatcher:
    """Collects the reader's ErrorEvent / WarningEvent messages."""

    def __init__(self):
        self.messages = []

    def __call__(self, obj, event):
        self.messages.append(event)


def non_finite(arr):
    n = arr.GetNumberOfTuples() * arr.GetNumberOfComponents()
    for k in range(n):
        v = arr.GetValue(k)
        if math.isnan(v) or math.isinf(v):
            return k
    return -1


def von_mises(s):
    a, b, c = s[0] - s[1], s[1] - s[2], s[2] - s[0]
    return math.sqrt(0.5 * (a * a + b * b + c * c) + 3.0 * (s[3] ** 2 + s[4] ** 2 + s[5] ** 2))


def check_driver_values(path, grid, index, time):
    """Values written by the C driver of check_vtk.sh for output index k, node i:
    x = (i % 10, (i // 10) % 10, i // 100) * 0.1 + k * 1e-3 * (1, 0, 0)
    u = (k * 1e-3, 0, 0), v = (i, -i, 0.5 * k), stress_c = (i + 1) * (c + 1) * 1e6 for
    c < 3 and -(c + 1) * 1e5 otherwise, strain_c = stress_c * 1e-11, eps_p NULL (zeros),
    damage = i / n, damage_tension = k / 10, body = 1 + (i >= n / 2), material = 3."""
    n = grid.GetNumberOfPoints()
    pd = grid.GetPointData()
    for i in (0, 1, n // 2, n - 1):
        p = grid.GetPoint(i)
        want = ((i % 10) * 0.1 + index * 1e-3, ((i // 10) % 10) * 0.1, (i // 100) * 0.1)
        if any(abs(p[d] - want[d]) > 1e-15 for d in range(3)):
            fail("%s: point %d is %s, expected %s" % (path, i, p, want))
        v = pd.GetArray("velocity").GetTuple3(i)
        if v != (float(i), float(-i), 0.5 * index):
            fail("%s: velocity of point %d is %s" % (path, i, v))
        s = pd.GetArray("stress").GetTuple(i)
        want_s = tuple((i + 1) * (c + 1) * 1e6 if c < 3 else -(c + 1) * 1e5 for c in range(6))
        if s != want_s:
            fail("%s: stress of point %d is %s, expected %s" % (path, i, s, want_s))
        vm = pd.GetArray("von_mises").GetValue(i)
        if abs(vm - von_mises(want_s)) > 1e-9 * abs(von_mises(want_s)):
            fail("%s: von_mises of point %d is %r" % (path, i, vm))
        if pd.GetArray("eps_p").GetValue(i) != 0.0:
            fail("%s: eps_p (not given) of point %d is not zero" % (path, i))
        if pd.GetArray("damage_tension").GetValue(i) != index / 10.0:
            fail("%s: damage_tension of point %d" % (path, i))
        body = pd.GetArray("body").GetValue(i)
        if body != (2 if i >= n // 2 else 1):
            fail("%s: body of point %d is %d" % (path, i, body))
        if pd.GetArray("material").GetValue(i) != 3:
            fail("%s: material of point %d" % (path, i))


def check_vtu(path, time, index, driver):
    reader = vtk.vtkXMLUnstructuredGridReader()
    catcher = ErrorCatcher()
    # everything VTK prints while reading (the reader's and its XML parser's errors)
    log = vtk.vtkStringOutputWindow()
    vtk.vtkOutputWindow.SetInstance(log)
    reader.AddObserver("ErrorEvent", catcher)
    reader.AddObserver("WarningEvent", catcher)
    reader.GetExecutive().AddObserver("ErrorEvent", catcher)
    reader.SetFileName(path)
    reader.Update()
    text = log.GetOutput().strip()
    if catcher.messages or text:
        fail("%s: the VTK reader complained: %s" % (path, text or catcher.messages))
    grid = reader.GetOutput()
    n = grid.GetNumberOfPoints()
    if n <= 0:
        fail("%s: NumberOfPoints = %d" % (path, n))
        return
    if grid.GetNumberOfCells() != n:
        fail("%s: %d cells for %d points" % (path, grid.GetNumberOfCells(), n))
    for c in range(0, grid.GetNumberOfCells(), max(1, grid.GetNumberOfCells() // 97)):
        if grid.GetCellType(c) != vtk.VTK_VERTEX:
            fail("%s: cell %d has type %d, expected VERTEX" % (path, c, grid.GetCellType(c)))
            break
    k = non_finite(grid.GetPoints().GetData())
    if k >= 0:
        fail("%s: point coordinate %d is not finite" % (path, k))
    pd = grid.GetPointData()
    for name, (ncomp, vtype) in POINT_ARRAYS.items():
        arr = pd.GetArray(name)
        if arr is None:
            fail("%s: point array %s missing" % (path, name))
            continue
        if arr.GetNumberOfComponents() != ncomp:
            fail("%s: %s has %d components, expected %d" % (path, name,
                 arr.GetNumberOfComponents(), ncomp))
        if arr.GetDataType() != vtype:
            fail("%s: %s has VTK type %d, expected %d" % (path, name, arr.GetDataType(), vtype))
        if arr.GetNumberOfTuples() != n:
            fail("%s: %s has %d tuples for %d points" % (path, name, arr.GetNumberOfTuples(), n))
        k = non_finite(arr)
        if k >= 0:
            fail("%s: %s value %d is not finite" % (path, name, k))
    fd = grid.GetFieldData()
    tv = fd.GetArray("TimeValue") if fd is not None else None
    if tv is None or tv.GetNumberOfTuples() != 1:
        fail("%s: FieldData TimeValue missing" % path)
    elif tv.GetValue(0) != time:
        fail("%s: TimeValue %r but the .pvd says %r" % (path, tv.GetValue(0), time))
    if driver:
        check_driver_values(path, grid, index, time)
    print("  ok   %s: %d points, %d point arrays, t = %.17g"
          % (path, n, pd.GetNumberOfArrays(), time))


def check_pvd(pvd, driver):
    try:
        root = ET.parse(pvd).getroot()
    except ET.ParseError as e:
        fail("%s: not well-formed XML (%s)" % (pvd, e))
        return
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        fail("%s: not a VTK Collection" % pvd)
        return
    sets = root.findall("./Collection/DataSet")
    if not sets:
        fail("%s: no DataSet" % pvd)
        return
    base = os.path.dirname(pvd)
    last = None
    for k, ds in enumerate(sets):
        t = float(ds.get("timestep"))
        f = ds.get("file")
        if os.path.isabs(f):
            fail("%s: file %s is not relative to the .pvd" % (pvd, f))
        if last is not None and not t > last:
            fail("%s: timestep %r after %r does not increase" % (pvd, t, last))
        last = t
        path = os.path.join(base, f)
        if not os.path.isfile(path):
            fail("%s: listed file %s does not exist" % (pvd, path))
            continue
        check_vtu(path, t, k, driver)
    print("  ok   %s: %d datasets, times %.6g .. %.6g" % (pvd, len(sets),
          float(sets[0].get("timestep")), last))


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    driver = "--driver" in argv
    if len(args) != 1 or not os.path.isdir(args[0]):
        print("usage: check_vtk.py DIR [--driver]   (DIR holds .pvd files)")
        return 1
    pvds = []
    for dirpath, _, files in os.walk(args[0]):
        pvds += [os.path.join(dirpath, f) for f in sorted(files) if f.endswith(".pvd")]
    if not pvds:
        fail("%s: no .pvd file found" % args[0])
    print("check_vtk: VTK %s, %d collection(s) under %s"
          % (vtk.vtkVersion.GetVTKVersion(), len(pvds), args[0]))
    for pvd in sorted(pvds):
        check_pvd(pvd, driver)
    if failures:
        print("check_vtk: %d check(s) FAILED" % len(failures))
        return 1
    print("check_vtk: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
