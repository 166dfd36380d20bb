/* test_taylor_sl.c - the manual's Taylor bar (chapter 6, Table 5) with the semi-Lagrangian
 * SNNI path, J2 power-law hardening and frictionless level-set kernel contact against a
 * plate of fixed particles, at a coarse resolution (issue 3: "a coarse Taylor bar runs in
 * under a minute and lands within a stated tolerance of the experimental height").
 *
 * The case is the one examples/taylor_bar/make_case.sh writes (NR = 3 rings: 741 bar
 * particles in 19 layers at spacing 1.30 mm, 1,156 plate particles; the manual's body
 * scale 1.6501), run as NMAP 1.0 runs it: the 7-point SNNI, no stabilization
 * (--integration=snni7; the default one-point integration is tested below).  (Until the stable step was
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
#include "verify.h"

/* Final bar geometry from DISP file path (verify.h): 0 on success. */
static int bar_geometry(const char *path, const double *X, int n, int nbar, double *height, double *face_r,
                        double *gap)
{
    if (nm_verify_taylor_geometry(path, X, n, nbar, height, face_r, gap) == NM_OK) return 0;
    nm_clear_error();
    return -1;
}

/* NR = 3 (1,897 particles), 45 us, no stabilization, the library's default step safety
 * for the semi-Lagrangian 7-point SNNI (0.5, nm_dt_default_safety; at 0.9 this case blows up at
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
    CHECK(nm_test_system("sh examples/taylor_bar/make_case.sh 3 %s %s 1.6501 > %s.log 2>&1", dir, nm_test_nmap, dir) == 0,
          "make_case.sh failed (see %s.log)", dir);
    snprintf(cdir, sizeof cdir, "%s/case", dir);
    if (nm_case_load(cdir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    {
        nm_case_options opt = {0, 0, NM_INTEG_SNNI7, NM_STAB_NONE, 0.0};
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
    ro.integration = NM_INTEG_SNNI7;   /* NMAP 1.0's own method: 7-point SNNI, no stabilization */
    ro.stabilize = NM_STAB_NONE;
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
        nm_case_options opt = {0, 0, 0, 0, 0.0};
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
    CHECK(nm_test_system("sh examples/taylor_bar/make_case.sh 3 %s %s 2.0 > %s.log 2>&1", dir, nm_test_nmap, dir) == 0,
          "make_case.sh failed (see %s.log)", dir);
    snprintf(cdir, sizeof cdir, "%s/case", dir);
    rc = nm_test_run_twice(cdir, "--max-steps 60", dir, "DISP_060");
    CHECK(rc == 0, "%s in %s", rc < 0 ? "a run failed (see twice1.log)" : "outputs of two identical runs differ", dir);
}

/* FNV-1a (64 bit) of the files' bytes, in order; 0 if one cannot be read. */
static unsigned long long hash_files(const char *dir, const char *const *names, int count)
{
    unsigned long long h = 0xcbf29ce484222325ULL;
    int i;
    for (i = 0; i < count; i++) {
        char path[1200];
        long len = 0, k;
        char *b;
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        b = slurp(path, &len);
        if (!b) return 0;
        for (k = 0; k < len; k++) {
            h ^= (unsigned char)b[k];
            h *= 0x100000001b3ULL;
        }
        free(b);
    }
    return h;
}

/* 150 steps of the NR 3 bar at scale 2.0 (impact, searches, contact) with the options opts,
 * in nm_test_tmpdir/name: the FNV-1a hash of DISP_150.OUT, SIGEP_150.OUT and history.csv
 * (0 when a step failed, with the check that failed). */
static unsigned long long bar150_hash(const char *name, const char *opts)
{
    static const char *const files[] = {"DISP_150.OUT", "SIGEP_150.OUT", "history.csv"};
    char dir[512], out[600];
    snprintf(dir, sizeof dir, "%s/%s", nm_test_tmpdir, name);
    nm_test_system("rm -rf %s", dir);
    if (nm_test_system("sh examples/taylor_bar/make_case.sh 3 %s %s 2.0 > %s.log 2>&1", dir, nm_test_nmap, dir) != 0) {
        CHECK(0, "make_case.sh failed (see %s.log)", dir);
        return 0;
    }
    if (nm_test_system("%s --quiet --no-vtk --max-steps 150 %s -o %s/out %s/case > %s/run.log 2>&1",
                       nm_test_nmap, opts, dir, dir, dir) != 0) {
        CHECK(0, "run failed (see %s/run.log)", dir);
        return 0;
    }
    snprintf(out, sizeof out, "%s/out", dir);
    return hash_files(out, files, 3);
}

