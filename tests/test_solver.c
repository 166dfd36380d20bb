/* test_solver.c - the explicit solver end to end: cases are built with `nmap prepro`
 * from small .shape files, then run in-process (src/case.h, src/run.h) or through the
 * command line.  Tolerances are stated where they are set and why. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "case.h"
#include "error.h"
#include "harness.h"
#include "support.h"
#include "run.h"
#include "solver.h"
#include "verify_bar.h"

/* A control file for one elastic body; fields filled by the caller. */
static void write_control(const char *path, int nnode, double E, double nu, double rho, double damp,
                          double tend, double dt, const char *vel, int lgrav, const char *gdir,
                          const char *fcurve, const char *dcurve, int ioutfreq)
{
    char text[4096];
    snprintf(text, sizeof text,
             "* RKPM Parameter\n# NORDER ISPLINE IDILA CMESH\n1 4 1 H\n# DCJP\n0.5 0.5 0.5\n"
             "* Logical Parameters\n0 0 %d 0 1 0 0\n200\n"
             "* Output Control\n%d 1 1 0 0 0 0 0\n"
             "* Node Group Definition\n1\n1 1 1 %d 1\n"
             "* Body Set\n1\n1 1 1.01 0.0\n"
             "* Material Set\n1\n1 1 1\n1 %.17g %.17g %.17g %.17g\n"
             "* Time Integration\n0.0 %.17g %.17g\n0.5\n%s\n%s\n%s\n"
             "* Initial Displacement\n0\n"
             "* Initial Velocity\n%s\n"
             "* End\n",
             lgrav, ioutfreq, nnode, E, nu, rho, damp, tend, dt, fcurve, dcurve, gdir, vel);
    nm_test_write_file(path, text);
}


/* The manual's wave bar over one period 4L/c (about 1.0e-4 s) at dt = 2e-8.
 * Tolerances: the free-end displacement history must be within 3 % (relative L2) of the
 * exact d'Alembert solution; the RK/SCNI bar at 0.02 spacing resolves the triangle wave
 * well but rounds its corners (measured 1.4 %, VALIDATION.md).  With GAMMA = 0.5 the
 * energy balance must hold to 1e-3 over the whole run (measured about 2e-4). */
NM_TEST(wave_bar_matches_dalembert_and_conserves_energy)
{
    char ctl[512], dir[512];
    nm_case cs;
    nm_run_options ro;
    nm_run_report rep;
    nm_barcheck bar;
    double eu[2], ev[2];
    snprintf(ctl, sizeof ctl, "%s/wave_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 1004, 29.0e6, 0.0, 0.73395e-3, 0.0, 1.0e-4, 2.0e-8, "1\n1 1 1000 0 0", 0, "0 0 0",
                  "0 0", "0 0", 1000000);
    /* group 1 covers every node here; the fixed nodes get no velocity (fixed dofs start at rest) */
    CHECK(nm_test_make_case("wave", "box 0 0 0 5 0.02 0.02 251 2 2\nfix x=5 xyz\n", ctl, dir, sizeof dir) == 0,
          "prepro failed (see %s/wave.prepro.log)", nm_test_tmpdir);
    if (nm_test_load_case(dir, &cs) != NM_OK) {
        CHECK(0, "case: %s", nm_errmsg());
        return;
    }
    memset(&ro, 0, sizeof ro);
    snprintf(ro.outdir, sizeof ro.outdir, "%s/out", dir);
    ro.dt = 2.0e-8;
    ro.blowup_error = 0.5;
    CHECK(nm_barcheck_init(&bar, &cs, NULL) == NM_OK, "%s", nm_errmsg());
    ro.bar = &bar;
    CHECK(nm_run(&cs, &ro, &rep) == NM_OK, "%s", nm_errmsg());
    nm_barcheck_errors(&bar, eu, ev);
    CHECK(rep.steps == 5000, "steps %d", rep.steps);
    CHECK(eu[0] < 0.03, "free-end displacement L2 error %.4g", eu[0]);
    CHECK(eu[1] < 0.05, "mid-point displacement L2 error %.4g", eu[1]);
    CHECK(rep.max_energy_error < 1e-3, "energy balance error %.3g", rep.max_energy_error);
    {   /* the Lanczos estimate of 2/omega_max against spacing / bar wave speed (the lumped
         * linear-element value, which the manual's 1.27-spacing support reproduces):
         * measured 1.00611e-7 against 1.00615e-7 */
        double c = sqrt(29.0e6 / 0.73395e-3), hc = 0.02 / c;
        printf("  wave bar stable step %.6g (%d Lanczos steps), spacing/c %.6g\n", cs.dt.dt_crit, cs.dt.iterations, hc);
        CHECK(fabs(cs.dt.dt_crit / hc - 1.0) < 1e-3, "stable step %.6g, spacing/c %.6g", cs.dt.dt_crit, hc);
    }
    nm_barcheck_free(&bar);
    nm_case_free(&cs);
}

