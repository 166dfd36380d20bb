/* test_cortuf.c - a reduced CorTuf thin-panel perforation (the manual's chapter 6, Tables 6
 * and 7; issue 9 item 5): the case examples/cortuf_panel/make_case.sh writes, at N = 6
 * (h = 2.117 mm: 123 sphere particles, 7 layers through the 12.7 mm panel) on a small
 * 4 x 4 cm panel (in-plane spacing 1.5 h, fixed on its four edge faces: 1,372 panel
 * particles), semi-Lagrangian NSNI with level-set kernel contact, the S2 steel sphere (J2,
 * Table 6) at 114.91 m/s into multiscale AFC (type 5), the first 60 us of the impact.
 *
 * What it asserts: the run completes to 60 us with the energy balance it prints (largest
 * error below 1e-2), every shear damage (DISP column 5) and tension damage (column 10) of
 * every output step lies in [0, 1], both reach 1 under the projectile, and the
 * projectile's mass-weighted velocity never exceeds the impact velocity; and
 * examples/cortuf_panel/ledger.sh, run on its outputs, agrees with DISP and history.csv.
 * What it does not assert, because the code does not do it (VALIDATION.md 4d): that the
 * projectile perforates with a positive exit velocity.  Here the sphere is stopped within
 * about 20 us and moves back (-6.7 m/s at 60 us; on the full panel -22 to -26 m/s at
 * 100 us at N = 4 and 6), while the panel ahead of it fails in tension and is pushed out
 * at about 70 m/s.  Measured: energy balance 1.9e-4 (largest), 13 s of CPU.  Session 9
 * (midm_ligament=bounded, the default): -17.5 m/s at 60 us, panel at 60 m/s, energy
 * balance 1.3e-4, 17 s of CPU; full panel N = 4 -33.4 m/s from 120 us to 400 us.  What stops the
 * sphere (session 9 diagnostic, VALIDATION.md 4d): with kernel contact every stabilization,
 * material, boundary and sphere variant tried stops it (the penalty contact along the centre
 * line let it move on at 19 m/s until its run blew up at 90 us); no defect was found to fix.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "case.h"
#include "error.h"
#include "run.h"

/* One ASCII DISP file: the projectile's (nodes 1..nsph, masses m) mass-weighted mean
 * x-velocity in *v, and the range of columns 5 and 10 over every node in dmin, dmax
 * (dmin[0], dmax[0] shear; [1] tension).  Returns the node count read, -1 on failure. */
static int read_disp(const char *path, const double *m, int n, int nsph, double *v, double dmin[2], double dmax[2])
{
    FILE *f = fopen(path, "r");
    char line[1024];
    int cnt = 0;
    double mv = 0.0, ms = 0.0;
    if (!f) return -1;
    if (!fgets(line, sizeof line, f)) { fclose(f); return -1; }
    dmin[0] = dmin[1] = HUGE_VAL;
    dmax[0] = dmax[1] = -HUGE_VAL;
    while (fgets(line, sizeof line, f)) {
        int id, idid;
        double x, y, z, ds, vx, vy, vz, dt;
        if (sscanf(line, "%d %lf %lf %lf %lf %d %lf %lf %lf %lf", &id, &x, &y, &z, &ds, &idid, &vx, &vy, &vz, &dt) != 10
            || id < 1 || id > n) { fclose(f); return -1; }
        if (id <= nsph) { mv += m[id - 1] * vx; ms += m[id - 1]; }
        if (ds < dmin[0]) dmin[0] = ds;
        if (ds > dmax[0]) dmax[0] = ds;
        if (dt < dmin[1]) dmin[1] = dt;
        if (dt > dmax[1]) dmax[1] = dt;
        cnt++;
    }
    fclose(f);
    *v = ms > 0.0 ? mv / ms : 0.0;
    return cnt;
}

/* examples/cortuf_panel/ledger.sh on the run's outputs: its last row's projectile velocity
 * is read_disp's v, and its two bodies' kinetic energies add up to history.csv's (both to
 * the 4 digits it prints; VALIDATION.md 4d, "what stops the sphere", uses its columns). */
static void check_ledger(const char *outdir, const char *dir, double v)
{
    char path[1200], line[512];
    double t = 0.0, vp = 0.0, ks = 0.0, kp = 0.0, el = 0.0, vm = 0.0, kin = 0.0;
    int step = -1, rows = 0;
    FILE *f;
    snprintf(path, sizeof path, "%s/ledger.txt", dir);
    CHECK(nm_test_system("sh examples/cortuf_panel/ledger.sh %s 123 > %s 2>&1", outdir, path) == 0, "ledger.sh failed");
    f = fopen(path, "r");
    if (!f) { CHECK(0, "no %s", path); return; }
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "%d %lf %lf %lf %lf %lf %lf %lf", &step, &t, &vp, &ks, &kp, &el, &vm, &kin) == 8) rows++;
    fclose(f);
    fprintf(stderr, "  ledger.sh: %d rows, last t %.4g us: projectile %.4g m/s, kinetic %.4g + %.4g J (history %.4g J), "
            "projectile elastic %.4g J\n", rows, t, vp, ks, kp, kin, el);
    CHECK(rows == 7, "ledger rows %d", rows);
    CHECK(fabs(vp - v) <= 1e-3 * fabs(v) + 1e-9, "ledger velocity %.6g, DISP %.6g", vp, v);
    CHECK(fabs(ks + kp - kin) <= 1e-3 * kin, "ledger kinetic %.6g + %.6g against history's %.6g", ks, kp, kin);
    CHECK(el >= 0.0 && ks >= 0.0 && kp > 0.0, "ledger energies %g %g %g", el, ks, kp);
}