/* --integration=snni7 is the manual's SNNI exactly as before the one-point integration
 * came: bar150_hash gives the bytes that the code wrote before the change (commit 39ebc7f). */
NM_TEST(taylor_bar_snni7_option_gives_the_earlier_bytes)
{
    unsigned long long h = bar150_hash("taylor_snni7", "--integration=snni7");
    CHECK(h == 0xbdfb72738ec659cfULL, "outputs hash to %016llx, expected bdfb72738ec659cf", h);
}

/* The default integration (one-point NSNI, gradient stabilization on stress points, the
 * own-body rows of the contact points) keeps the bytes of session 6 through the speed-ups
 * of session 7 (VALIDATION.md 3): bar150_hash with the default options gives the bytes of
 * commit 6a58cc0.  A deliberate change of the default's numbers updates the hash in its
 * own commit. */
NM_TEST(taylor_bar_default_nsni_gives_the_session6_bytes)
{
    unsigned long long h = bar150_hash("taylor_nsni_bytes", "");
    CHECK(h == 0x6f4bbe76e8af50b0ULL, "outputs hash to %016llx, expected 6f4bbe76e8af50b0", h);
}

/* Column order of a bar (nodes 0..nbar-1) from its initial X and final x: adjacent pairs
 * of particles with the same initial x, y whose z order has inverted, and how far above
 * the lowest bar particle the initial bottom layer reaches, in initial axial spacings. */
static void column_order(const double *X, const double *x, int nbar, int *pairs, int *inverted, double *face)
{
    int i, j;
    double h = HUGE_VAL, z0 = HUGE_VAL, zmin = HUGE_VAL, zf = -HUGE_VAL;
    *pairs = *inverted = 0;
    for (i = 0; i < nbar; i++) {
        if (X[3 * i + 2] < z0) z0 = X[3 * i + 2];
        if (x[3 * i + 2] < zmin) zmin = x[3 * i + 2];
    }
    for (i = 0; i < nbar; i++) {
        int up = -1;   /* the next particle above i in its column */
        for (j = 0; j < nbar; j++)
            if (j != i && fabs(X[3 * j] - X[3 * i]) < 1e-9 && fabs(X[3 * j + 1] - X[3 * i + 1]) < 1e-9
                && X[3 * j + 2] > X[3 * i + 2] && (up < 0 || X[3 * j + 2] < X[3 * up + 2]))
                up = j;
        if (up >= 0) {
            (*pairs)++;
            if (x[3 * up + 2] - x[3 * i + 2] <= 0.0) (*inverted)++;
            if (X[3 * up + 2] - X[3 * i + 2] < h) h = X[3 * up + 2] - X[3 * i + 2];
        }
        if (fabs(X[3 * i + 2] - z0) < 1e-9 && x[3 * i + 2] > zf) zf = x[3 * i + 2];
    }
    *face = (zf - zmin) / h;
}

/* The default semi-Lagrangian integration (one-point NSNI with the gradient
 * stabilization on stress points) on the NR 3 bar at NMAP's supports (scale 2.0), against
 * the manual's SNNI on the same case.  Measured (VALIDATION.md 4c): NSNI 65 of 702 column
 * pairs inverted, face layer 0.95 spacings, height 1.687 cm, face radius 0.734 cm,
 * energy balance 8.4e-4, stabilization work 7.0 % of the internal work; SNNI 96 pairs
 * inverted, face 1.46 spacings, height 1.644 cm, face radius 0.818 cm.  The issue's
 * targets for order (<= 1 %), height (1 %), radius (3 %) and stabilization work (2 %)
 * are NOT met at this resolution.  What is asserted: the run finishes, the energy balance
 * holds to 1e-3 with the stabilization work in it, the face layer stays within 1.5
 * spacings of the lowest particle (SNNI: 1.46), the column inversions are at most 3/4 of
 * SNNI's, and a bar particle never enters the plate. */
