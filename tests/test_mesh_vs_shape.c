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
