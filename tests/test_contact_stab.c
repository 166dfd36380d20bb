/* test_contact_stab.c - the gradient stabilization at kernel-contact points
 * (force_semilag.c, stabilization_row; docs/notes/contact_stabilization.md).
 *
 * The catalogue's two-body case (verify_cases.c, case_twobody: a soft 4 x 4 x 4 block
 * moving onto a free 8 x 8 x 4 block, LSEMI 1, default NSNI with the gradient
 * stabilization, frictionless level-set kernel contact ICONTACT 2) at a stiffness
 * contrast of 100, where the stabilization taken through the interface (the other body's
 * projected motion in the strain gradient) gave a largest energy-balance error of 0.236:
 *  - at every step of the first 120 the stabilization forces of each body sum to zero:
 *    the stabilization acts within a body and sends nothing across the contact (with the
 *    projection, A's contact points sent the normal part of their stabilization forces
 *    to B's nodes), while contact points are stabilized (their forces are not zero);
 *  - the whole run (NMAP_TEST_LIGHT: its first 300 steps, where the old code had reached
 *    6e-2) meets the catalogue row cat_contrast_1e2 (energy balance, table tolerance),
 *    with the total momentum conserved to 1e-12 of m_A v0. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "case.h"
#include "contact.h"
#include "error.h"
#include "harness.h"
#include "semilag.h"
#include "solver.h"
#include "timestep.h"
#include "verify.h"

#define NA 64   /* block A's particles come first (case_twobody) */

static void twobody_ctx(nm_verify_ctx *ctx)
{
    memset(ctx, 0, sizeof *ctx);
    snprintf(ctx->dir, sizeof ctx->dir, "%s/contact_stab", nm_test_tmpdir);
    snprintf(ctx->nmap, sizeof ctx->nmap, "%s", nm_test_nmap);
    nm_test_system("mkdir -p %s", ctx->dir);
}

/* Run the row cat_contrast_1e2 for at most cap steps (0: to the end). */
static int run_row(const nm_verify_ctx *ctx, int cap, nm_verify_case *c, nm_verify_result *r)
{
    const nm_verify_case *row = nm_verify_find("cat_contrast_1e2");
    CHECK(row != NULL, "no table row cat_contrast_1e2");
    if (!row) return 0;
    *c = *row;
    c->p[2] = cap;
    CHECK(nm_verify_run_case(ctx, c, r) == NM_OK && r->status == NM_OK, "cat_contrast_1e2: %s", r->detail);
    return 1;
}

/* |sum of the stabilization forces over nodes [lo, hi)| and sum of their magnitudes. */
static void body_stab_sum(const nm_solver *s, int lo, int hi, double *net, double *mag)
{
    double f[3] = {0.0, 0.0, 0.0};
    int i, d;
    *mag = 0.0;
    for (i = lo; i < hi; i++)
        for (d = 0; d < 3; d++) {
            f[d] += s->sl->st.fstab[3 * i + d];
            *mag += fabs(s->sl->st.fstab[3 * i + d]);
        }
    *net = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
}

NM_TEST(contact_stabilization_sends_no_force_across_the_interface)
{
    nm_verify_ctx ctx;
    nm_verify_case c;
    nm_verify_result r;
    nm_case cs;
    nm_case_options opt = {0, 0, 0, 0, 0.0};
    nm_semilag_options so;
    nm_solver s;
    char dir[1200];
    int step, rc = NM_OK, contact_steps = 0;
    double worst = 0.0, mag_contact = 0.0;
    twobody_ctx(&ctx);
    if (!run_row(&ctx, 1, &c, &r)) return;   /* writes the case */
    snprintf(dir, sizeof dir, "%s/cat_contrast_1e2/case", ctx.dir);
    memset(&cs, 0, sizeof cs);
    if (nm_case_load(dir, &cs) != NM_OK || nm_case_discretize(&cs, &opt) != NM_OK) {
        CHECK(0, "case %s: %s", dir, nm_errmsg());
        nm_clear_error();
        nm_case_free(&cs);
        return;
    }
    memset(&so, 0, sizeof so);   /* the defaults: NSNI, gradient stabilization, stress points */
    so.dt_safety = nm_dt_default_safety(1, nm_dt_full_safety(&cs.mdl, 0, 0));
    so.dt_crit0 = cs.dt.dt_crit;
    if (nm_solver_init_ex(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, nm_dt_first(cs.ctl.tims[2], so.dt_safety, cs.dt.dt_crit),
                          NM_BC_COEFFICIENT, &so) != NM_OK) {
        CHECK(0, "init: %s", nm_errmsg());
        nm_clear_error();
        nm_case_free(&cs);
        return;
    }
    CHECK(s.sl && s.sl->ct && s.sl->stab == NM_STAB_GRADIENT && s.n > NA, "not the two-body NSNI case");
    for (step = 1; step <= 120 && rc == NM_OK && s.sl && s.sl->ct && s.sl->st.fstab; step++) {
        double netA, magA, netB, magB;
        nm_contact_stats st;
        rc = nm_solver_step(&s);
        if (rc != NM_OK) break;
        body_stab_sum(&s, 0, NA, &netA, &magA);
        body_stab_sum(&s, NA, s.n, &netB, &magB);
        if (magA > 0.0 && netA / magA > worst) worst = netA / magA;
        if (magB > 0.0 && netB / magB > worst) worst = netB / magB;
        nm_contact_get_stats(s.sl->ct, &st);
        if (st.points > 0) {
            contact_steps++;
            mag_contact += magA + magB;
        }
    }
    CHECK(rc == NM_OK, "step %d: %s", step, nm_errmsg());
    nm_clear_error();
    printf("  %d of 120 steps with contact points; largest |sum of a body's stabilization forces| / sum of their "
           "magnitudes %.3g\n", contact_steps, worst);
    CHECK(contact_steps >= 100 && mag_contact > 0.0, "%d steps in contact: the case must be in contact", contact_steps);
    CHECK(worst <= 1e-12, "a body's stabilization forces sum to %.3g of their magnitude: a share crossed the contact",
          worst);
    nm_solver_free(&s);
    nm_case_free(&cs);
}

NM_TEST(contact_stabilization_contrast_100_conserves_energy)
{
    nm_verify_ctx ctx;
    nm_verify_case c;
    nm_verify_result r;
    double err;
    twobody_ctx(&ctx);
    if (!run_row(&ctx, nm_test_light() ? 300 : 0, &c, &r)) return;
    printf("  cat_contrast_1e2: energy balance %.4e (tolerance %.4g), momentum %.3g of m_A v0: %s\n", r.value[0], c.tol,
           r.value[1], r.detail);
    CHECK(nm_verify_judge(&c, &r, &err), "energy-balance error %.4g above the row's tolerance %.4g: %s", r.value[0], c.tol,
          r.detail);
    CHECK(r.value[1] <= 1e-12, "momentum change %.3g of m_A v0", r.value[1]);
}
