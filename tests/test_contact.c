/* test_contact.c - kernel contact (src/contact.c): unit tests on synthetic data, then
 * integration tests with the semi-Lagrangian solver (end of the file).
 *
 * The model and control data are filled by hand (only what contact.c reads: body sets,
 * FRIC_COEFF, ICONTACT, node bodies, support sizes).  Shape values and gradients for the
 * normal tests are Shepard functions of a cubic B-spline window on a cubic lattice
 * (partition of unity, sum of gradients = 0, as the smoothed RK gradients). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "case.h"
#include "contact.h"
#include "error.h"
#include "harness.h"
#include "kernel.h"
#include "semilag.h"
#include "timestep.h"
#include "solver.h"
#include "verify.h"

#define MAXN 4096

typedef struct {
    nm_control c;
    nm_bodyset bs[3];
    nm_model m;
    int body[MAXN];
    double a[3 * MAXN];
} scene;

/* A scene of n nodes; bodies[i] gives node i's body; fric per body; support a0. */
static void scene_init(scene *s, int nbody, int icontact, const double *fric, int n, double a0)
{
    int i;
    memset(s, 0, sizeof *s);
    s->c.nbody = nbody;
    s->c.body = s->bs;
    s->c.icontact = icontact;
    for (i = 0; i < nbody; i++) {
        s->bs[i].id = i + 1;
        s->bs[i].group = i + 1;
        s->bs[i].scale = 1.0;
        s->bs[i].fric = fric ? fric[i] : 0.0;
    }
    s->m.n = n;
    s->m.body = s->body;
    s->m.a = s->a;
    for (i = 0; i < 3 * n; i++) s->a[i] = a0;
}

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double nrm3(const double *a)
{
    return sqrt(dot3(a, a));
}

/* deterministic pseudo-random numbers in [-1, 1) */
static unsigned long long rng_state = 88172645463325252ULL;
static double urand(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 4503599627370496.0 - 1.0;
}

NM_TEST(contact_create_null_for_one_body_or_no_contact)
{
    scene s;
    nm_contact *ct = (nm_contact *)&s;   /* must be overwritten with NULL */
    double fric[2] = {0.2, 0.4};
    scene_init(&s, 1, 2, fric, 4, 1.0);
    CHECK(nm_contact_create(&s.c, &s.m, &ct) == NM_OK && ct == NULL, "one body must give NULL");
    scene_init(&s, 2, 0, fric, 4, 1.0);
    s.body[2] = s.body[3] = 1;
    ct = (nm_contact *)&s;
    CHECK(nm_contact_create(&s.c, &s.m, &ct) == NM_OK && ct == NULL, "ICONTACT = 0 must give NULL");
    s.c.icontact = 1;
    CHECK(nm_contact_create(&s.c, &s.m, &ct) == NM_OK && ct != NULL, "two bodies, ICONTACT 1: object");
    if (ct) {
        CHECK_NEAR(nm_contact_mu(ct, 0, 1), 0.3, 1e-15);
        CHECK_NEAR(nm_contact_mu(ct, 1, 0), 0.3, 1e-15);
        CHECK_NEAR(nm_contact_mu(ct, 1, 1), 0.4, 1e-15);
        CHECK(nm_contact_normal_force(ct) == 0.0 && nm_contact_max_friction_ratio(ct) == 0.0,
              "fresh statistics must be zero");
        nm_contact_destroy(ct);
    }
    s.body[3] = 5;   /* out of range body index is an error */
    CHECK(nm_contact_create(&s.c, &s.m, &ct) == NM_ERR && ct == NULL, "bad body index accepted");
    nm_clear_error();
}

/* Point L = 0 (body 0, at the origin) with candidates 1..: see the table in the test. */
NM_TEST(contact_select_keeps_and_releases_by_the_rule)
{
    enum { N = 9 };
    scene s;
    nm_contact *ct = NULL;
    double x[3 * N], v[3 * N], sig[6 * N];
    int cand[N - 1], k;
    unsigned char keep[N - 1];
    scene_init(&s, 2, 1, NULL, N, 1.0);
    memset(x, 0, sizeof x);
    memset(v, 0, sizeof v);
    memset(sig, 0, sizeof sig);
    for (k = 1; k < N; k++) {
        s.body[k] = 1;
        x[3 * k] = 0.5;            /* J at +x: n_LJ = -e_x */
        cand[k - 1] = k;
    }
    s.body[1] = 0;               /* 1: own body, separating, no stress: kept */
    v[3 * 1] = 1.0;
    v[3 * 2] = -2.0;             /* 2: other body moving toward L (v_L - v_J).n = -2 < 0: kept */
    v[3 * 3] = 2.0;              /* 3: other body moving away, no stress: released */
    /* 4: other body at rest relative to L, no stress: released */
    x[3 * 5] = 0.0;              /* 5: coincident with L: kept */
    x[3 * 6 + 1] = 0.5;          /* 6: J at +y, separating along y */
    x[3 * 6] = 0.0;
    v[3 * 6 + 1] = 1.0;
    x[3 * 7] = 0.3;              /* 7: separating along x, kept by compression (below) */
    v[3 * 7] = 1.0;
    x[3 * 8] = 0.3;              /* 8: separating along x, tension: released */
    v[3 * 8] = 1.0;
    CHECK(nm_contact_create(&s.c, &s.m, &ct) == NM_OK && ct, "create");
    if (!ct) return;
    /* zero stress at L first */
    nm_contact_select(ct, 0, N - 1, cand, x, v, sig, keep);
    CHECK(keep[0] == 1 && keep[1] == 1 && keep[2] == 0 && keep[3] == 0 && keep[4] == 1 && keep[5] == 0,
          "zero stress: keep = %d %d %d %d %d %d", keep[0], keep[1], keep[2], keep[3], keep[4], keep[5]);
    CHECK(keep[6] == 0 && keep[7] == 0, "separating pairs with zero stress must be released");
    /* sigma_xx < 0 at L (compression along x), sigma_yy > 0: every separating or resting
     * pair along x (candidates 3, 4, 7, 8) is now kept; candidate 6 (along y) sees tension
     * and stays released */
    sig[0] = -1.0;
    sig[1] = 0.5;
    nm_contact_select(ct, 0, N - 1, cand, x, v, sig, keep);
    for (k = 0; k < N - 1; k++) {
        int expect = k == 5 ? 0 : 1;
        CHECK(keep[k] == expect, "compressed: candidate %d keep %d, expected %d", k + 1, keep[k], expect);
    }
    sig[0] = 1.0;
    nm_contact_select(ct, 0, N - 1, cand, x, v, sig, keep);
    CHECK(keep[2] == 0 && keep[3] == 0 && keep[5] == 0 && keep[6] == 0 && keep[7] == 0,
          "tension: separating and resting pairs released (%d %d %d %d %d)", keep[2], keep[3], keep[5], keep[6], keep[7]);
    CHECK(keep[1] == 0, "approaching while L is in tension along n: released (a joining node would be pulled in)");
    CHECK(keep[4] == 1, "coincident pair kept under tension too");
    /* shear only: n.sigma.n = 0 along x, so a separating pair along x is released */
    memset(sig, 0, sizeof sig);
    sig[3] = -1.0;
    nm_contact_select(ct, 0, N - 1, cand, x, v, sig, keep);
    CHECK(keep[2] == 0 && keep[3] == 0 && keep[5] == 0 && keep[6] == 0, "pure shear is no compression along n");
    /* NULL stress (first step) behaves like zero stress */
    nm_contact_select(ct, 0, N - 1, cand, x, v, NULL, keep);
    CHECK(keep[1] == 1 && keep[2] == 0 && keep[6] == 0, "NULL stress");
    nm_contact_destroy(ct);

    /* With a material of modulus 1e6, normal stresses within 1e-6 x 1e6 = 1 count as zero:
     * round-off stress neither keeps a separating pair nor blocks an approaching one. */
    {
        nm_matset ms;
        memset(&ms, 0, sizeof ms);
        ms.param[0] = 1.0e6;
        s.c.nmat = 1;
        s.c.mat = &ms;
        CHECK(nm_contact_create(&s.c, &s.m, &ct) == NM_OK && ct, "create with a material");
        if (!ct) return;
        memset(sig, 0, sizeof sig);
        sig[0] = -0.5;   /* noise-level compression along x */
        nm_contact_select(ct, 0, N - 1, cand, x, v, sig, keep);
        CHECK(keep[2] == 0 && keep[6] == 0 && keep[7] == 0, "noise compression kept a separating pair");
        sig[0] = -2.0;   /* real compression */
        nm_contact_select(ct, 0, N - 1, cand, x, v, sig, keep);
        CHECK(keep[2] == 1 && keep[6] == 1 && keep[7] == 1, "compression 2 > tolerance 1 must keep");
        sig[0] = 0.5;    /* noise-level tension: approach still counts */
        nm_contact_select(ct, 0, N - 1, cand, x, v, sig, keep);
        CHECK(keep[1] == 1 && keep[2] == 0, "noise tension blocked an approaching pair");
        sig[0] = 2.0;    /* real tension */
        nm_contact_select(ct, 0, N - 1, cand, x, v, sig, keep);
        CHECK(keep[1] == 0 && keep[4] == 1, "tension 2 must release the approaching pair");
        nm_contact_destroy(ct);
        s.c.nmat = 0;
        s.c.mat = NULL;
    }
}