/* Run the same case twice through the command line: every output file byte-identical. */
NM_TEST(same_case_twice_gives_identical_bytes)
{
    char ctl[512], dir[512];
    int rc;
    snprintf(ctl, sizeof ctl, "%s/det_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 180, 1.0e9, 0.25, 1000.0, 0.0, 2.0e-5, 1.0e-6, "1\n1 1 1.0 -0.5 2.0", 0, "0 0 0",
                  "0 0", "0 0", 5);
    CHECK(nm_test_make_case("det", "box 0 0 0 1 0.5 0.4 6 6 5\njitter 0.2 7\nfix x=0 xyz\n", ctl, dir, sizeof dir) == 0,
          "prepro failed");
    rc = nm_test_run_twice(dir, "", dir, "DISP_");
    CHECK(rc == 0, "%s in %s", rc < 0 ? "a run failed (see twice1.log)" : "outputs of two identical runs differ", dir);
}

/* Linear patch test through the whole pipeline (jittered lattice, NMAP-C's own Voronoi
 * cells, SCNI): for d_I = A X_I the gathered deformation gradient is I + A at every node,
 * boundary nodes included, to round-off. */
NM_TEST(scni_pipeline_patch_test_on_jittered_block)
{
    char ctl[512], dir[512];
    nm_case cs;
    const double A[9] = {0.01, 0.002, -0.003, 0.004, -0.02, 0.001, 0.0025, -0.0015, 0.015};
    double worst = 0.0;
    int L, k, i, j;
    snprintf(ctl, sizeof ctl, "%s/patch_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 392, 1.0e9, 0.25, 1000.0, 0.0, 1.0e-5, 1.0e-6, "0", 0, "0 0 0", "0 0", "0 0", 5);
    CHECK(nm_test_make_case("patch", "box 0 0 0 1 0.8 0.6 8 7 7\njitter 0.3 11\n", ctl, dir, sizeof dir) == 0,
          "prepro failed");
    if (nm_test_load_case(dir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    for (L = 0; L < cs.mdl.n; L++) {
        double G[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
        for (k = cs.sm.nb.off[L]; k < cs.sm.nb.off[L + 1]; k++) {
            const double *X = cs.mdl.X + 3 * cs.sm.nb.idx[k], *g = cs.sm.grad + 3 * k;
            for (i = 0; i < 3; i++) {
                double di = A[3 * i] * X[0] + A[3 * i + 1] * X[1] + A[3 * i + 2] * X[2];
                for (j = 0; j < 3; j++) G[3 * i + j] += di * g[j];
            }
        }
        for (i = 0; i < 9; i++)
            if (fabs(G[i] - A[i]) > worst) worst = fabs(G[i] - A[i]);
    }
    CHECK(worst < 1e-12, "largest error of the smoothed gradient of a linear field: %.3g", worst);
    nm_case_free(&cs);
}

/* Stability at the estimated step: a jittered block with random initial velocities (all
 * modes excited) stays bounded at 0.9 dt_crit - the total KE + internal work never exceeds
 * 2 KE0 in 2000 steps (the central difference's energy oscillates near omega dt = 2 but does
 * not grow) - and grows without bound at 1.5 dt_crit (beyond 1e6 KE0 or non-finite). */
NM_TEST(stable_step_estimate_separates_stable_from_unstable)
{
    char ctl[512], dir[512];
    nm_case cs;
    nm_solver s;
    int i, k, rc = NM_OK;
    unsigned long seed = 99;
    snprintf(ctl, sizeof ctl, "%s/stab_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 216, 2.0e11, 0.3, 7800.0, 0.0, 1.0, 1.0, "0", 0, "0 0 0", "0 0", "0 0", 5);
    CHECK(nm_test_make_case("stab", "box 0 0 0 0.05 0.05 0.05 6 6 6\njitter 0.25 3\n", ctl, dir, sizeof dir) == 0,
          "prepro failed");
    if (nm_test_load_case(dir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    for (i = 0; i < 2; i++) {
        double factor = i == 0 ? 0.9 : 1.5, ke0 = 0.0, peak = 0.0;
        CHECK(nm_solver_init(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, factor * cs.dt.dt_crit, NM_BC_COEFFICIENT) == NM_OK,
              "%s", nm_errmsg());
        for (k = 0; k < 3 * s.n; k++) {
            seed = seed * 1103515245UL + 12345UL;
            s.v[k] = (double)((seed >> 16) & 0x7fff) / 32768.0 - 0.5;
            ke0 += 0.5 * cs.mdl.mass[k / 3] * s.v[k] * s.v[k];
        }
        s.en.kinetic0 = s.en.kinetic = ke0;
        nm_clear_error();
        rc = NM_OK;
        for (k = 0; k < 2000 && rc == NM_OK; k++) {
            double total;
            rc = nm_solver_step(&s);
            total = s.en.kinetic + s.en.internal;
            if (!(total == total) || total > 1e6 * ke0) rc = NM_ERR;
            else if (total > peak) peak = total;
        }
        if (i == 0) CHECK(rc == NM_OK && peak < 2.0 * ke0, "0.9 dt_crit: rc %d, peak energy %.3g KE0 after %d steps",
                          rc, peak / ke0, k);
        else CHECK(rc != NM_OK, "1.5 dt_crit ran %d steps without blowing up (peak %.3g KE0)", k, peak / ke0);
        nm_solver_free(&s);
    }
    nm_case_free(&cs);
}

/* Gravity (LGRAV = 1, F = -m G_DIR) on a free block: every node accelerates uniformly,
 * v = -G_DIR t, with no strain. */
NM_TEST(gravity_accelerates_a_free_block_uniformly)
{
    char ctl[512], dir[512], out[600];
    nm_case cs;
    nm_run_options ro;
    nm_run_report rep;
    snprintf(ctl, sizeof ctl, "%s/grav_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 64, 1.0e9, 0.25, 1000.0, 0.0, 1.0e-3, 1.0e-5, "0", 1, "0 0 9.81", "0 0", "0 0", 1000);
    CHECK(nm_test_make_case("grav", "box 0 0 0 1 1 1 4 4 4\n", ctl, dir, sizeof dir) == 0, "prepro failed");
    if (nm_test_load_case(dir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    memset(&ro, 0, sizeof ro);
    snprintf(out, sizeof out, "%s/out", dir);
    snprintf(ro.outdir, sizeof ro.outdir, "%s", out);
    ro.dt = 1.0e-5;
    ro.blowup_error = 0.5;
    CHECK(nm_run(&cs, &ro, &rep) == NM_OK, "%s", nm_errmsg());
    /* the external work equals the kinetic energy gained: M g^2 t^2 / 2 */
    {
        double M = 0.0, t = 1.0e-3;
        int i;
        for (i = 0; i < cs.mdl.n; i++) M += cs.mdl.mass[i];
        CHECK_NEAR(rep.energy.kinetic, 0.5 * M * 9.81 * 9.81 * t * t, 1e-9);
        CHECK_NEAR(rep.energy.external, rep.energy.kinetic, 1e-9);
        CHECK(fabs(rep.energy.internal) < 1e-12 * rep.energy.kinetic, "internal work %.3g", rep.energy.internal);
    }
    nm_case_free(&cs);
}

/* Mass-proportional damping DAMP on a block in uniform motion: the speed decays like
 * exp(-DAMP t) (to the scheme's O(dt^2)), and the ledger balances KE + W_damp = KE0. */
NM_TEST(mass_damping_decays_motion_and_balances_energy)
{
    char ctl[512], dir[512];
    nm_case cs;
    nm_solver s;
    double c = 50.0, dt = 1.0e-5, v0 = 2.0;
    int k;
    snprintf(ctl, sizeof ctl, "%s/damp_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 64, 1.0e9, 0.25, 1000.0, c, 0.02, dt, "1\n1 1 2.0 0 0", 0, "0 0 0", "0 0", "0 0", 100000);
    CHECK(nm_test_make_case("damp", "box 0 0 0 1 1 1 4 4 4\n", ctl, dir, sizeof dir) == 0, "prepro failed");
    if (nm_test_load_case(dir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    CHECK(nm_solver_init(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, dt, NM_BC_COEFFICIENT) == NM_OK, "%s", nm_errmsg());
    for (k = 0; k < 2000; k++) CHECK(nm_solver_step(&s) == NM_OK, "%s", nm_errmsg());
    CHECK(fabs(s.v[0] / v0 - exp(-c * s.t)) < 1e-4, "v/v0 = %.9g, exp(-ct) = %.9g", s.v[0] / v0, exp(-c * s.t));
    CHECK(s.en.error < 1e-4, "energy balance error %.3g (KE %.6g, damping %.6g, KE0 %.6g)", s.en.error,
          s.en.kinetic, s.en.damping, s.en.kinetic0);
    nm_solver_free(&s);
    nm_case_free(&cs);
}

/* Prescribed total displacement reached in equal increments, scaled by DCURVE: the
 * prescribed coefficients equal ubar * (DCURVE(2)-DCURVE(1)) * n/N at every step. */
NM_TEST(prescribed_displacement_in_equal_increments)
{
    char ctl[512], dir[512];
    nm_case cs;
    nm_solver s;
    int k, i, N, bad = 0;
    snprintf(ctl, sizeof ctl, "%s/disp_ctl.dat", nm_test_tmpdir);
    write_control(ctl, 80, 1.0e9, 0.25, 1000.0, 0.0, 1.0e-3, 1.0e-5, "0", 0, "0 0 0", "0 0", "0 2", 100000);
    CHECK(nm_test_make_case("disp", "box 0 0 0 2 0.5 0.5 5 4 4\nfix x=0 xyz\ndisp x=2 x 0.01\n", ctl, dir, sizeof dir) == 0,
          "prepro failed");
    if (nm_test_load_case(dir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    CHECK(cs.mdl.nprescribed == 16, "prescribed nodes %d", cs.mdl.nprescribed);
    CHECK(nm_solver_init(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, 1.0e-5, NM_BC_COEFFICIENT) == NM_OK, "%s", nm_errmsg());
    N = s.nstep;
    CHECK(N == 100, "steps %d", N);
    for (k = 1; k <= N; k++) {
        CHECK(nm_solver_step(&s) == NM_OK, "%s", nm_errmsg());
        for (i = 0; i < 3 * s.n; i++)
            if (cs.mdl.dof[i] == NM_DOF_PRESCRIBED && fabs(s.d[i] - 0.02 * k / N) > 1e-15) bad++;
    }
    CHECK(bad == 0, "%d prescribed values off the equal-increment path", bad);
    CHECK(s.en.external > 0.0 && s.en.error < 1e-2, "reaction work %.3g, energy error %.3g", s.en.external, s.en.error);
    nm_solver_free(&s);
    nm_case_free(&cs);
}
