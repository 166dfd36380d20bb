/* test_contact_penalty.c - the particle-pair penalty contact (src/contact_penalty.c) on
 * synthetic data: the pair laws, the forces of a jittered two-body scene against a
 * brute-force pair loop (each pair once, whatever the candidate lists hold), momentum, the
 * ledger's work against the stored energy, the stable-step bound.  The run test (two bars
 * kept apart) is in test_contact.c, beside the kernel contact's. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "contact.h"
#include "contact_penalty.h"
#include "error.h"
#include "harness.h"
#include "timestep.h"

/* deterministic pseudo-random numbers in [-1, 1) */
static unsigned long long pen_rng = 0x9E3779B97F4A7C15ULL;
static double prand(void)
{
    pen_rng ^= pen_rng << 13;
    pen_rng ^= pen_rng >> 7;
    pen_rng ^= pen_rng << 17;
    return (double)(pen_rng >> 11) / 4503599627370496.0 - 1.0;
}

NM_TEST(penalty_laws_store_the_work_of_their_force)
{
    int law;
    for (law = NM_PLAW_HERTZ; law <= NM_PLAW_LINEAR; law++) {
        const double K = 3.0e9, R = 0.25e-3, s = 1.0e-3, dmax = 0.2e-3;
        double U, k, W = 0.0, e0, e1, k0, h = dmax / 2000.0;
        int i;
        for (i = 0; i < 2000; i++) {   /* Simpson on each sub-interval */
            double a = i * h, b = a + h;
            W += h / 6.0 * (nm_penalty_law(law, K, R, s, a, NULL, NULL) + 4.0 * nm_penalty_law(law, K, R, s, 0.5 * (a + b), NULL, NULL)
                            + nm_penalty_law(law, K, R, s, b, NULL, NULL));
        }
        (void)nm_penalty_law(law, K, R, s, dmax, &U, &k);
        CHECK(fabs(W - U) <= 1e-8 * U, "law %d: integral of F %.12g, stored energy %.12g", law, W, U);
        e0 = nm_penalty_law(law, K, R, s, dmax * (1.0 - 1e-6), NULL, &k0);
        e1 = nm_penalty_law(law, K, R, s, dmax * (1.0 + 1e-6), NULL, NULL);
        CHECK(fabs((e1 - e0) / (2e-6 * dmax) - k) <= 1e-6 * k, "law %d: dF/ddelta %.12g, stiffness %.12g", law,
              (e1 - e0) / (2e-6 * dmax), k);
        CHECK(nm_penalty_law(law, K, R, s, -1e-4, &U, &k) == 0.0 && U == 0.0 && k == 0.0, "law %d: no overlap, no force", law);
    }
    /* Hertz as LAMMPS smd/hertz: F = 1.066666667 K delta sqrt(delta R) */
    CHECK_NEAR(nm_penalty_law(NM_PLAW_HERTZ, 2.0, 0.5, 2.0, 0.1, NULL, NULL), 16.0 / 15.0 * 2.0 * 0.1 * sqrt(0.05), 1e-14);
}

enum { PN = 36 };

/* Two jittered 3 x 3 x 2 blocks (spacing 1, body 0 below, body 1 above, shifted sideways)
 * whose facing layers overlap; unit volumes, masses 1 + node/10, the top layer of body 0
 * fixed (a plate: no Gershgorin row). */
typedef struct {
    nm_control c;
    nm_bodyset bs[2];
    nm_model m;
    nm_material mats[2];
    int body[PN], mat[PN], dof[3 * PN];
    double X[3 * PN], vol[PN], mass[PN], a[3 * PN];
    nm_csr cand;
    int off[PN + 1], idx[PN * PN];
} pscene;

