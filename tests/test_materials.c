/* test_materials.c - single-point tests of the Drucker-Prager (type 2) and AFC (types 4,
 * 5) models through the material-point driver (src/materials/driver.c), against the
 * closed forms of docs/physics.md sections 1-3 written out here independently of the
 * model files; the parameter tables and their checks; objectivity of every model; the
 * `nmap material` command. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "control.h"
#include "error.h"
#include "material.h"
#include "mem.h"
#include "materials/afc.h"
#include "materials/driver.h"

#define CHECK_REL(a, b, tol) do { double ra_ = (a), rb_ = (b); \
        CHECK(fabs(ra_ - rb_) <= (tol) * fabs(rb_), "%s = %.17g, expected %.17g (rel tol %g)", \
              #a, ra_, rb_, (double)(tol)); } while (0)

/* ---- parameter sets ---- */
/* the CorTuf deck (manual Figure 42), psi units with CONVERT = 6892.7 */
static const double CORTUF[27] = {
    0.26770E+07, 0.14741E+06, 0.13179E+06, 0.12500E-01, 0.10382E+00, 0.11500E+06, 0.20000E+00,
    0.40000E+01, 0.10000E+04, 0.25000E+05, 0.78100E-02, 0.11486E+07, -0.42360E+07, 0.27137E+08,
    0.11307E+08, 0.24863E+00, 0.27991E-05, 0.11959E-04, 0.62500E+00, 0.17700E+22, 0.10000E+01,
    0.22674E+04, 0.00010E+00, 0.12000E+04, 1, 1, 0.68927E+04 };
/* E NU B XH XK A BB RHO DAMP */
static const double DP_SOIL[9] = { 0.168E+08, 0.4, 0.0748, 0.0, 0.264E+06, 0.1, 50.0, 2300.0, 0.01 };
static const double DP_HARD[9] = { 100e6, 0.25, 0.15, 20e6, 1e5, 0.02, 30.0, 2000.0, 0.0 };
static const double ELASTIC[4] = { 30e9, 0.2, 2400.0, 0.0 };
static const double J2ISO[9] = { 200e9, 0.3, 0.5, 5e9, 0.3e9, 1.0, 1e-12, 7800, 0 };

static int make(nm_material *m, int type, const double *p, int np)
{
    char err[512] = "";
    int rc = nm_material_init(m, nm_material_class_of(type), 1, p, np, err, (int)sizeof err);
    if (rc != NM_OK) fprintf(stderr, "  setup: %s\n", err);
    return rc;
}

static void opt(nm_material *m, const char *name, const char *value)
{
    char err[256] = "";
    if (nm_material_set_option(m, name, value, err, (int)sizeof err) != NM_OK)
        fprintf(stderr, "  option: %s\n", err);
}

/* ---- rows of a run ---- */
#define MAXROWS 20000
typedef struct { int n; nm_mp_row *r; } rows;

static int keep(const nm_mp_row *row, void *user)
{
    rows *rs = user;
    if (rs->n < MAXROWS) rs->r[rs->n++] = *row;
    return 0;
}

static int run(const nm_material *m, const nm_mp_path *pa, rows *rs)
{
    char err[512] = "";
    int rc;
    rs->n = 0;
    if (!rs->r) rs->r = nm_alloc(MAXROWS, sizeof *rs->r, "test rows");
    rc = nm_mp_run(m, pa, keep, rs, err, (int)sizeof err);
    if (rc != NM_OK) fprintf(stderr, "  run: %s\n", err);
    return rc;
}

static nm_mp_path path_of(int type, double target, int steps)
{
    nm_mp_path pa;
    memset(&pa, 0, sizeof pa);
    pa.type = type;
    pa.ntarget = 1;
    pa.target[0] = target;
    pa.steps = steps;
    pa.rate = 1.0;
    pa.h = 0.01;
    pa.rot_axis[0] = pa.rot_axis[1] = pa.rot_axis[2] = 1.0;
    return pa;
}

/* one update from zero stress with increment d */
static void one_step(const nm_material *m, const double d[6], double sig[6], double *hist)
{
    nm_matctx ctx;
    int i;
    ctx.dt = 1e-3; ctx.J = exp(d[0] + d[1] + d[2]); ctx.h = 0.01; ctx.Q = NULL;
    for (i = 0; i < 6; i++) sig[i] = 0.0;
    m->cls->init_history(m, hist);
    m->cls->update(m, &ctx, d, sig, hist);
}

/* ======================================================== tables and checks */