/* A synthetic list of 10 nodes at point L = 0: nodes 0..4 body 0 (L's), 5..9 body 1.
 * Gradients random with zero sum; the level-set normal is computed here independently.
 * The f of the other-body nodes are set so that F_c = fn n + ft t, plus zero-sum noise. */
typedef struct {
    int nb[10];
    double psi[10], grad[30], f[30];
    double n[3], t[3];
} synth;

static void synth_build(synth *y, double fn, double ft)
{
    double gs[3] = {0, 0, 0}, g[3] = {0, 0, 0}, gn, noise[3] = {0, 0, 0}, tmp[3];
    int k, d;
    for (k = 0; k < 10; k++) {
        y->nb[k] = k;
        y->psi[k] = 0.1;
        for (d = 0; d < 3; d++) {
            y->grad[3 * k + d] = urand();
            gs[d] += y->grad[3 * k + d];
        }
    }
    for (k = 0; k < 10; k++)
        for (d = 0; d < 3; d++) y->grad[3 * k + d] -= gs[d] / 10.0;
    /* make the other body's gradients point mostly along +x so the normal is well defined */
    for (k = 5; k < 10; k++) {
        y->grad[3 * k] += 1.0;
        y->grad[3 * (k - 5)] -= 1.0;
    }
    for (k = 0; k < 10; k++)
        for (d = 0; d < 3; d++) g[d] += (k < 5 ? 1.0 : -1.0) * y->grad[3 * k + d];
    gn = nrm3(g);
    for (d = 0; d < 3; d++) y->n[d] = -g[d] / gn;
    /* a tangent */
    tmp[0] = 0.0; tmp[1] = 0.0; tmp[2] = 1.0;
    {
        double c = dot3(tmp, y->n);
        for (d = 0; d < 3; d++) y->t[d] = tmp[d] - c * y->n[d];
        c = nrm3(y->t);
        for (d = 0; d < 3; d++) y->t[d] /= c;
    }
    for (k = 0; k < 10; k++)
        for (d = 0; d < 3; d++) y->f[3 * k + d] = urand();
    for (k = 5; k < 10; k++)
        for (d = 0; d < 3; d++) noise[d] += y->f[3 * k + d];
    for (k = 5; k < 10; k++)
        for (d = 0; d < 3; d++)
            y->f[3 * k + d] += (fn * y->n[d] + ft * y->t[d] - noise[d]) / 5.0;
}

static nm_contact *synth_contact(scene *s, int icontact, double mu)
{
    nm_contact *ct = NULL;
    double fric[2];
    int k;
    fric[0] = mu * 0.5;   /* mean = mu */
    fric[1] = mu * 1.5;
    scene_init(s, 2, icontact, fric, 10, 1.0);
    for (k = 5; k < 10; k++) s->body[k] = 1;
    if (nm_contact_create(&s->c, &s->m, &ct) != NM_OK) return NULL;
    return ct;
}

/* V S g for a Voigt stress S */
static void stress_g(const double S[6], double V, const double *g, double out[3])
{
    out[0] = V * (S[0] * g[0] + S[3] * g[1] + S[5] * g[2]);
    out[1] = V * (S[3] * g[0] + S[1] * g[1] + S[4] * g[2]);
    out[2] = V * (S[5] * g[0] + S[4] * g[1] + S[2] * g[2]);
}

/* The kinematic frame on the synthetic list, and the conjugate forces: for every beta the
 * row's forces still sum to zero (momentum) and the other body receives n (n.F) + beta P_t F
 * of F = V sigma g_o.  For beta = 0 (frictionless) and 1 (stick), sum_k f_k . du_k' =
 * V sigma : G with G and du' of the projected kinematics: the contact does exactly the work
 * the strain records.  For 0 < beta < 1 (slip) the forces do less by
 *     beta (1 - beta) sum_J P_t (du_J - dbar) . V sigma b_J
 * ((n n + beta P_t) du_J' differs from du_J' by (1 - beta) times its tangential part; the
 * own-body share returns only the dbar part of it): checked to that term. */
NM_TEST(contact_projected_forces_conserve_momentum_and_do_the_strain_work)
{
    scene s;
    synth y;
    nm_contact *ct = synth_contact(&s, 2, 0.0);
    nm_contact_frame fr;
    double S[6], d[30], dp[30], f[30], G[9], F[3], Fo[3], sum[3], V = 1.7;
    const double betas[3] = {0.0, 0.4, 1.0};
    int k, i, b;
    CHECK(ct != NULL, "create");
    if (!ct) return;
    synth_build(&y, -3.0, 2.0);
    CHECK(nm_contact_frame_at(ct, 0, 10, y.nb, y.psi, y.grad, &fr) == 1, "frame defined");
    for (i = 0; i < 3; i++) CHECK_NEAR(fr.n[i], y.n[i], 1e-14);
    CHECK_NEAR(fr.wown, 0.5, 1e-15);
    CHECK(fr.bL == 0 && fr.mu == 0.0, "frame body %d mu %g", fr.bL, fr.mu);
    for (i = 0; i < 6; i++) S[i] = urand() - 0.5;
    for (i = 0; i < 30; i++) {
        d[i] = urand();
        dp[i] = urand();
    }
    nm_contact_own_increment(ct, &fr, 10, y.nb, y.psi, d, dp);
    for (b = 0; b < 3; b++) {
        double work = 0.0, sg, Fn, scale = 0.0;
        for (k = 0; k < 10; k++) stress_g(S, V, y.grad + 3 * k, f + 3 * k);
        for (k = 0; k < 30; k++) scale += fabs(f[k]);
        nm_contact_project_forces(ct, &fr, betas[b], 10, y.nb, y.psi, y.grad, S, V, f);
        sum[0] = sum[1] = sum[2] = 0.0;
        for (k = 0; k < 10; k++)
            for (i = 0; i < 3; i++) sum[i] += f[3 * k + i];
        for (i = 0; i < 3; i++) CHECK(fabs(sum[i]) <= 1e-14 * scale, "beta %g: momentum %g", betas[b], sum[i]);
        nm_contact_other_force(ct, 0, 10, y.nb, y.grad, S, V, F);
        Fn = dot3(F, fr.n);
        Fo[0] = Fo[1] = Fo[2] = 0.0;
        for (k = 5; k < 10; k++)
            for (i = 0; i < 3; i++) Fo[i] += f[3 * k + i];
        for (i = 0; i < 3; i++)
            CHECK_NEAR(Fo[i], Fn * fr.n[i] + betas[b] * (F[i] - Fn * fr.n[i]), 1e-13 * scale);
        nm_contact_gradient(ct, &fr, betas[b], 10, y.nb, y.grad, d, dp, G);
        for (k = 0; k < 10; k++) {
            double du[3];
            nm_contact_node_increment(ct, &fr, betas[b], y.nb[k], d, dp, du);
            work += dot3(f + 3 * k, du);
        }
        sg = V * (S[0] * G[0] + S[1] * G[4] + S[2] * G[8] + S[3] * (G[1] + G[3]) + S[4] * (G[5] + G[7])
                  + S[5] * (G[2] + G[6]));
        for (k = 5; k < 10; k++) {   /* the slip term of the header */
            double rel[3], r, sb[3];
            for (i = 0; i < 3; i++) rel[i] = d[3 * k + i] - dp[3 * k + i] - fr.dbar[i];
            r = dot3(rel, fr.n);
            for (i = 0; i < 3; i++) rel[i] -= r * fr.n[i];
            stress_g(S, V, y.grad + 3 * k, sb);
            sg -= betas[b] * (1.0 - betas[b]) * dot3(rel, sb);
        }
        CHECK_NEAR(work, sg, 1e-12 * scale);
    }
    nm_contact_destroy(ct);
}

