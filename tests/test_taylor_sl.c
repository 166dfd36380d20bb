/* test_taylor_sl.c - the manual's Taylor bar (chapter 6, Table 5) with the semi-Lagrangian
 * SNNI path, J2 power-law hardening and frictionless level-set kernel contact against a
 * plate of fixed particles, at a coarse resolution (issue 3: "a coarse Taylor bar runs in
 * under a minute and lands within a stated tolerance of the experimental height").
 *
 * The case is the one examples/taylor_bar/make_case.sh writes (NR = 3 rings: 741 bar
 * particles in 19 layers at spacing 1.30 mm, 1,156 plate particles; the manual's body
 * scale 1.6501), run as NMAP 1.0 runs it: no stabilization.  (Until the stable step was
 * estimated by the Lanczos process this resolution blew up at the flaring rim at 27 us
 * and the test used the sub-cell stabilization; the power iteration it replaced
 * underestimated omega_max.)  See docs/notes/taylor_sl.md and VALIDATION.md 4b for the
 * finer resolutions.
 */
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "case.h"
#include "error.h"
#include "run.h"
#include "semilag.h"
#include "support.h"

/* Final bar geometry from DISP file path: extent in z of nodes 1..nbar, largest radius
 * of the nodes whose initial z is the lowest (the impact face), lowest z of the bar and
 * highest z of the plate (nodes after nbar).  Returns 0 on success. */
static int bar_geometry(const char *path, const double *X, int n, int nbar, double *height, double *face_r,
                        double *gap)
{
    FILE *f = fopen(path, "r");
    char line[1024];
    int cnt = 0, i;
    double zmin = HUGE_VAL, zmax = -HUGE_VAL, z0 = HUGE_VAL, r = 0.0, zplate = -HUGE_VAL;
    double *x;
    if (!f) return -1;
    x = calloc(3 * (size_t)n, sizeof(double));
    if (!x || !fgets(line, sizeof line, f)) { fclose(f); free(x); return -1; }
    while (fgets(line, sizeof line, f)) {
        int id;
        double p[3];
        if (sscanf(line, "%d %lf %lf %lf", &id, &p[0], &p[1], &p[2]) != 4 || id < 1 || id > n) continue;
        memcpy(x + 3 * (id - 1), p, sizeof p);
        cnt++;
    }
    fclose(f);
    if (cnt != n) { free(x); return -1; }
    for (i = 0; i < nbar; i++) if (X[3 * i + 2] < z0) z0 = X[3 * i + 2];
    for (i = 0; i < n; i++) {
        double z = x[3 * i + 2];
        if (i >= nbar) {
            if (z > zplate) zplate = z;
            continue;
        }
        if (z < zmin) zmin = z;
        if (z > zmax) zmax = z;
        if (fabs(X[3 * i + 2] - z0) < 1e-9) {
            double ri = sqrt(x[3 * i] * x[3 * i] + x[3 * i + 1] * x[3 * i + 1]);
            if (ri > r) r = ri;
        }
    }
    *height = zmax - zmin;
    *face_r = r;
    *gap = zmin - zplate;
    free(x);
    return 0;
}

/* NR = 3 (1,897 particles), 45 us, no stabilization, the library's default step safety
 * for the semi-Lagrangian path (0.5, nm_default_dt_safety; at 0.9 this case blows up at
 * 25 us).  Must finish (no blow-up, no inverted cell), balance energy to 1e-2 (measured
 * 5.5e-4 largest over the run), end with the bar at rest (kinetic energy below 1 % of the
 * initial 211.6 J; measured 1.87 J), never let a bar particle into the plate (measured
 * gap 1.38 mm), land within 1 % of the experimental height 1.651 cm (measured 1.6536 cm)
 * and within 5 % of NMAP's impact-face radius 0.819 cm (measured 0.8137 cm). */