NM_TEST(materials_tables_follow_the_manual)
{
    static const char *const afc[27] = { "G", "C1", "C2", "C3", "C4", "C5", "Q1", "Q2", "PMIN",
        "C6", "C7", "C", "D", "S", "C9", "C10", "D1", "AN", "TXETXCR", "PRECRIT", "HMIN", "RHO",
        "DAMP", "Fc", "IDAM", "IFAIL", "CONVERT" };
    static const char *const dp[9] = { "E", "NU", "B", "XH", "XK", "A", "BB", "RHO", "DAMP" };
    int t, j, counts[6] = { 0, 4, 9, 9, 27, 27 };
    for (t = 1; t <= 5; t++) {
        const nm_material_class *cls = nm_material_class_of(t);
        CHECK(cls && cls->type == t && cls->nparam == counts[t], "type %d", t);
        CHECK(nm_material_param_count(t) == counts[t], "count %d", t);
    }
    for (j = 0; j < 27; j++) {
        CHECK(strcmp(nm_mat_afc_multi.param[j].name, afc[j]) == 0, "AFC %d: %s", j, nm_mat_afc_multi.param[j].name);
        CHECK(strcmp(nm_material_param_name(4, j), afc[j]) == 0, "AFC name %d", j);
    }
    for (j = 0; j < 9; j++) CHECK(strcmp(nm_material_param_name(2, j), dp[j]) == 0, "DP %d", j);
    CHECK(nm_mat_afc_macro.param[16].unit == NM_PU_INV_STRESS && nm_mat_afc_macro.param[17].unit == NM_PU_INV_STRESS,
          "D1 and AN are inverse pressures");
    CHECK(nm_mat_afc_macro.hist_damage_shear >= 0 && nm_mat_afc_macro.hist_damage_tension == -1, "type 4 damage");
    CHECK(nm_mat_afc_multi.hist_damage_shear >= 0 && nm_mat_afc_multi.hist_damage_tension >= 0, "type 5 damages");
    CHECK(nm_mat_drucker_prager.hist_damage_shear >= 0, "DP damage column");
}

/* CONVERT: stresses multiplied, inverse pressures divided (Table 7 from the deck) */
NM_TEST(afc_convert_gives_table7)
{
    nm_material m;
    const nm_afc_const *c = &m.k.afc;
    double cv = CORTUF[26];
    if (make(&m, 5, CORTUF, 27) != NM_OK) { CHECK(0, "CorTuf deck refused"); return; }
    CHECK_REL(c->G, 0.2677e7 * cv, 1e-15);
    CHECK_REL(c->C1, 0.14741e6 * cv, 1e-15);
    CHECK_REL(c->PMIN, 1000.0 * cv, 1e-15);
    CHECK_REL(c->D1, 0.27991e-5 / cv, 1e-15);
    CHECK_REL(c->AN, 0.11959e-4 / cv, 1e-15);
    CHECK_REL(c->Fc, 1200.0 * cv, 1e-15);
    CHECK(c->C3 == 0.0125 && c->C4 == 0.10382 && c->C7 == 0.00781 && c->psi0 == 0.625, "dimensionless kept");
    CHECK(m.rho == 2267.4, "RHO as given: %g", m.rho);
    /* Table 7 (which used 6894.757 Pa/psi): same to the 3e-4 of the two factors */
    CHECK_REL(c->G, 18.457e9, 4e-4);
    CHECK_REL(c->D1, 4.0597e-10, 4e-4);
    CHECK_REL(c->AN, 1.7345e-9, 4e-4);
    CHECK_REL(c->C9, 77.958e9, 4e-4);
    CHECK_REL(c->Ke, 172.37e6 / 0.00781, 4e-4);
}

NM_TEST(materials_wrong_parameter_count_is_refused)
{
    static nm_matset ms;
    nm_control c;
    nm_material *mats = NULL;
    int rc;
    memset(&c, 0, sizeof c);
    memset(&ms, 0, sizeof ms);
    strcpy(c.path, "NMAP_Input.dat");
    ms.id = 3; ms.type = NM_MAT_AFC_MULTI; ms.group = 1; ms.nparam = 26; ms.line = 30; ms.param_line = 33;
    memcpy(ms.param, CORTUF, sizeof CORTUF);
    c.nmat = 1; c.mat = &ms;
    nm_clear_error();
    rc = nm_materials_setup(&c, &mats);
    CHECK(rc == NM_ERR && !mats, "26 values accepted");
    CHECK(strstr(nm_errmsg(), "set 3") && strstr(nm_errmsg(), "expected 27") && strstr(nm_errmsg(), "found 26")
          && strstr(nm_errmsg(), "NMAP_Input.dat:33"), "message: %s", nm_errmsg());
    ms.nparam = 27;
    nm_clear_error();
    rc = nm_materials_setup(&c, &mats);
    CHECK(rc == NM_OK && mats, "deck refused: %s", nm_errmsg());
    nm_free(mats);
}

/* a list cut short in a control file: file:line, the set and the count */
NM_TEST(materials_short_list_in_a_control_file)
{
    char p[512], cmd[1400];
    nm_control c;
    nm_test_path(p, sizeof p, "short_afc.dat");
    snprintf(cmd, sizeof cmd, "sed 's/^0.62500E+00 0.17700E+22 .*$/0.62500E+00 0.17700E+22/' "
             "tests/data/manual/fig42_NMAP_Input.dat > %s", p);
    CHECK(nm_test_system("%s", cmd) == 0, "sed");
    memset(&c, 0, sizeof c);
    nm_clear_error();
    CHECK(nm_control_read(p, &c) == NM_ERR, "short AFC list accepted");
    CHECK(strstr(nm_errmsg(), "short_afc.dat:") && strstr(nm_errmsg(), "set 2") && strstr(nm_errmsg(), "27"),
          "message: %s", nm_errmsg());
    nm_control_free(&c);
}