/* The trial "material" of the stick-fraction tests: sigma = -p I + 2 G_mod sym(G), or a
 * failing update when fail is set. */
struct nm_contact_trial {
    double p, gmod;
    int fail, calls;
};

static int fake_trial(nm_contact_trial *t, const double G[9], double sig[6], double *V)
{
    t->calls++;
    if (t->fail) return nm_fail(NULL, 0, "fake trial failure");
    sig[0] = -t->p + 2.0 * t->gmod * G[0];
    sig[1] = -t->p + 2.0 * t->gmod * G[4];
    sig[2] = -t->p + 2.0 * t->gmod * G[8];
    sig[3] = t->gmod * (G[1] + G[3]);
    sig[4] = t->gmod * (G[5] + G[7]);
    sig[5] = t->gmod * (G[2] + G[6]);
    *V = 1.0;
    return NM_OK;
}

static double fake_ratio(const nm_contact *ct, nm_contact_trial *t, const nm_contact_frame *fr, const synth *y,
                         const double *d, const double *dp, double beta)
{
    double G[9], sig[6], V, F[3];
    nm_contact_gradient(ct, fr, beta, 10, y->nb, y->grad, d, dp, G);
    fake_trial(t, G, sig, &V);
    nm_contact_other_force(ct, fr->bL, 10, y->nb, y->grad, sig, V, F);
    return nm_contact_coulomb_ratio(F, fr->n, beta, fr->mu);
}

/* Stick (a small tangential motion: beta = 1, one trial) and slip (a large one: beta is
 * the edge of the admissible set, Coulomb holds at beta and fails 1e-5 above it); a trial
 * that always fails gives beta = 0. */
NM_TEST(contact_stick_fraction_stick_slip_and_failed_trials)
{
    scene s;
    synth y;
    nm_contact *ct = synth_contact(&s, 2, 0.3);
    nm_contact_frame fr;
    nm_contact_trial t = {1.0, 10.0, 0, 0};
    double d[30], dp[30], beta, amp;
    int k, i, pass, calls;
    CHECK(ct != NULL, "create");
    if (!ct) return;
    synth_build(&y, -2.0, 0.5);
    CHECK(nm_contact_frame_at(ct, 0, 10, y.nb, y.psi, y.grad, &fr) == 1, "frame defined");
    CHECK_NEAR(fr.mu, 0.3, 1e-15);
    for (pass = 0; pass < 2; pass++) {
        amp = pass == 0 ? 1e-4 : 0.2;   /* tangential motion of the other body */
        memset(dp, 0, sizeof dp);
        memset(d, 0, sizeof d);
        for (k = 5; k < 10; k++)
            for (i = 0; i < 3; i++) d[3 * k + i] = amp * y.t[i] * (1.0 + 0.1 * k);
        nm_contact_own_increment(ct, &fr, 10, y.nb, y.psi, d, dp);
        t.calls = 0;
        beta = nm_contact_stick_fraction(ct, &fr, 10, y.nb, y.grad, d, dp, fake_trial, &t);
        calls = t.calls;
        CHECK(beta >= 0.0 && beta <= 1.0, "beta %g", beta);
        CHECK(fake_ratio(ct, &t, &fr, &y, d, dp, beta) <= 1.0, "amp %g: Coulomb fails at beta %g", amp, beta);
        if (pass == 0) {
            CHECK(beta == 1.0 && calls == 1, "stick: beta %g after %d trials", beta, calls);
        } else {
            CHECK(beta < 1.0 && beta > 0.0, "slip: beta %g", beta);
            CHECK(fake_ratio(ct, &t, &fr, &y, d, dp, beta + 1e-5) > 1.0, "slip: beta %g is not the edge", beta);
        }
    }
    t.fail = 1;
    beta = nm_contact_stick_fraction(ct, &fr, 10, y.nb, y.grad, d, dp, fake_trial, &t);
    CHECK(beta == 0.0, "failing trials: beta %g", beta);
    nm_contact_destroy(ct);
}

/* Coulomb measure: beta |P_t F| / (mu |n.F|) in compression, +inf in tension, 0 without
 * a transmitted tangential part. */
NM_TEST(contact_coulomb_ratio_compression_tension_and_nothing)
{
    const double n[3] = {0.0, 0.0, 1.0};
    const double Fc[3] = {3.0, 4.0, -2.0}, Ft[3] = {3.0, 4.0, 2.0};
    CHECK_NEAR(nm_contact_coulomb_ratio(Fc, n, 0.5, 0.3), 0.5 * 5.0 / (0.3 * 2.0), 1e-14);
    CHECK(nm_contact_coulomb_ratio(Ft, n, 0.5, 0.3) == HUGE_VAL, "tension with beta > 0 must be inadmissible");
    CHECK(nm_contact_coulomb_ratio(Ft, n, 0.0, 0.3) == 0.0, "beta 0 transmits nothing tangential");
    CHECK(nm_contact_coulomb_ratio(Fc, n, 0.0, 0.0) == 0.0, "frictionless, beta 0");
}

/* Unprojected points: ICONTACT 1 records the force sent to the other body (normal part 2);
 * an ICONTACT 2 point without a frame is counted as skipped and records no force. */
NM_TEST(contact_raw_points_record_statistics_only)
{
    scene s;
    synth y;
    nm_contact_stats st;
    int icontact;
    for (icontact = 1; icontact <= 2; icontact++) {
        nm_contact *ct = synth_contact(&s, icontact, 0.3);
        CHECK(ct != NULL, "create");
        if (!ct) return;
        synth_build(&y, -2.0, 5.0);
        nm_contact_begin_step(ct);
        nm_contact_record_raw(ct, 0, 10, y.nb, y.psi, y.grad, y.f);
        nm_contact_get_stats(ct, &st);
        CHECK(st.points == 1, "ICONTACT %d: points %d", icontact, st.points);
        if (icontact == 1) {
            CHECK_NEAR(nm_contact_normal_force(ct), 2.0, 1e-12);
            CHECK_NEAR(st.ft_sum, 5.0, 1e-12);
            CHECK(st.pairs == 1 && st.skipped == 0, "pairs %d skipped %d", st.pairs, st.skipped);
        } else {
            CHECK(st.skipped == 1 && st.pairs == 0 && st.fn_sum == 0.0, "skipped %d pairs %d fn %g",
                  st.skipped, st.pairs, st.fn_sum);
        }
        nm_contact_destroy(ct);
    }
}