NM_TEST(cortuf_reduced_panel_impact)
{
    char dir[512], cdir[600], disp[1200];
    nm_case cs;
    nm_run_options ro;
    nm_run_report rep;
    double *m, v = 0.0, vmax = -HUGE_VAL, dlo[2] = {HUGE_VAL, HUGE_VAL}, dhi[2] = {-HUGE_VAL, -HUGE_VAL};
    int n, nsph = 0, i, k, nout = 0, freq;
    snprintf(dir, sizeof dir, "%s/cortuf6", nm_test_tmpdir);
    nm_test_system("rm -rf %s", dir);
    CHECK(nm_test_system("IOUTFREQ=50 sh examples/cortuf_panel/make_case.sh 6 %s %s 1.5 0.04 6.0E-05 > %s.log 2>&1",
                         dir, nm_test_nmap, dir) == 0, "make_case.sh failed (see %s.log)", dir);
    snprintf(cdir, sizeof cdir, "%s/case", dir);
    if (nm_case_load(cdir, &cs) != NM_OK) { CHECK(0, "case: %s", nm_errmsg()); return; }
    {
        nm_case_options opt = {0, 0, 0, 0, 0.0};
        if (nm_case_discretize(&cs, &opt) != NM_OK) { CHECK(0, "discretize: %s", nm_errmsg()); nm_case_free(&cs); return; }
    }
    n = cs.mdl.n;
    for (i = 0; i < n; i++) if (cs.mdl.body[i] == 0) nsph = i + 1;
    CHECK(nsph == 123 && n == 1495, "nodes %d, projectile %d", n, nsph);
    m = malloc((size_t)n * sizeof(double));
    for (i = 0; i < n; i++) m[i] = cs.mdl.vol[i] * cs.mats[cs.mdl.mat[i]].rho;
    memset(&ro, 0, sizeof ro);
    snprintf(ro.outdir, sizeof ro.outdir, "%s/out", cdir);
    ro.dt = cs.ctl.tims[2] < 0.9 * cs.dt.dt_crit ? cs.ctl.tims[2] : 0.9 * cs.dt.dt_crit;
    ro.blowup_error = 0.5;
    CHECK(nm_run(&cs, &ro, &rep) == NM_OK, "run: %s", nm_errmsg());
    CHECK(fabs(rep.final_time - 6.0e-5) < 1e-12, "final time %.9g", rep.final_time);
    CHECK(rep.max_energy_error < 1e-2, "energy balance %.3g (largest)", rep.max_energy_error);
    freq = cs.ctl.ioutfreq;
    for (k = 0;; k = k + freq < rep.steps ? k + freq : rep.steps) {   /* every output step and the last */
        double lo[2] = {0.0, 0.0}, hi[2] = {0.0, 0.0};
        snprintf(disp, sizeof disp, "%s/DISP_%03d.OUT", ro.outdir, k);
        CHECK(read_disp(disp, m, n, nsph, &v, lo, hi) == n, "cannot read %s", disp);
        for (i = 0; i < 2; i++) {
            if (lo[i] < dlo[i]) dlo[i] = lo[i];
            if (hi[i] > dhi[i]) dhi[i] = hi[i];
        }
        if (v > vmax) vmax = v;
        nout++;
        if (k == rep.steps) break;
    }
    fprintf(stderr, "  CorTuf N 6 on a 4 cm panel: %d steps to %.3g s, %d outputs, projectile at %.4g m/s, shear damage "
            "[%g, %g], tension damage [%g, %g], energy balance %.3g (largest %.3g), %.1f s\n", rep.steps,
            rep.final_time, nout, v, dlo[0], dhi[0], dlo[1], dhi[1], rep.energy.error, rep.max_energy_error, rep.wall);
    CHECK(nout >= 3, "output steps %d", nout);
    CHECK(dlo[0] >= 0.0 && dhi[0] <= 1.0, "shear damage out of [0, 1]: [%g, %g]", dlo[0], dhi[0]);
    CHECK(dlo[1] >= 0.0 && dhi[1] <= 1.0, "tension damage out of [0, 1]: [%g, %g]", dlo[1], dhi[1]);
    CHECK(dhi[0] == 1.0 && dhi[1] == 1.0, "damage under the projectile: shear %g, tension %g", dhi[0], dhi[1]);
    CHECK(vmax <= 114.91 * (1.0 + 1e-12), "the projectile sped up: %.9g m/s", vmax);
    CHECK(v < 114.91, "final projectile velocity %.6g m/s", v);
    check_ledger(ro.outdir, dir, v);
    free(m);
    nm_case_free(&cs);
}