/* out-of-range values: refused through a control file with file:line, set and name */
NM_TEST(materials_out_of_range_values_are_refused)
{
    char p[512], cmd[1400];
    nm_control c;
    nm_material m, *mats = NULL;
    double bad[27], dpb[9];
    char err[512] = "";
    nm_test_path(p, sizeof p, "bad_txe.dat");
    snprintf(cmd, sizeof cmd, "sed 's/^0.62500E+00 0.17700E+22/0.30000E+00 0.17700E+22/' "
             "tests/data/manual/fig42_NMAP_Input.dat > %s", p);
    CHECK(nm_test_system("%s", cmd) == 0, "sed");
    memset(&c, 0, sizeof c);
    CHECK(nm_control_read(p, &c) == NM_OK, "%s", nm_errmsg());
    nm_clear_error();
    CHECK(nm_materials_setup(&c, &mats) == NM_ERR && !mats, "TXETXCR = 0.3 accepted");
    CHECK(strstr(nm_errmsg(), "bad_txe.dat:40") && strstr(nm_errmsg(), "set 2") && strstr(nm_errmsg(), "TXETXCR"),
          "message: %s", nm_errmsg());
    nm_control_free(&c);
    memcpy(bad, CORTUF, sizeof bad);
    bad[24] = 2.0;
    CHECK(nm_material_init(&m, &nm_mat_afc_macro, 1, bad, 27, err, (int)sizeof err) == NM_ERR
          && strstr(err, "IDAM"), "IDAM = 2: %s", err);
    memcpy(bad, CORTUF, sizeof bad);
    bad[15] = 0.005;
    CHECK(nm_material_init(&m, &nm_mat_afc_macro, 1, bad, 27, err, (int)sizeof err) == NM_ERR
          && strstr(err, "C10"), "C10 < C7: %s", err);
    memcpy(dpb, DP_SOIL, sizeof dpb);
    dpb[2] = 0.8;
    CHECK(nm_material_init(&m, &nm_mat_drucker_prager, 1, dpb, 9, err, (int)sizeof err) == NM_ERR
          && strstr(err, "B"), "B = 0.8: %s", err);
    memcpy(dpb, DP_SOIL, sizeof dpb);
    dpb[1] = 0.55;
    CHECK(nm_material_init(&m, &nm_mat_drucker_prager, 1, dpb, 9, err, (int)sizeof err) == NM_ERR
          && strstr(err, "NU"), "NU = 0.55: %s", err);
    CHECK(make(&m, 2, DP_SOIL, 9) == NM_OK, "manual's soil line refused");
    CHECK(nm_material_set_option(&m, "dp_damage_law", "linear", err, (int)sizeof err) == NM_ERR
          && strstr(err, "threshold-exponential"), "bad option value: %s", err);
}

/* ======================================================== Drucker-Prager */

/* the test's own DP constants */
typedef struct { double G, K, B, XH, XK; } dpc;
static dpc dpc_of(const double *p)
{
    dpc c;
    c.G = p[0] / (2.0 * (1.0 + p[1]));
    c.K = p[0] / (3.0 * (1.0 - 2.0 * p[1]));
    c.B = p[2]; c.XH = p[3]; c.XK = p[4];
    return c;
}

NM_TEST(dp_cone_return_closed_form)
{
    nm_material m;
    const double *P[2] = { DP_SOIL, DP_HARD };
    int k;
    for (k = 0; k < 2; k++) {
        dpc c = dpc_of(P[k]);
        double d[6] = { -0.004, 0.001, 0.0005, 0.006, -0.002, 0.003 }, sig[6], h[16];
        double lam = c.K - 2.0 * c.G / 3.0, tr = d[0] + d[1] + d[2], st[6], I1, s[6], rj2, f, dl, sc, ex[6];
        int i;
        if (make(&m, 2, P[k], 9) != NM_OK) { CHECK(0, "setup"); return; }
        for (i = 0; i < 6; i++) d[i] *= 1e8 / P[k][0];    /* the same stress level for both */
        tr = d[0] + d[1] + d[2];
        for (i = 0; i < 6; i++) st[i] = 2.0 * c.G * d[i] + (i < 3 ? lam * tr : 0.0);
        I1 = st[0] + st[1] + st[2];
        for (i = 0; i < 6; i++) s[i] = st[i] - (i < 3 ? I1 / 3.0 : 0.0);
        rj2 = sqrt(0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5]);
        f = c.B * I1 + rj2 - c.XK;
        CHECK(f > 0.0, "the increment must be plastic (f = %g)", f);
        dl = f / (c.G + 9.0 * c.K * c.B * c.B + c.XH);
        CHECK(rj2 - c.G * dl > 0.0, "cone case");
        sc = 1.0 - c.G * dl / rj2;
        for (i = 0; i < 6; i++) ex[i] = sc * s[i] + (i < 3 ? (I1 - 9.0 * c.K * c.B * dl) / 3.0 : 0.0);
        one_step(&m, d, sig, h);
        for (i = 0; i < 6; i++) CHECK(fabs(sig[i] - ex[i]) <= 1e-12 * c.XK * 100, "sig[%d] %.17g expected %.17g", i, sig[i], ex[i]);
        CHECK_REL(h[0], dl * sqrt(2.0 * c.B * c.B + 1.0 / 3.0), 1e-13);
        /* on the hardened surface */
        {
            double I1n = sig[0] + sig[1] + sig[2], sn[6], r2;
            for (i = 0; i < 6; i++) sn[i] = sig[i] - (i < 3 ? I1n / 3.0 : 0.0);
            r2 = sqrt(0.5 * (sn[0] * sn[0] + sn[1] * sn[1] + sn[2] * sn[2]) + sn[3] * sn[3] + sn[4] * sn[4] + sn[5] * sn[5]);
            CHECK(fabs(c.B * I1n + r2 - (c.XK + c.XH * dl)) <= 1e-10 * c.XK, "f = %g", c.B * I1n + r2 - (c.XK + c.XH * dl));
        }
    }
}