/* ---- normals on a lattice split by a plane ------------------------------------------ */

#define LAT 13   /* lattice points per direction, spacing 1 */

typedef struct {
    scene s;
    double x[3 * LAT * LAT * LAT];
    nm_kernel kern;
} lattice;

/* Body 1 where p.(x - c) > 0, body 0 elsewhere (plane through c with unit normal p). */
static void lattice_build(lattice *lt, int icontact, const double p[3], const double c[3], double a0)
{
    int i, j, k, id = 0;
    scene_init(&lt->s, 2, icontact, NULL, LAT * LAT * LAT, a0);
    for (i = 0; i < LAT; i++)
        for (j = 0; j < LAT; j++)
            for (k = 0; k < LAT; k++, id++) {
                double *xi = lt->x + 3 * id;
                xi[0] = i;
                xi[1] = j;
                xi[2] = k;
                lt->s.body[id] =
                    p[0] * (xi[0] - c[0]) + p[1] * (xi[1] - c[1]) + p[2] * (xi[2] - c[2]) > 0.0 ? 1 : 0;
            }
    nm_kernel_from_ispline(3, &lt->kern);   /* cubic, rectangular */
}

/* Shepard functions at node L over every node whose support covers x_L. */
static int shepard(const lattice *lt, int L, int *nb, double *psi, double *grad)
{
    int I, cnt = 0, k, d;
    double W = 0.0, dW[3] = {0, 0, 0}, w[512], dw[3 * 512];
    const double *xL = lt->x + 3 * L;
    for (I = 0; I < lt->s.m.n; I++) {
        double z[3], g[3], wi;
        for (d = 0; d < 3; d++) z[d] = xL[d] - lt->x[3 * I + d];
        wi = nm_window(&lt->kern, z, lt->s.a + 3 * I, g);
        if (wi <= 0.0 && g[0] == 0.0 && g[1] == 0.0 && g[2] == 0.0) continue;
        if (cnt == 512) return -1;
        nb[cnt] = I;
        w[cnt] = wi;
        for (d = 0; d < 3; d++) {
            dw[3 * cnt + d] = g[d];
            dW[d] += g[d];
        }
        W += wi;
        cnt++;
    }
    for (k = 0; k < cnt; k++) {
        psi[k] = w[k] / W;
        for (d = 0; d < 3; d++) grad[3 * k + d] = (dw[3 * k + d] * W - w[k] * dW[d]) / (W * W);
    }
    return cnt;
}

/* Largest angle (degrees) between the contact normal and the plane normal (outward of
 * the node's body) over the interior nodes within dist of the plane.  *count: nodes. */
static double worst_angle(lattice *lt, nm_contact *ct, const double p[3], const double c[3], double dist,
                          int *count, int *undefined)
{
    int L, nb[512], nnb;
    double psi[512], grad[3 * 512], worst = 0.0;
    *count = 0;
    *undefined = 0;
    for (L = 0; L < lt->s.m.n; L++) {
        const double *xL = lt->x + 3 * L;
        double s = p[0] * (xL[0] - c[0]) + p[1] * (xL[1] - c[1]) + p[2] * (xL[2] - c[2]);
        double n[3], out[3], cosang;
        int d, inner = 1;
        for (d = 0; d < 3; d++)
            if (xL[d] < 3.0 || xL[d] > LAT - 4.0) inner = 0;   /* away from the lattice's faces */
        if (!inner || fabs(s) > dist) continue;
        nnb = shepard(lt, L, nb, psi, grad);
        if (nnb <= 0) continue;
        (*count)++;
        if (!nm_contact_normal(ct, L, nnb, nb, psi, grad, n)) {
            (*undefined)++;
            continue;
        }
        for (d = 0; d < 3; d++) out[d] = lt->s.body[L] == 0 ? p[d] : -p[d];
        cosang = dot3(n, out);
        if (cosang > 1.0) cosang = 1.0;
        if (acos(cosang) * 180.0 / 3.14159265358979323846 > worst)
            worst = acos(cosang) * 180.0 / 3.14159265358979323846;
    }
    return worst;
}

static void normal_case(int icontact, const double p_in[3], const double c[3], double tol_deg, const char *what)
{
    lattice *lt = calloc(1, sizeof *lt);
    nm_contact *ct = NULL;
    double p[3], pn = nrm3(p_in), worst;
    int d, count, undefined;
    if (!lt) {
        CHECK(0, "out of memory");
        return;
    }
    for (d = 0; d < 3; d++) p[d] = p_in[d] / pn;
    /* knot spacing 1.5 -> cubic half-width 3: points see 2 layers across the plane */
    lattice_build(lt, icontact < 0 ? 2 : icontact, p, c, 3.0);
    CHECK(nm_contact_create(&lt->s.c, &lt->s.m, &ct) == NM_OK && ct, "create");
    if (ct) {
        nm_contact_set_positions(ct, lt->x);
        if (icontact < 0) nm_contact_set_normal_kind(ct, -icontact);   /* ICONTACT 2, that normal */
        worst = worst_angle(lt, ct, p, c, 1.5, &count, &undefined);
        printf("  %s: %d points within 1.5 spacings of the plane, worst angle %.3g deg (tolerance %g)\n",
               what, count, worst, tol_deg);
        CHECK(count >= 20, "%s: only %d points tested", what, count);
        CHECK(undefined == 0, "%s: normal undefined at %d points", what, undefined);
        CHECK(worst <= tol_deg, "%s: worst angle %g deg > %g", what, worst, tol_deg);
        nm_contact_destroy(ct);
    }
    free(lt);
}

/* Axis-aligned plane between two lattice layers: the lattice is symmetric about every
 * point's tangential lines, so the normal is exact to round-off (tolerance 1e-6 deg).
 * Tilted plane through the lattice (normal (1, 2, 2)/3): the interface is a staircase on
 * the scale of the spacing and the normal an average over a support of +-3 spacings.
 * Measured worst angles over the 177 points within 1.5 spacings: level set 1.37 deg,
 * orientation 3.93 deg; tolerances 3 and 6 deg. */
NM_TEST(contact_levelset_normal_of_two_half_spaces)
{
    const double px[3] = {1.0, 0.0, 0.0}, cx[3] = {6.5, 6.0, 6.0};
    const double pt[3] = {1.0, 2.0, 2.0}, ctilt[3] = {6.2, 6.1, 6.05};
    normal_case(2, px, cx, 1e-6, "level set, plane x = 6.5");
    normal_case(2, pt, ctilt, 3.0, "level set, tilted plane (1,2,2)/3");
}

NM_TEST(contact_orientation_normal_of_two_half_spaces)
{
    const double px[3] = {0.0, 0.0, 1.0}, cx[3] = {6.0, 6.0, 5.5};
    const double pt[3] = {1.0, 2.0, 2.0}, ctilt[3] = {6.2, 6.1, 6.05};
    normal_case(3, px, cx, 1e-6, "orientation, plane z = 5.5");
    normal_case(3, pt, ctilt, 6.0, "orientation, tilted plane (1,2,2)/3");
}

/* The kernel-density normal (--contact-normal=density) on the same two half-spaces:
 * exact on the axis-aligned plane; on the tilted plane 0.864 deg worst over the 177 points
 * (the level set 1.37): tolerance 2 deg. */