static void pscene_init(pscene *s)
{
    int i, k = 0;
    memset(s, 0, sizeof *s);
    s->c.nbody = 2;
    s->c.body = s->bs;
    s->c.icontact = 2;
    s->bs[0].id = 1;
    s->bs[1].id = 2;
    s->m.n = PN;
    s->m.X = s->X;
    s->m.vol = s->vol;
    s->m.mass = s->mass;
    s->m.mat = s->mat;
    s->m.body = s->body;
    s->m.dof = s->dof;
    s->m.a = s->a;
    s->mats[0].K = 2.0e3;
    s->mats[1].K = 5.0e3;
    for (i = 0; i < PN; i++) {
        int b = i / 18, j = i % 18, ix = j % 3, iy = (j / 3) % 3, iz = j / 9;
        s->body[i] = b;
        s->mat[i] = b;
        s->X[3 * i] = ix + 0.1 * prand() + (b ? 0.35 : 0.0);
        s->X[3 * i + 1] = iy + 0.1 * prand() + (b ? 0.2 : 0.0);
        s->X[3 * i + 2] = iz + 0.1 * prand() + (b ? 1.85 : 0.0);
        s->vol[i] = 1.0;
        s->mass[i] = 1.0 + 0.1 * i;
        s->a[3 * i] = s->a[3 * i + 1] = s->a[3 * i + 2] = 2.5;
        if (b == 0 && iz == 0) s->dof[3 * i] = s->dof[3 * i + 1] = s->dof[3 * i + 2] = NM_DOF_FIXED;
    }
    /* candidate lists, ascending; a cross-body pair (P < Q) sits in both lists, in P's only
     * or in Q's only, by (P + Q) mod 3 */
    for (i = 0; i < PN; i++) {
        int j;
        s->off[i] = k;
        for (j = 0; j < PN; j++) {
            int lo = i < j ? i : j, hi = i < j ? j : i, w = (lo + hi) % 3;
            if (j == i) continue;
            if (s->body[j] != s->body[i] && ((w == 1 && i != lo) || (w == 2 && i != hi))) continue;
            s->idx[k++] = j;
        }
    }
    s->off[PN] = k;
    s->cand.n = PN;
    s->cand.off = s->off;
    s->cand.idx = s->idx;
}

/* Brute force over all cross-body pairs, centre line, the law of contact_penalty.h. */
static double brute_forces(const pscene *s, int law, const double *x, double *f)
{
    int P, Q, i;
    double U = 0.0;
    memset(f, 0, 3 * PN * sizeof(double));
    for (P = 0; P < PN; P++)
        for (Q = P + 1; Q < PN; Q++) {
            double d[3], r = 0.0, rs = 0.5 + 0.5, KP = s->mats[s->mat[P]].K, KQ = s->mats[s->mat[Q]].K, e, F;
            if (s->body[P] == s->body[Q]) continue;
            for (i = 0; i < 3; i++) {
                d[i] = x[3 * Q + i] - x[3 * P + i];
                r += d[i] * d[i];
            }
            r = sqrt(r);
            if (r >= rs) continue;
            F = nm_penalty_law(law, 2.0 * KP * KQ / (KP + KQ), 0.25, rs, rs - r, &e, NULL);
            U += e;
            for (i = 0; i < 3; i++) {
                f[3 * P + i] += F * d[i] / r;
                f[3 * Q + i] -= F * d[i] / r;
            }
        }
    return U;
}

/* Each pair once, against the brute force; sum of the forces zero (momentum); with the
 * normal direction too. */