NM_TEST(dp_apex_return_closed_form)
{
    nm_material m;
    const double *P[2] = { DP_SOIL, DP_HARD };
    int k;
    for (k = 0; k < 2; k++) {
        dpc c = dpc_of(P[k]);
        double d[6] = { 0.05, 0.06, 0.055, 0.0005, 0.0, -0.001 }, sig[6], h[16];
        double lam = c.K - 2.0 * c.G / 3.0, tr = d[0] + d[1] + d[2], I1, dl, I1e, rj2, s[6], st[6];
        int i;
        if (make(&m, 2, P[k], 9) != NM_OK) { CHECK(0, "setup"); return; }
        for (i = 0; i < 6; i++) st[i] = 2.0 * c.G * d[i] + (i < 3 ? lam * tr : 0.0);
        I1 = st[0] + st[1] + st[2];
        for (i = 0; i < 6; i++) s[i] = st[i] - (i < 3 ? I1 / 3.0 : 0.0);
        rj2 = sqrt(0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5]);
        CHECK(c.B * I1 + rj2 - c.XK > 0.0, "plastic");
        CHECK(rj2 - c.G * (c.B * I1 + rj2 - c.XK) / (c.G + 9 * c.K * c.B * c.B + c.XH) < 0.0, "apex case");
        dl = (c.B * I1 - c.XK) / (9.0 * c.K * c.B * c.B + c.XH);
        I1e = I1 - 9.0 * c.K * c.B * dl;
        one_step(&m, d, sig, h);
        for (i = 0; i < 3; i++) CHECK_REL(sig[i], I1e / 3.0, 1e-12);
        for (i = 3; i < 6; i++) CHECK(sig[i] == 0.0, "shear %d = %g", i, sig[i]);
        /* the apex of the hardened cone: B I1 = k(lambda) */
        CHECK_REL(c.B * I1e, c.XK + c.XH * dl, 1e-12);
        CHECK(h[3] == 2.0, "mode %g", h[3]);
    }
}

/* damage along a cyclic shear path: monotone, in [0, 1], the closed form of eps_p */
NM_TEST(dp_damage_monotone_and_bounded)
{
    nm_material m;
    nm_mp_path pa = path_of(NM_MP_SHEAR, 0.05, 100);
    rows rs = { 0, NULL };
    int i, law;
    for (law = 0; law < 2; law++) {
        double prev = 0.0, A = DP_HARD[5], BB = DP_HARD[6];
        if (make(&m, 2, DP_HARD, 9) != NM_OK) { CHECK(0, "setup"); break; }
        if (law) opt(&m, "dp_damage_apply", "effective-stress");
        pa.ntarget = 4;
        pa.target[0] = 0.05; pa.target[1] = -0.05; pa.target[2] = 0.08; pa.target[3] = -0.1;
        if (run(&m, &pa, &rs) != NM_OK) { CHECK(0, "run"); break; }
        for (i = 0; i < rs.n; i++) {
            double D = rs.r[i].dmg_s, e = rs.r[i].eps_p;
            double ex = e > A ? 1.0 - exp(-BB * (e - A)) : 0.0;
            CHECK(D >= prev && D >= 0.0 && D <= 1.0, "row %d: D %g after %g", i, D, prev);
            CHECK(fabs(D - ex) <= 1e-14, "row %d: D %.17g, 1 - exp(-BB<eps_p - A>) = %.17g", i, D, ex);
            prev = D;
        }
        CHECK(prev > 0.9, "damage at the end %g", prev);
    }
    nm_free(rs.r);
}

/* ======================================================== AFC */

/* the test's own EOS (physics.md 1.3.1) */
static double eos_load(const double *p, double mu)
{
    double cv = p[26], C6 = p[9] * cv, C7 = p[10], x = mu - C7;
    if (mu <= C7) return C6 / C7 * mu;
    return C6 + p[11] * cv * x + p[12] * cv * x * x + p[13] * cv * x * x * x;
}
static double unload_modulus(const double *p, double mu_max)
{
    double cv = p[26], Ke = p[9] * cv / p[10], w = (mu_max - p[10]) / (p[15] - p[10]);
    if (mu_max <= p[10]) return Ke;
    return Ke + (p[14] * cv - Ke) * (w < 1.0 ? w : 1.0);
}