NM_TEST(contact_density_normal_of_two_half_spaces)
{
    const double px[3] = {0.0, 0.0, 1.0}, cx[3] = {6.0, 6.0, 5.5};
    const double pt[3] = {1.0, 2.0, 2.0}, ctilt[3] = {6.2, 6.1, 6.05};
    normal_case(-NM_CNORMAL_DENSITY, px, cx, 1e-6, "density, plane z = 5.5");
    normal_case(-NM_CNORMAL_DENSITY, pt, ctilt, 2.0, "density, tilted plane (1,2,2)/3");
}

/* A face pressed on a plate, ending at a rim with empty space beside it (the Taylor
 * bar's impact face): plate z <= 5 (body 0), block z >= 6 and x <= 6 (body 1), nothing
 * at z >= 6, x > 6.  The contact plane is z = 5.5 everywhere; the tilt of the normal from
 * -z (block points) or +z (plate points) at the rim x = 6, y = 6 and beside it. */
static double rim_tilt(int kind, double xr, double zr)
{
    lattice *lt = calloc(1, sizeof *lt);
    nm_contact *ct = NULL;
    int i, j, k, n = 0, L = -1, nb[512], nnb;
    double psi[512], grad[3 * 512], nrm[3], tilt = -1.0;
    if (!lt) return -1.0;
    scene_init(&lt->s, 2, 2, NULL, LAT * LAT * LAT, 3.0);
    for (i = 0; i < LAT; i++)
        for (j = 0; j < LAT; j++)
            for (k = 0; k < LAT; k++) {
                if (k >= 6 && i > 6) continue;   /* empty beside the rim */
                lt->x[3 * n] = i;
                lt->x[3 * n + 1] = j;
                lt->x[3 * n + 2] = k;
                lt->s.body[n] = k >= 6 ? 1 : 0;
                if (i == (int)xr && j == 6 && k == (int)zr) L = n;
                n++;
            }
    lt->s.m.n = n;
    nm_kernel_from_ispline(3, &lt->kern);
    if (L >= 0 && nm_contact_create(&lt->s.c, &lt->s.m, &ct) == NM_OK && ct) {
        nm_contact_set_positions(ct, lt->x);
        nm_contact_set_normal_kind(ct, kind);
        nnb = shepard(lt, L, nb, psi, grad);
        if (nnb > 0 && nm_contact_normal(ct, L, nnb, nb, psi, grad, nrm))
            tilt = acos(fabs(nrm[2]) > 1.0 ? 1.0 : fabs(nrm[2])) * 180.0 / 3.14159265358979323846;
        nm_contact_destroy(ct);
    }
    free(lt);
    return tilt;
}

/* Measured (degrees; cubic kernel of half-width 3 spacings, Shepard functions):
 *                                          level set   density
 *   plate point under the rim (6, 6, 5)        15.6      10.2
 *   plate point beside the rim (7, 6, 5)       35.8      13.1
 *   block point at the rim (6, 6, 6)           15.6      22.3
 *   block point one spacing inside (5, 6, 6)    3.0       6.6
 * The level set tilts most at the plate points beside the rim, where the row reaches the
 * empty space above the plate: there the density normal tilts less than 0.7 times as much
 * (asserted).  At the block's own rim points it tilts more (its own corner enters
 * -grad rho_own): asserted below 25 degrees, so that a change shows.  Which matters for
 * the Taylor bar is measured in VALIDATION.md 4c. */
NM_TEST(contact_density_normal_at_a_rim)
{
    static const double plate[2][2] = {{6, 5}, {7, 5}}, block[2][2] = {{6, 6}, {5, 6}};
    int p;
    for (p = 0; p < 2; p++) {
        double ls = rim_tilt(NM_CNORMAL_LEVELSET, plate[p][0], plate[p][1]);
        double de = rim_tilt(NM_CNORMAL_DENSITY, plate[p][0], plate[p][1]);
        printf("  plate point (%g, 6, %g): tilt level set %.3g deg, density %.3g deg\n", plate[p][0], plate[p][1], ls, de);
        CHECK(ls >= 0.0 && de >= 0.0, "normal undefined at (%g, 6, %g)", plate[p][0], plate[p][1]);
        CHECK(de < 0.7 * ls, "(%g, 6, %g): density tilt %g deg not under 0.7 x the level set's %g",
              plate[p][0], plate[p][1], de, ls);
    }
    for (p = 0; p < 2; p++) {
        double ls = rim_tilt(NM_CNORMAL_LEVELSET, block[p][0], block[p][1]);
        double de = rim_tilt(NM_CNORMAL_DENSITY, block[p][0], block[p][1]);
        printf("  block point (%g, 6, %g): tilt level set %.3g deg, density %.3g deg\n", block[p][0], block[p][1], ls, de);
        CHECK(ls >= 0.0 && de >= 0.0 && de < 25.0, "(%g, 6, %g): density tilt %g deg", block[p][0], block[p][1], de);
    }
}

/* Frictionless projected forces on the split lattice: the force the other body receives
 * is along the plane normal (the normal, used end to end through the frame). */
NM_TEST(contact_frictionless_lattice_force_along_plane_normal)
{
    lattice *lt = calloc(1, sizeof *lt);
    nm_contact *ct = NULL;
    const double p[3] = {1.0, 0.0, 0.0}, c[3] = {6.5, 6.0, 6.0};
    int nb[512], nnb, L, k, d, tested = 0;
    double psi[512], grad[3 * 512], f[3 * 512];
    const double sig[6] = {-2.0, -0.5, -0.7, 0.9, 0.2, -0.4};   /* compressive along x, with shear */
    if (!lt) return;
    lattice_build(lt, 2, p, c, 3.0);
    CHECK(nm_contact_create(&lt->s.c, &lt->s.m, &ct) == NM_OK && ct, "create");
    if (!ct) {
        free(lt);
        return;
    }
    for (L = 0; L < lt->s.m.n; L++) {
        const double *xL = lt->x + 3 * L;
        double F[3];
        if (xL[0] != 6.0 || xL[1] < 4.0 || xL[1] > 8.0 || xL[2] < 4.0 || xL[2] > 8.0) continue;
        nnb = shepard(lt, L, nb, psi, grad);
        for (k = 0; k < nnb; k++) {   /* f_k = sigma b_k (V_L = 1) */
            const double *g = grad + 3 * k;
            f[3 * k] = sig[0] * g[0] + sig[3] * g[1] + sig[5] * g[2];
            f[3 * k + 1] = sig[3] * g[0] + sig[1] * g[1] + sig[4] * g[2];
            f[3 * k + 2] = sig[5] * g[0] + sig[4] * g[1] + sig[2] * g[2];
        }
        {
            nm_contact_frame fr;
            CHECK(nm_contact_frame_at(ct, L, nnb, nb, psi, grad, &fr) == 1, "frame at point %d", L);
            nm_contact_project_forces(ct, &fr, 0.0, nnb, nb, psi, grad, sig, 1.0, f);
        }
        F[0] = F[1] = F[2] = 0.0;
        for (k = 0; k < nnb; k++)
            if (lt->s.body[nb[k]] == 1)
                for (d = 0; d < 3; d++) F[d] += f[3 * k + d];
        CHECK(F[0] < 0.0, "compressive pair lost its normal force (F_x = %g)", F[0]);
        CHECK(fabs(F[1]) <= 1e-12 * fabs(F[0]) && fabs(F[2]) <= 1e-12 * fabs(F[0]),
              "tangential part left: %g %g (normal %g)", F[1], F[2], F[0]);
        tested++;
    }
    CHECK(tested == 25, "tested %d points", tested);
    nm_contact_destroy(ct);
    free(lt);
}

/* ---- integration tests with the semi-Lagrangian solver -------------------------------
 *
 * Cases built with `nmap prepro` from .shape files with two bodies, run in-process
 * (nm_case_load / nm_case_discretize / nm_solver_init / nm_solver_step).  They need the
 * semi-Lagrangian solver (src/force_semilag.c); they print a message and skip ONLY when
 * that file does not exist in the tree. */