NM_TEST(penalty_pair_forces_each_pair_once_and_conserve_momentum)
{
    pscene s;
    int law, dir, i, pairs = 0;
    pscene_init(&s);
    for (law = NM_PLAW_HERTZ; law <= NM_PLAW_LINEAR; law++)
        for (dir = NM_PDIR_LINE; dir <= NM_PDIR_NORMAL; dir++) {
            nm_penalty_options o;
            nm_penalty *p = NULL;
            nm_contact *ct = NULL;
            nm_penalty_stats st;
            double f[3 * PN], fb[3 * PN], sum[3] = {0, 0, 0}, fabs_sum = 0.0, fmax = 0.0, err = 0.0, U;
            memset(&o, 0, sizeof o);
            o.method = NM_CMETHOD_PENALTY;
            o.law = law;
            o.dir = dir;
            CHECK(nm_contact_create(&s.c, &s.m, &ct) == NM_OK && ct, "contact");
            CHECK(nm_penalty_create(&o, &s.m, s.mats, &p) == NM_OK && p, "penalty");
            if (!ct || !p) return;
            nm_contact_set_positions(ct, s.X);
            memset(f, 0, sizeof f);
            nm_penalty_forces(p, ct, &s.cand, NULL, s.X, f);
            nm_penalty_get_stats(p, &st);
            U = brute_forces(&s, law, s.X, fb);
            for (i = 0; i < 3 * PN; i++) {
                sum[i % 3] += f[i];
                fabs_sum += fabs(f[i]);
                if (fabs(fb[i]) > fmax) fmax = fabs(fb[i]);
                if (fabs(f[i] - fb[i]) > err) err = fabs(f[i] - fb[i]);
            }
            CHECK(fabs(sum[0]) + fabs(sum[1]) + fabs(sum[2]) <= 1e-14 * fabs_sum,
                  "law %d dir %d: momentum: sum of forces (%.3g, %.3g, %.3g), sum |f| %.3g", law, dir, sum[0], sum[1], sum[2], fabs_sum);
            CHECK(st.pairs > 3 && fmax > 0.0, "law %d dir %d: %d pairs in contact", law, dir, st.pairs);
            CHECK(fabs(st.energy - U) <= 1e-12 * U, "law %d dir %d: stored energy %.15g, brute force %.15g", law, dir, st.energy, U);
            if (dir == NM_PDIR_LINE) {
                CHECK(err <= 1e-12 * fmax, "law %d: forces differ from the brute-force pair loop by %.3g (largest %.3g)", law, err, fmax);
                pairs = st.pairs;
            } else {
                CHECK(st.pairs == pairs, "the normal direction found %d pairs, the centre line %d", st.pairs, pairs);
                CHECK(err > 1e-6 * fmax, "the normal direction gave the centre line's forces");
            }
            CHECK(nm_penalty_omega2(p) > 0.0, "no stiffness bound");
            nm_penalty_destroy(p);
            nm_contact_destroy(ct);
        }
}

/* The ledger's work, sum 1/2 (f_now + f_old) . dx (integrate.c), along a path that presses
 * the blocks together and draws them apart again, against the stored energy (centre line:
 * a potential force); and the stable-step bound of a single pair. */