NM_TEST(afc_hydrostatic_loading_and_unloading)
{
    nm_material m;
    nm_mp_path pa = path_of(NM_MP_HYDRO, -0.25, 500);
    rows rs = { 0, NULL };
    int i, iturn = -1;
    double mu_max = 0.0, P_turn = 0.0, Ku, T = CORTUF[8] * CORTUF[26];
    if (make(&m, 4, CORTUF, 27) != NM_OK) { CHECK(0, "setup"); return; }
    pa.ntarget = 2;
    pa.target[1] = 0.0;
    if (run(&m, &pa, &rs) != NM_OK) { CHECK(0, "run"); nm_free(rs.r); return; }
    for (i = 0; i < rs.n; i++) {
        if (rs.r[i].mu >= mu_max) {
            mu_max = rs.r[i].mu;
            CHECK(fabs(rs.r[i].p - eos_load(CORTUF, rs.r[i].mu)) <= 1e-12 * eos_load(CORTUF, rs.r[i].mu) + 1e-6,
                  "loading row %d: P %.17g, curve %.17g", i, rs.r[i].p, eos_load(CORTUF, rs.r[i].mu));
            iturn = i;
            P_turn = rs.r[i].p;
        }
    }
    CHECK(iturn == 500, "turn at row %d", iturn);
    /* spot values of physics.md 1.3.1 (CONVERT 6892.7 instead of 6894.757: 3e-4) */
    CHECK(fabs(eos_load(CORTUF, 0.10) - 0.801e9) < 0.002e9, "P(0.10) = %g", eos_load(CORTUF, 0.10));
    /* unloading: slope K_u(mu_max), then the cut-off */
    Ku = unload_modulus(CORTUF, mu_max);
    for (i = iturn + 1; i < rs.n; i++) {
        double ex = P_turn - Ku * (mu_max - rs.r[i].mu);
        if (ex < -T * (1.0 - rs.r[i].dmg_s)) ex = -T * (1.0 - rs.r[i].dmg_s);
        CHECK(fabs(rs.r[i].p - ex) <= 1e-9 * P_turn, "unloading row %d: P %.17g expected %.17g", i, rs.r[i].p, ex);
    }
    CHECK(Ku > m.k.afc.Ke && Ku <= m.k.afc.C9, "K_u %g", Ku);
    CHECK(rs.r[rs.n - 1].p < 0.0, "unloaded to zero strain ends in tension: %g", rs.r[rs.n - 1].p);
    /* compaction is irrecoverable: damage from the plastic volumetric strain */
    CHECK(rs.r[rs.n - 1].dmg_s > 0.0 && rs.r[rs.n - 1].dmg_s <= 1.0, "D %g", rs.r[rs.n - 1].dmg_s);
    /* a compacted point is stiffer: the wave-speed hook */
    {
        double h[64], sig[6], K_t, G_t, d[6] = { -0.06, -0.06, -0.06, 0, 0, 0 };
        one_step(&m, d, sig, h);
        nm_material_tangent(&m, h, &K_t, &G_t);
        CHECK(K_t > m.K && nm_material_wave_speed(&m, h) > m.c_dil, "K_t %g c %g c0 %g", K_t,
              nm_material_wave_speed(&m, h), m.c_dil);
        CHECK(nm_material_wave_speed(&m, NULL) == m.c_dil, "initial wave speed");
    }
    nm_free(rs.r);
}

NM_TEST(afc_tension_cutoff_at_pmin)
{
    nm_material m;
    int t;
    for (t = 4; t <= 5; t++) {
        nm_mp_path pa = path_of(NM_MP_HYDRO, 0.003, 300);
        rows rs = { 0, NULL };
        double T = CORTUF[8] * CORTUF[26], Ke;
        int i;
        if (make(&m, t, CORTUF, 27) != NM_OK) { CHECK(0, "setup"); return; }
        Ke = m.k.afc.Ke;
        if (run(&m, &pa, &rs) != NM_OK) { CHECK(0, "run"); nm_free(rs.r); return; }
        for (i = 0; i < rs.n; i++) {
            double el = -Ke * rs.r[i].mu * (t == 5 ? 1.0 - rs.r[i].dmg_t : 1.0);
            double ex = el > T ? -T : -el;
            if (t == 4) ex = Ke * rs.r[i].mu < -T ? -T : Ke * rs.r[i].mu;
            CHECK(rs.r[i].p >= -T * (1.0 + 1e-12), "row %d: P %g below -PMIN", i, rs.r[i].p);
            if (t == 4) CHECK(fabs(rs.r[i].p - ex) <= 1e-9 * T, "row %d: P %.17g expected %.17g", i, rs.r[i].p, ex);
        }
        /* type 4: held at -PMIN; type 5: the MIDM has already degraded the tension */
        if (t == 4) CHECK(fabs(rs.r[rs.n - 1].p + T) <= 1e-9 * T, "final P %.17g, -PMIN %.17g", rs.r[rs.n - 1].p, -T);
        else CHECK(rs.r[rs.n - 1].dmg_t > 0.5 && rs.r[rs.n - 1].p > -T, "type 5: d_t %g P %g", rs.r[rs.n - 1].dmg_t, rs.r[rs.n - 1].p);
        nm_free(rs.r);
    }
}

/* the test's own intact strength with the default C4 term */
static double sigma_u(const double *p, double P)
{
    double cv = p[26];
    return p[1] * cv - p[2] * cv * exp(-p[17] / cv * P) + (P > 0.0 ? p[4] * P : 0.0);
}

/* q on the meridian reached by a triaxial path: q = psi sigma_u(Pc +- q/3) */
static double meridian_q(double Pc, double psi, int ext)
{
    double lo = 0.0, hi = 5e9;
    int k;
    for (k = 0; k < 200; k++) {
        double q = 0.5 * (lo + hi), P = ext ? Pc - q / 3.0 : Pc + q / 3.0;
        if (q < psi * sigma_u(CORTUF, P)) lo = q; else hi = q;
    }
    return 0.5 * (lo + hi);
}