static int semilag_missing(const char *test)
{
    FILE *f = fopen("src/force_semilag.c", "r");
    if (f) {
        fclose(f);
        return 0;
    }
    printf("  SKIP %s: src/force_semilag.c (semi-Lagrangian solver) does not exist yet\n", test);
    return 1;
}

/* Control file of two elastic bodies (groups 1 = nodes 1..n1, 2 = the rest), LSEMI = 1. */
static void write_two_body_control(const char *path, int n1, int n2, int icontact, double scale, double fric,
                                   double E, double nu, double rho, double tend, double dt,
                                   const double v1[3], const double v2[3])
{
    char text[4096];
    snprintf(text, sizeof text,
             "* RKPM Parameter\n# NORDER ISPLINE IDILA CMESH\n1 3 1 H\n# DCJP\n0.5 0.5 0.5\n"
             "* Logical Parameters\n1 0 0 0 1 0 %d\n10\n"
             "* Output Control\n1000000 1 1 0 0 0 0 0\n"
             "* Node Group Definition\n2\n1 1 1 %d 1\n2 1 %d %d 1\n"
             "* Body Set\n2\n1 1 %.17g %.17g\n2 2 %.17g %.17g\n"
             "* Material Set\n2\n1 1 1\n2 1 2\n1 %.17g %.17g %.17g 0.0\n2 %.17g %.17g %.17g 0.0\n"
             "* Time Integration\n0.0 %.17g %.17g\n0.5\n0 0\n0 0\n0 0 0\n"
             "* Initial Displacement\n0\n"
             "* Initial Velocity\n2\n1 1 %.17g %.17g %.17g\n2 2 %.17g %.17g %.17g\n"
             "* End\n",
             icontact, n1, n1 + 1, n1 + n2, scale, fric, scale, fric, E, nu, rho, E, nu, rho, tend, dt,
             v1[0], v1[1], v1[2], v2[0], v2[1], v2[2]);
    nm_test_write_file(path, text);
}

static int build_case(const char *name, const char *shape, const char *control_path, char *dir, size_t cap)
{
    char sh[1024];
    snprintf(dir, cap, "%s/%s", nm_test_tmpdir, name);
    snprintf(sh, sizeof sh, "%s/%s.shape", nm_test_tmpdir, name);
    nm_test_write_file(sh, shape);
    nm_test_system("rm -rf %s", dir);
    return nm_test_system("%s prepro %s %s -o %s > %s/%s.prepro.log 2>&1", nm_test_nmap, sh, control_path, dir,
                          nm_test_tmpdir, name);
}

static int open_case(const char *dir, nm_case *cs)
{
    nm_case_options opt = {0, 0, 0, 0, 0.0};
    if (nm_case_load(dir, cs) != NM_OK) return NM_ERR;
    return nm_case_discretize(cs, &opt);
}

/* Momentum of the nodes [lo, hi) (all three components). */
static void momentum(const nm_solver *s, int lo, int hi, double P[3])
{
    int i;
    P[0] = P[1] = P[2] = 0.0;
    for (i = lo; i < hi; i++) {
        P[0] += s->mdl->mass[i] * s->v[3 * i];
        P[1] += s->mdl->mass[i] * s->v[3 * i + 1];
        P[2] += s->mdl->mass[i] * s->v[3 * i + 2];
    }
}

/* Smallest distance between a node of [a0, a1) and one of [b0, b1), current x = X + d. */
static double closest_approach(const nm_solver *s, int a0, int a1, int b0, int b1)
{
    const double *X = s->mdl->X;
    double best = HUGE_VAL;
    int i, j, d;
    for (i = a0; i < a1; i++)
        for (j = b0; j < b1; j++) {
            double r2 = 0.0;
            for (d = 0; d < 3; d++) {
                double z = X[3 * i + d] + s->d[3 * i + d] - X[3 * j + d] - s->d[3 * j + d];
                r2 += z * z;
            }
            if (r2 < best) best = r2;
        }
    return sqrt(best);
}

/* Two identical elastic bars (length L = 1, 0.2 x 0.2 section, spacing h = 0.05, 21 x 5 x 5
 * nodes each), E = 1e4, nu = 0, rho = 1 (c = 100), moving toward each other at 2 each;
 * the facing particle layers start 2h apart.  Cubic kernel, knot 0.501 h x body scale 1.5:
 * support half-width 1.5 h, which is the contact length scale.  dt = 0.2 h / c.
 * 1-D theory for identical bars: a force rho c v0 A for 2L/c, then the velocities reverse.
 * The kernel gap element adds a ramp at each end of the pulse, lasting about the time the
 * surfaces take to cross the insulation layer (measured: about 80 steps, 0.4 x 2L/c, each),
 * so the duration compared with 2L/c is the full width at half maximum of the force on
 * bar 1 (dP1/dt), which a symmetric ramp does not change.  Checks:
 *  - total momentum (3 components) zero to 1e-12 M v0 at every step;
 *  - the pulse starts and ends within the run (force above 2 % of its peak);
 *  - half-maximum duration within 10 % of 2L/c;  peak force within 10 % of rho c v0 A;
 *  - bar 1's mean velocity after separation within 5 % of -v0;
 *  - the closest approach of the two bodies' particles never below 0.5 h (the
 *    half-spacing volumes of the particles overlap by at most half a spacing).
 * Set NM_CONTACT_TRACE to print the history every 10 steps. */
