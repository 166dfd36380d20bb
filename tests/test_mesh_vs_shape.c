/* test_mesh_vs_shape.c - issue 4: the wave bar preprocessed from a Gmsh mesh
 * (tests/data/prepro/wavebar22.msh, written by gen_wavebar_msh.py) gives the same answers
 * as from the built-in box shape.  The model files agree except for the last bit of some
 * support sizes (element extent x1 - x0 versus the lattice spacing (X1 - X0)/(N - 1)), so
 * the results must agree to round-off: 1e-10 relative in every DISP column. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"

/* Largest relative difference between the numbers of two DISP files (same layout). */
static double disp_difference(const char *a, const char *b, int *count)
{
    FILE *fa = fopen(a, "r"), *fb = fopen(b, "r");
    double worst = -1.0, x, y, scale = 0.0;
    double *va = NULL, *vb = NULL;
    int n = 0, cap = 0, k;
    *count = 0;
    if (!fa || !fb) { if (fa) fclose(fa); if (fb) fclose(fb); return -1.0; }
    while (fscanf(fa, "%lf", &x) == 1 && fscanf(fb, "%lf", &y) == 1) {
        if (n == cap) {
            cap = cap ? 2 * cap : 4096;
            va = realloc(va, (size_t)cap * sizeof *va);
            vb = realloc(vb, (size_t)cap * sizeof *vb);
        }
        va[n] = x;
        vb[n] = y;
        if (fabs(x) > scale) scale = fabs(x);
        n++;
    }
    fclose(fa);
    fclose(fb);
    for (k = 0; k < n; k++)
        if (fabs(va[k] - vb[k]) / scale > worst) worst = fabs(va[k] - vb[k]) / scale;
    free(va);
    free(vb);
    *count = n;
    return worst;
}

NM_TEST(wave_bar_from_gmsh_mesh_matches_builtin_shape)
{
    const char *t = nm_test_tmpdir;
    char a[512], b[512];
    int rc, n;
    double diff;
    rc = nm_test_system("%s prepro tests/data/prepro/wavebar22.msh examples/wave_bar/NMAP_Input.dat -o %s/wb_msh > %s/wb_msh.log 2>&1",
                        nm_test_nmap, t, t);
    CHECK(rc == 0, "prepro of the mesh failed (see %s/wb_msh.log)", t);
    rc = nm_test_system("%s prepro examples/wave_bar/bar.shape examples/wave_bar/NMAP_Input.dat -o %s/wb_shape > %s/wb_shape.log 2>&1",
                        nm_test_nmap, t, t);
    CHECK(rc == 0, "prepro of the shape failed");
    CHECK(nm_test_system("cmp -s %s/wb_msh/input_coor.dat %s/wb_shape/input_coor.dat", t, t) == 0, "coordinates differ");
    CHECK(nm_test_system("cmp -s %s/wb_msh/data.id %s/wb_shape/data.id", t, t) == 0, "SCNI cells differ");
    rc = nm_test_system("%s --quiet --no-vtk --max-steps 2000 %s/wb_msh > /dev/null 2>&1 && "
                        "%s --quiet --no-vtk --max-steps 2000 %s/wb_shape > /dev/null 2>&1",
                        nm_test_nmap, t, nm_test_nmap, t);
    CHECK(rc == 0, "runs failed");
    snprintf(a, sizeof a, "%s/wb_msh/out/DISP_2000.OUT", t);
    snprintf(b, sizeof b, "%s/wb_shape/out/DISP_2000.OUT", t);
    diff = disp_difference(a, b, &n);
    CHECK(n == 1 + 10 * 1004, "read %d numbers", n);
    CHECK(diff >= 0.0 && diff < 1e-10, "largest relative difference %.3g", diff);
}

/* Path of the DISP file of the highest step in DIR/CASE/out (the run's final state: the
 * step count depends on the variable time step). */
static int last_disp(const char *dir, const char *name, char *out, size_t cap)
{
    char list[600], *txt, *nl;
    snprintf(list, sizeof list, "%s/%s_last.txt", dir, name);
    if (nm_test_system("ls %s/%s/out/DISP_*.OUT | sed 's/.*DISP_\\([0-9]*\\)\\.OUT$/\\1 &/' | sort -n | tail -1 | "
                       "cut -d' ' -f2 > %s", dir, name, list) != 0) return -1;
    txt = nm_test_read_file(list);
    if (!txt) return -1;
    nl = strchr(txt, '\n');
    if (nl) *nl = '\0';
    snprintf(out, cap, "%s", txt);
    free(txt);
    return out[0] ? 0 : -1;
}