NM_TEST(afc_meridians_at_three_confinements)
{
    static const double Pc[3] = { 50e6, 100e6, 200e6 };
    nm_material m;
    rows rs = { 0, NULL };
    double nocut[27];
    int k, ext;
    memcpy(nocut, CORTUF, sizeof nocut);
    nocut[24] = 0.0;                  /* IDAM = 0: the intact surface */
    for (k = 0; k < 3; k++)
        for (ext = 0; ext < 2; ext++) {
            nm_mp_path pa = path_of(ext ? NM_MP_TRIAXIAL_E : NM_MP_TRIAXIAL_C, ext ? 0.02 : -0.04, 400);
            double qx, qe, Pend, qc_same;
            if (make(&m, 4, nocut, 27) != NM_OK) { CHECK(0, "setup"); return; }
            pa.confine = Pc[k];
            pa.confine_steps = 50;
            if (run(&m, &pa, &rs) != NM_OK) { CHECK(0, "run Pc %g ext %d", Pc[k], ext); continue; }
            qe = meridian_q(Pc[k], ext ? 0.625 : 1.0, ext);
            qx = rs.r[rs.n - 1].q;
            Pend = rs.r[rs.n - 1].p;
            CHECK_REL(qx, qe, 1e-6);
            CHECK_REL(Pend, ext ? Pc[k] - qe / 3.0 : Pc[k] + qe / 3.0, 1e-6);
            /* the extension meridian is TXETXCR times the compressive one at the same P */
            qc_same = sigma_u(CORTUF, Pend);
            if (ext) CHECK_REL(qx / qc_same, 0.625, 1e-6);
            else CHECK_REL(qx / qc_same, 1.0, 1e-6);
        }
    /* c5_role=cap: C5 caps the intact surface (HJC's S_max) */
    {
        nm_mp_path pa = path_of(NM_MP_TRIAXIAL_C, -0.04, 400);
        make(&m, 4, nocut, 27);
        opt(&m, "c5_role", "cap");
        pa.confine = 400e6;
        pa.confine_steps = 50;
        if (run(&m, &pa, &rs) == NM_OK) CHECK_REL(rs.r[rs.n - 1].q, CORTUF[5] * CORTUF[26], 1e-6);
        else CHECK(0, "run with c5_role=cap");
    }
    /* unconfined compression: the UCS of physics.md 1.2 (213 MPa without C4, here with) */
    {
        nm_mp_path pa = path_of(NM_MP_UNCONFINED, -0.006, 300);
        double qmin = 0.0;
        int i;
        make(&m, 4, nocut, 27);
        if (run(&m, &pa, &rs) == NM_OK)
            for (i = 0; i < rs.n; i++) if (rs.r[i].sig[0] < qmin) qmin = rs.r[i].sig[0];
        CHECK_REL(-qmin, meridian_q(0.0, 1.0, 0), 1e-6);
        opt(&m, "c4_role", "none");
        qmin = 0.0;
        if (run(&m, &pa, &rs) == NM_OK)
            for (i = 0; i < rs.n; i++) if (rs.r[i].sig[0] < qmin) qmin = rs.r[i].sig[0];
        CHECK(fabs(-qmin - 213e6) < 2e6, "UCS without C4 %g (physics.md: about 213 MPa)", -qmin);
    }
    nm_free(rs.r);
}

NM_TEST(afc_lode_factor_check_values)
{
    static const double txc[6] = { -2.0, 1.0, 1.0, 0, 0, 0 }, txe[6] = { 2.0, -1.0, -1.0, 0, 0, 0 };
    static const double shear[6] = { 0, 0, 0, 1.0, 0, 0 };
    const double PI = 3.14159265358979323846;
    CHECK_REL(nm_afc_lode_factor(0.0, 0.625), 0.625, 1e-14);
    CHECK_REL(nm_afc_lode_factor(PI / 3.0, 0.625), 1.0, 1e-14);
    CHECK(fabs(nm_afc_lode_factor(PI / 6.0, 0.625) - 0.708) < 5e-4, "r(pi/6) = %.6f", nm_afc_lode_factor(PI / 6.0, 0.625));
    CHECK_REL(nm_afc_lode_factor(PI / 6.0, 0.625), 0.707940097284802, 1e-13);   /* evaluated apart */
    CHECK_REL(nm_afc_lode_factor(0.7, 1.0), 1.0, 1e-14);
    CHECK(nm_afc_lode_xi(txc) == -1.0 && nm_afc_lode_xi(txe) == 1.0, "xi %g %g", nm_afc_lode_xi(txc), nm_afc_lode_xi(txe));
    CHECK(fabs(nm_afc_lode_xi(shear)) < 1e-15, "pure shear xi %g", nm_afc_lode_xi(shear));
}