NM_TEST(penalty_ledger_work_equals_the_stored_energy)
{
    pscene s;
    nm_penalty_options o;
    nm_penalty *p = NULL;
    nm_contact *ct = NULL;
    nm_penalty_stats st;
    double x[3 * PN], xo[3 * PN], f[3 * PN], v[3 * PN], W = 0.0, U0, Umax = 0.0;
    int i, k, nstep = 4000;
    pscene_init(&s);
    memset(&o, 0, sizeof o);
    o.method = NM_CMETHOD_PENALTY;
    CHECK(nm_contact_create(&s.c, &s.m, &ct) == NM_OK && ct && nm_penalty_create(&o, &s.m, s.mats, &p) == NM_OK && p, "create");
    if (!ct || !p) return;
    memcpy(x, s.X, sizeof x);
    nm_contact_set_positions(ct, x);
    for (i = 0; i < 3 * PN; i++) v[i] = 0.1 * prand() + (i % 3 == 2 && s.body[i / 3] ? -0.15 : 0.0);
    memset(f, 0, sizeof f);
    nm_penalty_forces(p, ct, &s.cand, NULL, x, f);
    nm_penalty_get_stats(p, &st);
    U0 = st.energy;
    for (k = 1; k <= nstep; k++) {   /* x = X + v sin(pi t), t in [0, 1.6] */
        double t = 1.6 * k / nstep, g = sin(3.141592653589793 * t);
        memcpy(xo, x, sizeof x);
        for (i = 0; i < 3 * PN; i++) x[i] = s.X[i] + v[i] * g;
        memset(f, 0, sizeof f);
        nm_penalty_forces(p, ct, &s.cand, NULL, x, f);
        for (i = 0; i < 3 * PN; i++) W += 0.5 * (nm_penalty_fnow(p)[i] + nm_penalty_fold(p)[i]) * (x[i] - xo[i]);
        nm_penalty_get_stats(p, &st);
        if (st.energy > Umax) Umax = st.energy;
    }
    printf("  penalty ledger: work %.9g, stored energy change %.9g (largest stored %.6g)\n", W, st.energy - U0, Umax);
    CHECK(Umax > 2.0 * U0 && Umax > 0.0, "the path did not press the blocks together (%.3g, %.3g)", U0, Umax);
    CHECK(fabs(W - (st.energy - U0)) <= 1e-4 * Umax, "ledger work %.9g, stored energy change %.9g", W, st.energy - U0);
    nm_penalty_destroy(p);
    nm_contact_destroy(ct);

    {   /* one free pair (nodes 0 and 1 of a two-node scene), m 1 and 4: the bound
         * k (1/m + 1/sqrt(m m')) covers the exact k (1/m0 + 1/m1) */
        pscene t;
        double k1, w2;
        pscene_init(&t);
        memset(t.dof, 0, sizeof t.dof);
        t.m.n = 2;
        t.body[1] = 1;
        t.mat[1] = 1;
        t.mass[0] = 1.0;
        t.mass[1] = 4.0;
        memset(t.X, 0, 6 * sizeof(double));
        t.X[5] = 0.9;   /* overlap 0.1 */
        t.off[0] = 0; t.off[1] = 1; t.off[2] = 1;
        t.idx[0] = 1;
        t.cand.n = 2;
        CHECK(nm_contact_create(&t.c, &t.m, &ct) == NM_OK && ct && nm_penalty_create(&o, &t.m, t.mats, &p) == NM_OK && p, "create");
        if (!ct || !p) return;
        memset(f, 0, sizeof f);
        nm_penalty_forces(p, ct, &t.cand, NULL, t.X, f);
        (void)nm_penalty_law(NM_PLAW_HERTZ, 2.0 * 2.0e3 * 5.0e3 / 7.0e3, 0.25, 1.0, 0.1, NULL, &k1);
        w2 = nm_penalty_omega2(p);
        CHECK_NEAR(w2, k1 * (1.0 + 0.5), 1e-14);
        CHECK(w2 >= k1 * (1.0 + 0.25), "bound %.6g below the exact %.6g", w2, k1 * 1.25);
        CHECK_NEAR(nm_dt_with_penalty(0.01, 0.5, w2), 1.0 / sqrt(100.0 * 100.0 + w2), 1e-14);
        CHECK(nm_dt_with_penalty(0.01, 0.5, 0.0) == 0.01, "no springs: the step unchanged");
        nm_penalty_destroy(p);
        nm_contact_destroy(ct);
    }
}

/* --penalty-dir=normal-gap on a flat plate: a 5 x 5 x 2 block of particles (body 1, spacing
 * 1) at a fixed height above a 9 x 9 x 2 square lattice (body 0), shifted sideways by a
 * fraction of a spacing: its centre particle feels the same normal force wherever the
 * layer sits over the lattice, and no lateral one (the centre line's force varies with
 * the place: the bumpy surface). */