NM_TEST(taylor_bar_semilag_coarse_height)
{
    char dir[512], cdir[600], disp[1200];
    nm_case cs;
    nm_run_options ro;
    nm_run_report rep;
    double H = 0.0, R = 0.0, gap = 0.0, *X;
    int n, nbar = 0, i;
    snprintf(dir, sizeof dir, "%s/taylor_sl3", nm_test_tmpdir);
    nm_test_system("rm -rf %s", dir);
    CHECK(nm_test_system("sh examples/taylor_bar/make_case.sh 3 %s %s > %s.log 2>&1", dir, nm_test_nmap, dir) == 0,
          "make_case.sh failed (see %s.log)", dir);
    snprintf(cdir, sizeof cdir, "%s/case", dir);
    if (nm_case_load(cdir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    {
        nm_case_options opt = {0, 0};
        if (nm_case_discretize(&cs, &opt) != NM_OK) { CHECK(0, "discretize: %s", nm_errmsg()); nm_case_free(&cs); return; }
    }
    n = cs.mdl.n;
    for (i = 0; i < n; i++) if (cs.mdl.body[i] == 0) nbar = i + 1;
    CHECK(nbar == 741 && n == 1897, "nodes %d, bar %d", n, nbar);
    X = malloc(3 * (size_t)n * sizeof(double));
    memcpy(X, cs.mdl.X, 3 * (size_t)n * sizeof(double));
    memset(&ro, 0, sizeof ro);
    snprintf(ro.outdir, sizeof ro.outdir, "%s/out", cdir);
    ro.dt = cs.ctl.tims[2] < 0.9 * cs.dt.dt_crit ? cs.ctl.tims[2] : 0.9 * cs.dt.dt_crit;
    ro.blowup_error = 0.5;
    CHECK(nm_run(&cs, &ro, &rep) == NM_OK, "run: %s", nm_errmsg());
    CHECK(fabs(rep.final_time - 4.5e-5) < 1e-12, "final time %.9g", rep.final_time);
    snprintf(disp, sizeof disp, "%s/DISP_%03d.OUT", ro.outdir, rep.steps);
    CHECK(bar_geometry(disp, X, n, nbar, &H, &R, &gap) == 0, "cannot read %s", disp);
    fprintf(stderr, "  Taylor bar NR 3 semi-Lagrangian: %d steps, height %.4f cm, face radius %.4f cm, gap to the "
            "plate %.3f mm, energy balance %.3g (largest %.3g), kinetic %.3g J, %.1f s\n", rep.steps, 100 * H,
            100 * R, 1e3 * gap, rep.energy.error, rep.max_energy_error, rep.energy.kinetic, rep.wall);
    CHECK(rep.max_energy_error < 1e-2, "energy balance %.3g", rep.max_energy_error);
    CHECK(rep.energy.kinetic < 0.01 * 211.6, "kinetic energy left %.3g J", rep.energy.kinetic);
    CHECK(gap > 0.0, "a bar particle entered the plate (gap %.3g m)", gap);
    CHECK(fabs(H - 0.01651) < 0.01 * 0.01651, "height %.5g m vs the experiment's 0.01651 (1 %%)", H);
    CHECK(fabs(R - 0.00819) < 0.05 * 0.00819, "impact-face radius %.5g m vs NMAP's 0.00819 (5 %%)", R);
    free(X);
    nm_case_free(&cs);
}

/* Whole file into a malloc'd buffer (NUL-terminated), its length in *len; NULL if absent. */
static char *slurp(const char *path, long *len)
{
    FILE *f = fopen(path, "rb");
    char *b;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    *len = ftell(f);
    fseek(f, 0, SEEK_SET);
    b = malloc((size_t)*len + 1);
    if (b && fread(b, 1, (size_t)*len, f) != (size_t)*len) { free(b); b = NULL; }
    if (b) b[*len] = '\0';
    fclose(f);
    return b;
}

/* 40 steps of the impact with the plate as it is (fixed in x, y, z: its points skip
 * while their rows hold plate nodes only and their stress is zero) and with the plate's
 * dofs turned into prescribed zero displacements (the same motion, but not "frozen", so
 * nothing is skipped).  The skip must change no number: DISP and SIGEP byte-identical. */
NM_TEST(taylor_bar_semilag_frozen_plate_skip_changes_nothing)
{
    char dir[300], cdir[400], out[2][500], fa[700], fb[700];
    const char *files[] = {"DISP_040.OUT", "SIGEP_040.OUT", "history.csv"};
    double skipped[2] = {0.0, 0.0};
    int pass, i, k;
    snprintf(dir, sizeof dir, "%s/taylor_skip", nm_test_tmpdir);
    nm_test_system("rm -rf %s", dir);
    CHECK(nm_test_system("sh examples/taylor_bar/make_case.sh 3 %s %s 2.0 > %s.log 2>&1", dir, nm_test_nmap, dir) == 0,
          "make_case.sh failed (see %s.log)", dir);
    snprintf(cdir, sizeof cdir, "%s/case", dir);
    for (pass = 0; pass < 2; pass++) {
        nm_case cs;
        nm_run_options ro;
        nm_run_report rep;
        nm_case_options opt = {0, 0};
        int nfixed = 0;
        if (nm_case_load(cdir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
        if (nm_case_discretize(&cs, &opt) != NM_OK) { CHECK(0, "discretize: %s", nm_errmsg()); nm_case_free(&cs); return; }
        for (i = 0; i < cs.mdl.n; i++) {
            int all = 1;
            for (k = 0; k < 3; k++) all = all && cs.mdl.dof[3 * i + k] == NM_DOF_FIXED;
            nfixed += all;
            if (pass == 1 && all)
                for (k = 0; k < 3; k++) {
                    cs.mdl.dof[3 * i + k] = NM_DOF_PRESCRIBED;
                    cs.mdl.u0[3 * i + k] = cs.mdl.ubar[3 * i + k] = 0.0;
                }
        }
        CHECK(nfixed == 1156, "fixed plate particles %d", nfixed);
        memset(&ro, 0, sizeof ro);
        snprintf(out[pass], sizeof out[pass], "%s/out%d", cdir, pass);
        memcpy(ro.outdir, out[pass], sizeof out[pass]);
        ro.dt = cs.ctl.tims[2] < 0.9 * cs.dt.dt_crit ? cs.ctl.tims[2] : 0.9 * cs.dt.dt_crit;
        ro.blowup_error = 0.5;
        ro.max_steps = 40;
        CHECK(nm_run(&cs, &ro, &rep) == NM_OK, "run: %s", nm_errmsg());
        skipped[pass] = rep.skipped_fraction;
        nm_case_free(&cs);
    }
    fprintf(stderr, "  frozen plate: %.1f %% of the point evaluations skipped (prescribed plate: %.1f %%)\n",
            100.0 * skipped[0], 100.0 * skipped[1]);
    CHECK(skipped[0] > 0.2, "skipped %.3g with the fixed plate", skipped[0]);
    CHECK(skipped[1] == 0.0, "skipped %.3g with the prescribed plate", skipped[1]);
    for (i = 0; i < 3; i++) {
        long la = 0, lb = 0;
        char *a, *b;
        snprintf(fa, sizeof fa, "%s/%s", out[0], files[i]);
        snprintf(fb, sizeof fb, "%s/%s", out[1], files[i]);
        a = slurp(fa, &la);
        b = slurp(fb, &lb);
        CHECK(a && b, "missing %s or %s", fa, fb);
        if (a && b) CHECK(la == lb && memcmp(a, b, (size_t)la) == 0, "%s differs between the two runs", files[i]);
        free(a);
        free(b);
    }
}

/* The semi-Lagrangian contact path twice through the command line (NR 3 Taylor bar, 60
 * steps with the impact: searches, early searches, step re-estimates, contact selection
 * and projection): every output file byte-identical. */
NM_TEST(taylor_bar_semilag_twice_gives_identical_bytes)
{
    char dir[512], cdir[600];
    int rc;
    snprintf(dir, sizeof dir, "%s/taylor_det", nm_test_tmpdir);
    nm_test_system("rm -rf %s", dir);
    CHECK(nm_test_system("sh examples/taylor_bar/make_case.sh 3 %s %s > %s.log 2>&1", dir, nm_test_nmap, dir) == 0,
          "make_case.sh failed (see %s.log)", dir);
    snprintf(cdir, sizeof cdir, "%s/case", dir);
    rc = nm_test_run_twice(cdir, "--max-steps 60", dir, "DISP_060");
    CHECK(rc == 0, "%s in %s", rc < 0 ? "a run failed (see twice1.log)" : "outputs of two identical runs differ", dir);
}