/* MIDM: threshold at Fc, softening, energy to failure G_c / L (default G_c = 100 J/m^2) */
NM_TEST(midm_tension_softening_threshold_and_energy)
{
    static const double L[3] = { 0.005, 0.01, 0.02 };
    nm_material m;
    rows rs = { 0, NULL };
    double gc = 100.0, W[3], Fc = CORTUF[23] * CORTUF[26];
    int k, i;
    for (k = 0; k < 3; k++) {
        nm_mp_path pa = path_of(NM_MP_TENSION, 0.04, 8000);
        double smax = 0.0, de = 0.04 / 8000, E, prevd = 0.0;
        int ipk = 0;
        if (make(&m, 5, CORTUF, 27) != NM_OK) { CHECK(0, "setup"); return; }
        E = m.k.afc.E;
        pa.h = L[k];
        if (run(&m, &pa, &rs) != NM_OK) { CHECK(0, "run"); break; }
        for (i = 0; i < rs.n; i++) {
            if (rs.r[i].sig[0] > smax) { smax = rs.r[i].sig[0]; ipk = i; }
            CHECK(rs.r[i].dmg_t >= prevd && rs.r[i].dmg_t <= 1.0, "row %d d_t %g", i, rs.r[i].dmg_t);
            prevd = rs.r[i].dmg_t;
            if (rs.r[i].sig[0] < Fc * (1.0 - 1e-9) && i < ipk)
                CHECK(rs.r[i].dmg_t == 0.0, "damage before the threshold at row %d", i);
        }
        CHECK(smax <= Fc * (1.0 + 1e-9) && smax >= Fc - 1.01 * E * de, "peak %.9g, Fc %.9g", smax, Fc);
        for (i = ipk + 1; i < rs.n; i++)
            CHECK(rs.r[i].sig[0] <= rs.r[i - 1].sig[0] + 1e-9 * Fc, "softening row %d", i);
        CHECK(prevd > 0.999 && rs.r[rs.n - 1].sig[0] < 1e-3 * Fc, "failed: d %g sig %g", prevd, rs.r[rs.n - 1].sig[0]);
        W[k] = rs.r[rs.n - 1].work;
        /* energy per unit volume G_c / L (the step's discretization: < 0.2 %) */
        CHECK_REL(W[k] * L[k], gc, 2e-3);
    }
    CHECK_REL(W[0] / W[1], L[1] / L[0], 2e-3);
    CHECK_REL(W[1] / W[2], L[2] / L[1], 2e-3);
    /* the law itself, both curves: 0 below kappa0, monotone, in [0, 1] */
    for (k = 0; k < 2; k++) {
        double k0 = Fc / m.k.afc.E, prev = 0.0, x;
        if (k) opt(&m, "midm_law", "griffith");
        opt(&m, "midm_gc", "0.5");
        CHECK(nm_midm_damage(&m.k.afc, 0.999 * k0, 0.01) == 0.0, "damage below kappa0");
        for (x = k0; x < 100 * k0; x *= 1.01) {
            double d = nm_midm_damage(&m.k.afc, x, 0.01);
            CHECK(d >= prev && d <= 1.0, "law %d: d(%g) = %g after %g", k, x, d, prev);
            prev = d;
        }
        CHECK(prev == 1.0 || prev > 0.99, "law %d: d at 100 kappa0 = %g", k, prev);
    }
    nm_free(rs.r);
}

/* The cracked point creates no energy (issue 9, VALIDATION 4d session 9): a closed cycle in
 * strain space from the virgin state, run twice: triaxial stretch to 1 % (every direction
 * cracks, d_t = 1), y compressed to -0.5 % (the y crack closes, then the ligament is
 * compressed), x and z brought back to 0 (their cracks close), y back to 0.  The work
 * done on the point over each closed cycle must be >= 0, and what the closures and the
 * compression give back may not exceed what they took: the work after the first cycle
 * is at least the work of the stretch (the cracking energy).  With the unbounded
 * effective stress of sessions 6-8 (midm_ligament=unbounded) the first cycle returns
 * 4.8e5 J/m^3 more than it took, 48 times the G_c / L of the crack. */
NM_TEST(midm_closed_strain_cycle_creates_no_energy)
{
    static const double cyc[24] = { 0.01, 0.01, 0.01, 0, 0, 0,   0.01, -0.005, 0.01, 0, 0, 0,
                                    0.0, -0.005, 0.0, 0, 0, 0,   0, 0, 0, 0, 0, 0 };
    nm_material m;
    rows rs = { 0, NULL };
    int pass, i;
    for (pass = 0; pass < 2; pass++) {
        nm_mp_path pa = path_of(NM_MP_STRAIN, 0.0, 200);
        double wstretch, w1, w2, smax = 0.0;
        if (make(&m, 5, CORTUF, 27) != NM_OK) { CHECK(0, "setup"); return; }
        if (pass) opt(&m, "midm_ligament", "unbounded");
        pa.ntarget = 48;
        memcpy(pa.target, cyc, sizeof cyc);
        memcpy(pa.target + 24, cyc, sizeof cyc);
        if (run(&m, &pa, &rs) != NM_OK || rs.n != 1601) { CHECK(0, "run, pass %d: %d rows", pass, rs.n); break; }
        for (i = 0; i < rs.n; i++) {
            int j;
            for (j = 0; j < 3; j++) if (fabs(rs.r[i].sig[j]) > smax) smax = fabs(rs.r[i].sig[j]);
            CHECK(rs.r[i].dmg_t >= 0.0 && rs.r[i].dmg_t <= 1.0, "row %d d_t %g", i, rs.r[i].dmg_t);
        }
        wstretch = rs.r[200].work;
        w1 = rs.r[800].work;
        w2 = rs.r[1600].work - w1;
        CHECK(rs.r[200].dmg_t > 0.999 && smax > 1e8, "pass %d: d_t %g after the stretch, largest stress %g",
              pass, rs.r[200].dmg_t, smax);
        if (pass == 0) {
            /* cracking energy: three cracks of G_c / L = 1e4 J/m^3 each (h = 0.01 m) */
            CHECK(wstretch > 2.9e4 && wstretch < 3.1e4, "work of the stretch %g J/m^3", wstretch);
            CHECK(w1 >= wstretch, "first cycle: %.9g J/m^3 after it, %.9g after the stretch", w1, wstretch);
            CHECK(w2 >= 0.0, "second cycle: work %.9g J/m^3", w2);
            for (i = 0; i < 6; i++)
                CHECK(fabs(rs.r[800].sig[i]) <= 1e-6 * smax, "stress %d at the end of the cycle %g", i, rs.r[800].sig[i]);
        } else {
            CHECK(w1 < -1e5, "unbounded: the defect this test guards against, work %g J/m^3", w1);
        }
    }
    nm_free(rs.r);
}