NM_TEST(penalty_normal_gap_sees_a_flat_lattice_plate)
{
    enum { NPL = 9 * 9 * 2, NP = NPL + 50 };
    static nm_control c;
    static nm_bodyset bs[2];
    static nm_model m;
    static nm_material mats[1];
    static int body[NP], mat[NP], dof[3 * NP], off[NP + 1], idx[NP * NP];
    static double X[3 * NP], vol[NP], mass[NP], a[3 * NP], f[3 * NP];
    const double place[4][2] = {{0.0, 0.0}, {0.5, 0.0}, {0.5, 0.5}, {0.25, 0.1}};
    double fz[2][4], flat[2][4];
    int dir, i, j, k, P = NPL + 12;   /* the layer's centre particle */
    memset(&c, 0, sizeof c);
    c.nbody = 2;
    c.body = bs;
    c.icontact = 2;
    m.n = NP; m.X = X; m.vol = vol; m.mass = mass; m.mat = mat; m.body = body; m.dof = dof; m.a = a;
    mats[0].K = 1.0e3;
    for (i = 0; i < NPL; i++) {
        X[3 * i] = (double)(i % 9) - 4.0;
        X[3 * i + 1] = (double)((i / 9) % 9) - 4.0;
        X[3 * i + 2] = -(double)(i / 81);
    }
    for (i = 0; i < NP; i++) {
        vol[i] = mass[i] = 1.0;
        body[i] = i >= NPL;
        a[3 * i] = a[3 * i + 1] = a[3 * i + 2] = 2.5;
    }
    for (i = 0, k = 0; i < NP; i++) {   /* full candidate lists */
        off[i] = k;
        for (j = 0; j < NP; j++)
            if (j != i) idx[k++] = j;
    }
    off[NP] = k;
    for (dir = 0; dir < 2; dir++)
        for (j = 0; j < 4; j++) {
            nm_penalty_options o;
            nm_penalty *p = NULL;
            nm_contact *ct = NULL;
            nm_csr cand;
            double sum[3] = {0, 0, 0};
            cand.n = NP; cand.off = off; cand.idx = idx;
            memset(&o, 0, sizeof o);
            o.method = NM_CMETHOD_PENALTY;
            o.dir = dir ? NM_PDIR_NORMAL_GAP : NM_PDIR_LINE;
            for (i = NPL; i < NP; i++) {
                X[3 * i] = place[j][0] + (double)((i - NPL) % 5) - 2.0;
                X[3 * i + 1] = place[j][1] + (double)(((i - NPL) / 5) % 5) - 2.0;
                X[3 * i + 2] = 0.9 + (double)((i - NPL) / 25);   /* overlap 0.1 along the normal */
            }
            if (nm_contact_create(&c, &m, &ct) != NM_OK || nm_penalty_create(&o, &m, mats, &p) != NM_OK) {
                CHECK(0, "create");
                return;
            }
            nm_contact_set_positions(ct, X);
            memset(f, 0, sizeof f);
            nm_penalty_forces(p, ct, &cand, NULL, X, f);
            for (i = 0; i < NP; i++)
                for (k = 0; k < 3; k++) sum[k] += f[3 * i + k];
            fz[dir][j] = -f[3 * P + 2];   /* physical force on the particle, upward */
            flat[dir][j] = sqrt(f[3 * P] * f[3 * P] + f[3 * P + 1] * f[3 * P + 1]);
            CHECK(fabs(sum[0]) + fabs(sum[1]) + fabs(sum[2]) <= 1e-12 * 50.0 * fabs(fz[dir][j]), "momentum (dir %d, place %d)", dir, j);
            nm_penalty_destroy(p);
            nm_contact_destroy(ct);
        }
    printf("  flat plate, upward force at 4 places: centre line %.4g %.4g %.4g %.4g; normal gap %.4g %.4g %.4g %.4g "
           "(lateral %.2g %.2g %.2g %.2g)\n", fz[0][0], fz[0][1], fz[0][2], fz[0][3], fz[1][0], fz[1][1], fz[1][2], fz[1][3],
           flat[1][0], flat[1][1], flat[1][2], flat[1][3]);
    for (j = 0; j < 4; j++) {
        CHECK(fabs(fz[1][j] / fz[1][0] - 1.0) <= 0.01, "normal gap: force at place %d %.6g against %.6g at a node", j, fz[1][j], fz[1][0]);
        CHECK(flat[1][j] <= 0.01 * fz[1][j], "normal gap: lateral force %.3g at place %d (normal %.3g)", flat[1][j], j, fz[1][j]);
    }
    CHECK(fz[0][2] < 0.5 * fz[0][0], "the centre line should see the bumps (%.4g over a hollow, %.4g over a node)", fz[0][2], fz[0][0]);
}