/* Final height and impact-face radius (cm) from the last DISP file of a Taylor-bar run. */
static int taylor_geometry(const char *disp, double *height, double *radius)
{
    FILE *f = fopen(disp, "r");
    int n, i, id, idid;
    double zmin = 1e30, zmax = -1e30, *xyz;
    if (!f || fscanf(f, "%d", &n) != 1 || n < 1) { if (f) fclose(f); return -1; }
    xyz = malloc(3 * (size_t)n * sizeof *xyz);
    for (i = 0; i < n; i++) {
        double ds, v[3], dt;
        if (fscanf(f, "%d %lf %lf %lf %lf %d %lf %lf %lf %lf", &id, &xyz[3 * i], &xyz[3 * i + 1], &xyz[3 * i + 2],
                   &ds, &idid, &v[0], &v[1], &v[2], &dt) != 10) { fclose(f); free(xyz); return -1; }
        if (xyz[3 * i + 2] < zmin) zmin = xyz[3 * i + 2];
        if (xyz[3 * i + 2] > zmax) zmax = xyz[3 * i + 2];
    }
    fclose(f);
    *height = 100.0 * (zmax - zmin);
    *radius = 0.0;
    for (i = 0; i < n; i++)
        if (xyz[3 * i + 2] < zmin + 2e-4) {
            double r = 100.0 * sqrt(xyz[3 * i] * xyz[3 * i] + xyz[3 * i + 1] * xyz[3 * i + 1]);
            if (r > *radius) *radius = r;
        }
    free(xyz);
    return 0;
}

/* The Lagrangian Taylor bar (examples/taylor_bar_lagrangian's settings) from a Gmsh hex
 * O-grid mesh (taylor22.msh, 2,187 nodes) and from the built-in ring cylinder (2,945
 * nodes): different node sets of similar spacing, so the answers agree to the
 * discretization error.  Measured at dt 3e-8: heights 1.638 and 1.634 cm, radii 0.785 and
 * 0.784 cm (the example's step now follows the deformation from TIMS 1e-7);
 * asserted: within 1 % of each other, and heights within 2 % of the experiment's 1.651. */
NM_TEST(taylor_bar_from_gmsh_mesh_matches_builtin_shape)
{
    const char *t = nm_test_tmpdir;
    char a[512], b[512];
    double hm = 0, rm = 0, hs = 0, rs = 0;
    int rc;
    nm_test_write_file(nm_test_path(a, sizeof a, "tb_shape.shape"), "cylinder 0 0 0 0.00391 0.02346 5 31\nfix z=0 z\n");
    rc = nm_test_system("sed 's/^1 1 1 6372 1$/1 1 1 2187 1/' examples/taylor_bar_lagrangian/NMAP_Input.dat > %s/tb_msh.dat && "
                        "sed 's/^1 1 1 6372 1$/1 1 1 2945 1/' examples/taylor_bar_lagrangian/NMAP_Input.dat > %s/tb_shape.dat && "
                        "%s prepro tests/data/prepro/taylor22.msh %s/tb_msh.dat -o %s/tb_msh > %s/tb.log 2>&1 && "
                        "%s prepro %s/tb_shape.shape %s/tb_shape.dat -o %s/tb_shape >> %s/tb.log 2>&1 && "
                        "%s --quiet --no-vtk %s/tb_msh >> %s/tb.log 2>&1 && %s --quiet --no-vtk %s/tb_shape >> %s/tb.log 2>&1",
                        t, t, nm_test_nmap, t, t, t, nm_test_nmap, t, t, t, t, nm_test_nmap, t, t, nm_test_nmap, t, t);
    CHECK(rc == 0, "preprocessing or runs failed (see %s/tb.log)", t);
    CHECK(last_disp(t, "tb_msh", a, sizeof a) == 0 && last_disp(t, "tb_shape", b, sizeof b) == 0,
          "no DISP files");
    CHECK(taylor_geometry(a, &hm, &rm) == 0 && taylor_geometry(b, &hs, &rs) == 0, "cannot read %s or %s", a, b);
    CHECK(fabs(hm - hs) <= 0.01 * hs, "heights %.4f (mesh) and %.4f (shape) cm", hm, hs);
    CHECK(fabs(rm - rs) <= 0.01 * rs, "radii %.4f (mesh) and %.4f (shape) cm", rm, rs);
    CHECK(fabs(hm - 1.651) <= 0.02 * 1.651 && fabs(hs - 1.651) <= 0.02 * 1.651, "heights %.4f, %.4f vs 1.651 cm", hm, hs);
}