static void two_bars(int icontact)
{
    const double h = 0.05, E = 1.0e4, rho = 1.0, v0 = 2.0, L = 1.0;
    const double c = sqrt(E / rho), dt = 0.2 * h / c, tend = 0.045;
    const double va[3] = {v0, 0.0, 0.0}, vb[3] = {-v0, 0.0, 0.0};
    char ctl[512], dir[512], name[64];
    nm_case cs;
    nm_solver s;
    int n1 = 21 * 5 * 5, n, step, first = -1, last = -1, rc = NM_OK, nstep;
    double M1 = 0.0, Mtot = 0.0, P[3], P1[3], P1old, dmin = HUGE_VAL, perr = 0.0, fpeak = 0.0, *force;
    snprintf(name, sizeof name, "bars%d", icontact);
    snprintf(ctl, sizeof ctl, "%s/%s_ctl.dat", nm_test_tmpdir, name);
    write_two_body_control(ctl, n1, n1, icontact, 1.5, 0.0, E, 0.0, rho, tend, dt, va, vb);
    CHECK(build_case(name, "box 0 0 0 1 0.2 0.2 21 5 5\nbox 1.1 0 0 2.1 0.2 0.2 21 5 5\n", ctl, dir, sizeof dir) == 0,
          "prepro failed (see %s/%s.prepro.log)", nm_test_tmpdir, name);
    if (open_case(dir, &cs) != NM_OK) {
        CHECK(0, "case: %s", nm_errmsg());
        nm_clear_error();
        return;
    }
    n = cs.mdl.n;
    CHECK(n == 2 * n1, "nodes %d", n);
    if (nm_solver_init(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, dt, NM_BC_COEFFICIENT) != NM_OK) {
        CHECK(0, "init: %s", nm_errmsg());
        nm_clear_error();
        nm_case_free(&cs);
        return;
    }
    CHECK(s.sl && s.sl->ct != NULL, "the solver created no contact object");
    for (step = 0; step < n; step++) {
        Mtot += cs.mdl.mass[step];
        if (step < n1) M1 += cs.mdl.mass[step];
    }
    nstep = s.nstep;
    force = calloc((size_t)nstep + 1, sizeof(double));
    momentum(&s, 0, n1, P1);
    P1old = P1[0];
    for (step = 1; step <= nstep && rc == NM_OK && force; step++) {
        double e;
        rc = nm_solver_step(&s);
        if (rc != NM_OK) break;
        momentum(&s, 0, n, P);
        e = sqrt(P[0] * P[0] + P[1] * P[1] + P[2] * P[2]);
        if (e > perr) perr = e;
        momentum(&s, 0, n1, P1);
        force[step] = (P1[0] - P1old) / dt;
        P1old = P1[0];
        if (fabs(force[step]) > fpeak) fpeak = fabs(force[step]);
        e = closest_approach(&s, n1 - 25 * 3, n1, n1, n1 + 25 * 3);   /* the three facing layers */
        if (e < dmin) dmin = e;
        if (getenv("NM_CONTACT_TRACE") && step % 10 == 0) { nm_contact_stats st; nm_contact_get_stats(s.sl->ct, &st); printf("    step %d force %.4g  P1/M1 %.4f  dist %.3f h  fn %.4g pts %d tension %d\n", step, force[step], P1[0]/M1, e/h, st.fn_sum, st.points, st.tension); }
    }
    CHECK(rc == NM_OK, "step %d: %s", step, nm_errmsg());
    nm_clear_error();
    if (force && rc == NM_OK) {
        double T, Thalf, v1, F1d = rho * c * v0 * 0.2 * 0.2;
        int h0 = -1, h1 = -1;
        for (step = 1; step <= nstep; step++) {
            if (fabs(force[step]) > 0.02 * fpeak) {
                if (first < 0) first = step;
                last = step;
            }
            if (fabs(force[step]) >= 0.5 * fpeak) {
                if (h0 < 0) h0 = step;
                h1 = step;
            }
        }
        T = (double)(last - first + 1) * dt;
        Thalf = (double)(h1 - h0 + 1) * dt;
        v1 = P1[0] / M1;
        printf("  ICONTACT %d: max |P| %.3g (M v0 = %.3g); force above 2 %% of peak: steps %d..%d = %.4g s;\n"
               "    half-maximum duration %.4g s = %.3f x 2L/c (2L/c = %.4g); peak force %.4g (rho c v0 A = %.4g);\n"
               "    bar 1 final velocity %.4g (-v0 = %.4g); closest approach %.4g h\n",
               icontact, perr, Mtot * v0, first, last, T, Thalf, Thalf / (2.0 * L / c), 2.0 * L / c, fpeak, F1d,
               v1, -v0, dmin / h);
        CHECK(perr <= 1e-12 * Mtot * v0, "momentum error %.3g > 1e-12 M v0", perr);
        CHECK(first > 0 && last < nstep, "contact must start and end within the run (%d..%d of %d)", first, last,
              nstep);
        CHECK(fabs(Thalf / (2.0 * L / c) - 1.0) <= 0.10, "half-maximum duration %.4g vs 2L/c %.4g", Thalf,
              2.0 * L / c);
        CHECK(fabs(fpeak / F1d - 1.0) <= 0.10, "peak force %.4g vs rho c v0 A %.4g", fpeak, F1d);
        CHECK(fabs(v1 + v0) <= 0.05 * v0, "rebound velocity %.4g, expected %.4g", v1, -v0);
        CHECK(dmin >= 0.5 * h, "closest approach %.4g h < 0.5 h", dmin / h);
    }
    free(force);
    nm_solver_free(&s);
    nm_case_free(&cs);
}

/* The same two bars with --contact-method=penalty (contact_penalty.h; Hertz, centre line,
 * adaptive step at the default safety): rows of one body each, so only the pair forces
 * act across.  Checks: the bars stay apart (the contact radii are h/2 each, so the pair
 * force starts at h; no facing pair closer than 0.25 h, i.e. an overlap of at most 3/4 of
 * the reach; measured 0.451 h), momentum exact to 1e-12 M v0, the
 * pulse starts and ends within the run, bar 1 rebounds at -v0 within 5 %, the energy
 * balances to 1e-3 and the contact's work returns to 0 after the separation (1e-3 of the
 * kinetic energy: the centre-line force is a potential one). */
NM_TEST(contact_two_bars_penalty_contact_keeps_them_apart)
{
    const double h = 0.05, E = 1.0e4, rho = 1.0, v0 = 2.0, tend = 0.045, dt = 0.2 * h / 100.0;
    const double va[3] = {v0, 0.0, 0.0}, vb[3] = {-v0, 0.0, 0.0};
    char ctl[512], dir[512];
    nm_case cs;
    nm_solver s;
    nm_semilag_options so;
    int n1 = 21 * 5 * 5, step, rc = NM_OK, contact_steps = 0, last = 0;
    double M1 = 0.0, Mtot = 0.0, P[3], P1[3], dmin = HUGE_VAL, perr = 0.0;
    if (semilag_missing("contact_two_bars_penalty_contact_keeps_them_apart")) return;
    snprintf(ctl, sizeof ctl, "%s/barspen_ctl.dat", nm_test_tmpdir);
    write_two_body_control(ctl, n1, n1, 2, 1.5, 0.0, E, 0.0, rho, tend, dt, va, vb);
    CHECK(build_case("barspen", "box 0 0 0 1 0.2 0.2 21 5 5\nbox 1.1 0 0 2.1 0.2 0.2 21 5 5\n", ctl, dir, sizeof dir) == 0,
          "prepro failed (see %s/barspen.prepro.log)", nm_test_tmpdir);
    if (open_case(dir, &cs) != NM_OK) {
        CHECK(0, "case: %s", nm_errmsg());
        nm_clear_error();
        return;
    }
    memset(&so, 0, sizeof so);
    so.penalty.method = NM_CMETHOD_PENALTY;
    so.dt_safety = nm_dt_default_safety(1, 0);
    so.dt_crit0 = cs.dt.dt_crit;
    if (nm_solver_init_ex(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, dt, NM_BC_COEFFICIENT, &so) != NM_OK) {
        CHECK(0, "init: %s", nm_errmsg());
        nm_clear_error();
        nm_case_free(&cs);
        return;
    }
    CHECK(s.sl && s.sl->ct && s.sl->pen, "the solver created no penalty contact");
    for (step = 0; step < cs.mdl.n; step++) {
        Mtot += cs.mdl.mass[step];
        if (step < n1) M1 += cs.mdl.mass[step];
    }
    for (step = 1; !nm_solver_done(&s) && rc == NM_OK; step++) {
        nm_penalty_stats st;
        double e;
        rc = nm_solver_step(&s);
        if (rc != NM_OK) break;
        momentum(&s, 0, cs.mdl.n, P);
        e = sqrt(P[0] * P[0] + P[1] * P[1] + P[2] * P[2]);
        if (e > perr) perr = e;
        e = closest_approach(&s, n1 - 25 * 3, n1, n1, n1 + 25 * 3);
        if (e < dmin) dmin = e;
        nm_penalty_get_stats(s.sl->pen, &st);
        if (st.pairs > 0) {
            contact_steps++;
            last = step;
        }
    }
    CHECK(rc == NM_OK, "step %d: %s", step, nm_errmsg());
    nm_clear_error();
    momentum(&s, 0, n1, P1);
    printf("  penalty contact: %d steps, %d in contact (the last %d); max |P| %.3g (M v0 %.3g); bar 1 velocity %.4g;\n"
           "    closest approach %.4g h; energy balance %.3g, contact work at the end %.3g (kinetic %.4g)\n",
           step - 1, contact_steps, last, perr, Mtot * v0, P1[0] / M1, dmin / h, s.en.error, s.en.contact, s.en.kinetic);
    CHECK(contact_steps > 10 && last < step - 10, "contact must start and end within the run (%d steps, last %d of %d)",
          contact_steps, last, step - 1);
    CHECK(perr <= 1e-12 * Mtot * v0, "momentum error %.3g > 1e-12 M v0", perr);
    CHECK(dmin >= 0.25 * h, "closest approach %.4g h < 0.25 h", dmin / h);
    CHECK(fabs(P1[0] / M1 + v0) <= 0.05 * v0, "rebound velocity %.4g, expected %.4g", P1[0] / M1, -v0);
    CHECK(s.en.error <= 1e-3, "energy balance %.3g", s.en.error);
    CHECK(fabs(s.en.contact) <= 1e-3 * s.en.kinetic, "contact work %.3g left after the separation", s.en.contact);
    nm_solver_free(&s);
    nm_case_free(&cs);
}