NM_TEST(taylor_bar_semilag_default_integration_keeps_more_order)
{
    char dir[512], cdir[600], disp[1200];
    int pass, inv[2] = {0, 0}, pairs[2] = {0, 0};
    double face[2] = {0, 0}, H[2] = {0, 0}, R[2] = {0, 0}, gap[2] = {0, 0}, bal[2] = {0, 0}, share[2] = {0, 0};
    snprintf(dir, sizeof dir, "%s/taylor_nsni3", nm_test_tmpdir);
    nm_test_system("rm -rf %s", dir);
    CHECK(nm_test_system("sh examples/taylor_bar/make_case.sh 3 %s %s 2.0 > %s.log 2>&1", dir, nm_test_nmap, dir) == 0,
          "make_case.sh failed (see %s.log)", dir);
    snprintf(cdir, sizeof cdir, "%s/case", dir);
    for (pass = 0; pass < 2; pass++) {
        nm_case cs;
        nm_run_options ro;
        nm_run_report rep;
        nm_case_options opt = {0, 0, 0, 0, 0.0};
        double *X, *x;
        int n, nbar = 0, i;
        opt.integration = pass == 0 ? NM_INTEG_DEFAULT : NM_INTEG_SNNI7;
        if (nm_case_load(cdir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
        if (nm_case_discretize(&cs, &opt) != NM_OK) { CHECK(0, "discretize: %s", nm_errmsg()); nm_case_free(&cs); return; }
        n = cs.mdl.n;
        for (i = 0; i < n; i++) if (cs.mdl.body[i] == 0) nbar = i + 1;
        X = malloc(3 * (size_t)n * sizeof(double));
        x = calloc(3 * (size_t)n, sizeof(double));
        memcpy(X, cs.mdl.X, 3 * (size_t)n * sizeof(double));
        memset(&ro, 0, sizeof ro);
        snprintf(ro.outdir, sizeof ro.outdir, "%s/out%d", cdir, pass);
        ro.dt = cs.ctl.tims[2] < 0.9 * cs.dt.dt_crit ? cs.ctl.tims[2] : 0.9 * cs.dt.dt_crit;
        ro.blowup_error = 0.5;
        ro.integration = opt.integration;
        CHECK(nm_run(&cs, &ro, &rep) == NM_OK, "run %d: %s", pass, nm_errmsg());
        CHECK(fabs(rep.final_time - 4.5e-5) < 1e-12, "final time %.9g", rep.final_time);
        snprintf(disp, sizeof disp, "%s/DISP_%03d.OUT", ro.outdir, rep.steps);
        CHECK(bar_geometry(disp, X, n, nbar, &H[pass], &R[pass], &gap[pass]) == 0, "cannot read %s", disp);
        {   /* final positions for the column measure */
            FILE *f = fopen(disp, "r");
            char line[512];
            if (f && fgets(line, sizeof line, f))
                while (fgets(line, sizeof line, f)) {
                    int id;
                    double p[3];
                    if (sscanf(line, "%d %lf %lf %lf", &id, &p[0], &p[1], &p[2]) == 4 && id >= 1 && id <= n)
                        memcpy(x + 3 * (id - 1), p, sizeof p);
                }
            if (f) fclose(f);
        }
        column_order(X, x, nbar, &pairs[pass], &inv[pass], &face[pass]);
        bal[pass] = rep.max_energy_error;
        share[pass] = rep.energy.stabilization / fabs(rep.energy.internal);
        free(X);
        free(x);
        nm_case_free(&cs);
    }
    fprintf(stderr, "  Taylor bar NR 3, scale 2.0: NSNI %d of %d column pairs inverted, face %.2f spacings, height "
            "%.4f cm, face radius %.4f cm, balance %.3g, stabilization %.2f %%; SNNI %d inverted, face %.2f, height "
            "%.4f cm, face radius %.4f cm, balance %.3g\n", inv[0], pairs[0], face[0], 100 * H[0], 100 * R[0], bal[0],
            100 * share[0], inv[1], face[1], 100 * H[1], 100 * R[1], bal[1]);
    CHECK(pairs[0] == 702 && pairs[1] == 702, "column pairs %d / %d", pairs[0], pairs[1]);
    CHECK(bal[0] < 1e-3, "energy balance with the stabilization %.3g", bal[0]);
    CHECK(face[0] <= 1.5, "face layer %.3g spacings above the lowest bar particle", face[0]);
    CHECK(4 * inv[0] <= 3 * inv[1], "NSNI column inversions %d vs SNNI's %d", inv[0], inv[1]);
    CHECK(gap[0] > 0.0, "a bar particle entered the plate (gap %.3g m)", gap[0]);
}