/* ======================================================== objectivity, every model */

NM_TEST(materials_objectivity_every_model)
{
    static const double axis[3] = { 1.0, 2.0, 3.0 };
    nm_material m;
    rows a = { 0, NULL }, b = { 0, NULL };
    int t;
    for (t = 1; t <= 5; t++) {
        const double *p = t == 1 ? ELASTIC : t == 2 ? DP_HARD : t == 3 ? J2ISO : CORTUF;
        int np = nm_material_param_count(t), pth, i, j;
        for (pth = 0; pth < 2; pth++) {
            nm_mp_path pa = path_of(pth ? NM_MP_SHEAR : NM_MP_UNIAXIAL_STRAIN, -0.01, 60);
            double worst = 0.0, scale = 0.0;
            if (make(&m, t, p, np) != NM_OK) { CHECK(0, "setup %d", t); continue; }
            pa.ntarget = 3;
            pa.target[1] = 0.002;
            pa.target[2] = -0.004;
            if (run(&m, &pa, &a) != NM_OK) { CHECK(0, "run %d", t); continue; }
            pa.rot_angle = 2.5;
            memcpy(pa.rot_axis, axis, sizeof axis);
            if (run(&m, &pa, &b) != NM_OK) { CHECK(0, "rotated run %d", t); continue; }
            CHECK(a.n == b.n, "rows");
            for (i = 0; i < a.n && i < b.n; i++)
                for (j = 0; j < 6; j++) {
                    if (fabs(a.r[i].sig[j]) > scale) scale = fabs(a.r[i].sig[j]);
                    if (fabs(a.r[i].sig[j] - b.r[i].sig[j]) > worst) worst = fabs(a.r[i].sig[j] - b.r[i].sig[j]);
                }
            CHECK(scale > 0.0 && worst <= 1e-11 * scale, "type %d path %d: rotated stress differs by %g (scale %g)",
                  t, pth, worst, scale);
            CHECK(fabs(a.r[a.n - 1].dmg_s - b.r[b.n - 1].dmg_s) <= 1e-11 && fabs(a.r[a.n - 1].dmg_t - b.r[b.n - 1].dmg_t) <= 1e-11,
                  "type %d: damage differs", t);
        }
    }
    nm_free(a.r);
    nm_free(b.r);
}

/* ======================================================== the command */

NM_TEST(material_driver_command)
{
    char out[512], cmd[2048], *t;
    int rc;
    nm_test_path(out, sizeof out, "mp.csv");
    rc = nm_test_system("%s material --deck tests/data/manual/fig42_NMAP_Input.dat --set 2 --path hydro "
                        "--to -0.05,0 --steps 20 -o %s", nm_test_nmap, out);
    CHECK(rc == 0, "rc %d", rc);
    t = nm_test_read_file(out);
    CHECK(t && strncmp(t, "step,stage,e,eps_xx", 19) == 0 && strstr(t, "damage_shear,damage_tension,eps_p,work"),
          "header: %.200s", t ? t : "");
    if (t) {
        int lines = 0;
        const char *s;
        for (s = t; *s; s++) lines += *s == '\n';
        CHECK(lines == 42, "lines %d", lines);
    }
    free(t);
    snprintf(cmd, sizeof cmd, "%s material --type 2 --params \"1 2 3\" > %s 2>&1", nm_test_nmap, out);
    rc = nm_test_system("%s", cmd);
    t = nm_test_read_file(out);
    CHECK(rc == 1 && t && strstr(t, "takes 9 parameters, found 3"), "rc %d: %s", rc, t ? t : "");
    free(t);
    /* the strain path: six values per target */
    rc = nm_test_system("%s material --deck tests/data/manual/fig42_NMAP_Input.dat --set 2 --path strain "
                        "--to 0.001,0,0,0,0,0,0,0.001,0,0,0,0 --steps 10 -o %s", nm_test_nmap, out);
    t = nm_test_read_file(out);
    CHECK(rc == 0 && t && strstr(t, "\n20,1,0.0000000000e+00,0.0000000000e+00,1.0000000000e-03,"), "rc %d: %.300s", rc, t ? t : "");
    free(t);
    snprintf(cmd, sizeof cmd, "%s material --type 4 --params \"1\" --path strain --to 0.1 > %s 2>&1", nm_test_nmap, out);
    rc = nm_test_system("%s", cmd);
    t = nm_test_read_file(out);
    CHECK(rc == 1 || rc == 2, "strain path with one value: rc %d: %s", rc, t ? t : "");
    free(t);
    /* a valid model with five strains: refused by name before any CSV row or header */
    snprintf(cmd, sizeof cmd, "%s material --type 1 --params \"1e9 0.2 1000 0\" --path strain --to 0.01,0,0,0,0 > %s 2>&1",
             nm_test_nmap, out);
    rc = nm_test_system("%s", cmd);
    t = nm_test_read_file(out);
    CHECK(rc == 1 && t && strstr(t, "six strains per target") && !strstr(t, "step,stage"), "rc %d: %s", rc, t ? t : "");
    free(t);
    snprintf(cmd, sizeof cmd, "%s material --type 4 --params \"1\" --path spiral > %s 2>&1", nm_test_nmap, out);
    rc = nm_test_system("%s", cmd);
    t = nm_test_read_file(out);
    CHECK(rc == 2 && t && strstr(t, "spiral"), "rc %d: %s", rc, t ? t : "");
    free(t);
}