NM_TEST(contact_two_bars_natural_kernel_contact)
{
    if (semilag_missing("contact_two_bars_natural_kernel_contact")) return;
    two_bars(1);
}

NM_TEST(contact_two_bars_levelset_contact)
{
    if (semilag_missing("contact_two_bars_levelset_contact")) return;
    two_bars(2);
}

NM_TEST(contact_two_bars_orientation_contact)
{
    if (semilag_missing("contact_two_bars_orientation_contact")) return;
    two_bars(3);
}

/* A 5 x 5 x 5 block (spacing 0.05) thrown at v = (2, 0, -2) onto a plate of fixed
 * particles (25 x 13 x 3), both FRIC_COEFF 0.3 (mu = 0.3), ICONTACT = 2, no gravity; the
 * facing layers start 2h apart.  The impulse needed to stop the sliding (M vx) exceeds
 * mu times the normal impulse (about 2 M vz), so the block slides through the impact.
 * Checks: at every step the largest |F_t| / (mu |F_n|) of the statistics is <= 1 (+1e-9);
 * contact happens (normal force > 0 on some steps, slip recorded); friction decelerates
 * the block (tangential momentum decreases), by 0.8 to 1.05 times mu times the normal
 * impulse.  (Measured, with the friction in the kinematics: ratio 0.984, energy balance
 * 1.2e-5, rebound vz = 2.40 > 2 while the tangential speed falls from 2 to 0.70 and the
 * block's kinetic energy from 0.032 to 0.025; docs/notes/contact.md.) */
static void sliding_block(int icontact, int integration, int cnormal)
{
    nm_semilag_options so;
    const double h = 0.05, dt = 0.2 * h / 100.0, mu = 0.3;
    const double vb[3] = {2.0, 0.0, -2.0};
    char dir[1400];
    nm_case cs;
    nm_solver s;
    int nb = 125, step, rc = NM_OK, contact_steps = 0, slips = 0;
    double worst = 0.0, P0[3], P[3], fnmax = 0.0;
    if (semilag_missing("contact_block_sliding_on_frictional_plate")) return;
    {   /* the case of nmap verify's contact_sliding_block rows */
        nm_verify_ctx ctx;
        char name[32];
        memset(&ctx, 0, sizeof ctx);
        snprintf(ctx.dir, sizeof ctx.dir, "%s", nm_test_tmpdir);
        snprintf(ctx.nmap, sizeof ctx.nmap, "%s", nm_test_nmap);
        snprintf(name, sizeof name, "slide%d", icontact);
        CHECK(nm_verify_build_sliding_block(&ctx, name, icontact, dir, sizeof dir) == NM_OK, "%s", nm_errmsg());
    }
    if (open_case(dir, &cs) != NM_OK) {
        CHECK(0, "case: %s", nm_errmsg());
        nm_clear_error();
        return;
    }
    memset(&so, 0, sizeof so);
    so.integration = integration;
    so.contact_normal = cnormal;
    if (nm_solver_init_ex(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, dt, NM_BC_COEFFICIENT, &so) != NM_OK) {
        CHECK(0, "init: %s", nm_errmsg());
        nm_clear_error();
        nm_case_free(&cs);
        return;
    }
    CHECK(s.sl && s.sl->ct != NULL, "the solver created no contact object");
    momentum(&s, 0, nb, P0);
    for (step = 1; step <= s.nstep && rc == NM_OK; step++) {
        nm_contact_stats st;
        rc = nm_solver_step(&s);
        if (rc != NM_OK) break;
        nm_contact_get_stats(s.sl->ct, &st);
        if (st.fn_sum > 0.0) contact_steps++;
        if (st.fn_sum > fnmax) fnmax = st.fn_sum;
        slips += st.slip;
        if (st.ratio_max > worst) worst = st.ratio_max;
    }
    CHECK(rc == NM_OK, "step %d: %s", step, nm_errmsg());
    nm_clear_error();
    momentum(&s, 0, nb, P);
    printf("  sliding block, ICONTACT %d: %d contact steps, %d slipping pairs, worst |Ft|/(mu|Fn|) %.6f, peak normal sum %.4g,\n"
           "    block momentum change (%.4g, %.4g, %.4g) of (%.4g, 0, %.4g): |dPx| / (mu dPz) = %.3f\n",
           icontact, contact_steps, slips, worst, fnmax, P[0] - P0[0], P[1] - P0[1], P[2] - P0[2], P0[0], P0[2],
           fabs(P[0] - P0[0]) / (mu * fabs(P[2] - P0[2])));
    printf("    energy: kinetic %.6g, internal work %.6g, balance error %.3g; block vz after %.4g\n", s.en.kinetic,
           s.en.internal, s.en.error, P[2] / (P0[0] / vb[0]));
    CHECK(worst <= 1.0 + 1e-9, "Coulomb violated: |Ft| / (mu |Fn|) = %.17g", worst);
    CHECK(contact_steps > 10 && slips > 0, "no contact happened (%d steps, %d slips)", contact_steps, slips);
    CHECK(P[0] < P0[0], "friction must slow the block down (Px %.4g -> %.4g)", P0[0], P[0]);
    CHECK(P[2] > P0[2], "the plate must push the block up (Pz %.4g -> %.4g)", P0[2], P[2]);
    /* body level: the block slides through the whole impact, so its friction impulse is
     * close to mu times its normal impulse; the contact normals tilt at the block's edges
     * (measured 0.984 with the level-set normal, 0.826 with the nodal-orientation normal,
     * which tilts more: the pairwise Coulomb bound holds at every point, the body-level
     * ratio is lower) */
    {
        double r = fabs(P[0] - P0[0]) / (mu * fabs(P[2] - P0[2]));
        CHECK(r >= 0.8 && r <= 1.05, "friction impulse / (mu normal impulse) = %.4g, expected 0.8..1.05", r);
    }
    nm_solver_free(&s);
    nm_case_free(&cs);
}

NM_TEST(contact_block_sliding_on_frictional_plate)
{
    sliding_block(2, NM_INTEG_DEFAULT, NM_CNORMAL_DEFAULT);   /* level-set normal, one-point NSNI: ratio 1.046 */
}

/* The kernel-density normal (--contact-normal=density) with the one-point NSNI: ratio
 * 1.006 measured, the closest to Coulomb's 1 of the three normals (level set 1.046,
 * orientation 0.826), and the block's y momentum stays 4e-16 of its x momentum (with the
 * current volumes as weights, which change inside the point loop, it was 1e-5: the
 * reason the weights are the initial volumes). */
NM_TEST(contact_block_sliding_on_frictional_plate_density_normal)
{
    sliding_block(2, NM_INTEG_DEFAULT, NM_CNORMAL_DENSITY);
}

/* The nodal-orientation normal with the 7-point SNNI (ratio 0.83).  With the one-point
 * NSNI rows it transmits 1.142 times mu times the normal impulse (the orientation normals
 * of the block's edge points tilt, so their normal force has a share along the slide);
 * an open defect recorded in VALIDATION.md 4c and docs/notes/nsni.md. */
NM_TEST(contact_block_sliding_on_frictional_plate_orientation_normal)
{
    sliding_block(3, NM_INTEG_SNNI7, NM_CNORMAL_DEFAULT);
}
