/* test_contact_penalty_master.c - --penalty-dir=master (src/contact_penalty.c, session 9)
 * on synthetic scenes: a block over a flat lattice plate feels the same force wherever it
 * sits; the force is -grad of the stored energy (central differences); a block bounced
 * off a fixed plate leaves with the kinetic energy it came with; the master rule. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "contact.h"
#include "contact_penalty.h"
#include "error.h"
#include "harness.h"

/* deterministic jitter in [-1, 1): a Weyl sequence (k times the golden ratio, mod 1) */
static double mrand(void)
{
    static unsigned long k = 0;
    double u = (double)(++k) * 0.6180339887498949;
    return 2.0 * (u - floor(u)) - 1.0;
}

enum { MPW = 13, MPL = MPW * MPW * 2, MBL = 5 * 5 * 2, MN = MPL + MBL };

/* A 13 x 13 x 2 square-lattice plate (body 0, spacing 1, top layer at z = 0; fixed when
 * asked; its edges more than the lateral reach from the block: a plate's edge is a corner
 * of the master, whose normal tilts) under a 5 x 5 x 2 block (body 1) whose lowest layer sits at height z0 shifted
 * sideways by (sx, sy); unit volumes and masses, full candidate lists. */
typedef struct {
    nm_control c;
    nm_bodyset bs[2];
    nm_model m;
    nm_material mats[1];
    int body[MN], mat[MN], dof[3 * MN], off[MN + 1], idx[MN * MN];
    double X[3 * MN], vol[MN], mass[MN], a[3 * MN];
    nm_csr cand;
} mscene;

static void mscene_init(mscene *s, int fixed_plate, double jitter)
{
    int i, j, k = 0;
    memset(s, 0, sizeof *s);
    s->c.nbody = 2;
    s->c.body = s->bs;
    s->c.icontact = 2;
    s->bs[0].id = 1;
    s->bs[1].id = 2;
    s->m.n = MN; s->m.X = s->X; s->m.vol = s->vol; s->m.mass = s->mass; s->m.mat = s->mat;
    s->m.body = s->body; s->m.dof = s->dof; s->m.a = s->a;
    s->mats[0].K = 1.0e3;
    for (i = 0; i < MN; i++) {
        s->vol[i] = s->mass[i] = 1.0;
        s->body[i] = i >= MPL;
        s->a[3 * i] = s->a[3 * i + 1] = s->a[3 * i + 2] = 2.5;
        if (i < MPL) {
            s->X[3 * i] = (double)(i % MPW) - 0.5 * (MPW - 1) + jitter * mrand();
            s->X[3 * i + 1] = (double)((i / MPW) % MPW) - 0.5 * (MPW - 1) + jitter * mrand();
            s->X[3 * i + 2] = -(double)(i / (MPW * MPW)) + jitter * mrand();
            if (fixed_plate) s->dof[3 * i] = s->dof[3 * i + 1] = s->dof[3 * i + 2] = NM_DOF_FIXED;
        }
    }
    for (i = 0; i < MN; i++) {
        s->off[i] = k;
        for (j = 0; j < MN; j++)
            if (j != i) s->idx[k++] = j;
    }
    s->off[MN] = k;
    s->cand.n = MN; s->cand.off = s->off; s->cand.idx = s->idx;
}

static void mscene_place(mscene *s, double sx, double sy, double z0, double jitter)
{
    int i;
    for (i = MPL; i < MN; i++) {
        s->X[3 * i] = sx + (double)((i - MPL) % 5) - 2.0 + jitter * mrand();
        s->X[3 * i + 1] = sy + (double)(((i - MPL) / 5) % 5) - 2.0 + jitter * mrand();
        s->X[3 * i + 2] = z0 + (double)((i - MPL) / 25) + jitter * mrand();
    }
}

static int mscene_open(mscene *s, nm_penalty **p, nm_contact **ct)
{
    nm_penalty_options o;
    memset(&o, 0, sizeof o);
    o.method = NM_CMETHOD_PENALTY;
    o.dir = NM_PDIR_MASTER;
    *p = NULL;
    *ct = NULL;
    if (nm_contact_create(&s->c, &s->m, ct) != NM_OK || nm_penalty_create(&o, &s->m, s->mats, p) != NM_OK) return 0;
    nm_contact_set_positions(*ct, s->X);
    return 1;
}

/* f_int of the pairs at x (zeroed first); returns the stored energy. */
static double mscene_forces(nm_penalty *p, const nm_contact *ct, const mscene *s, const double *x, double *f)
{
    nm_penalty_stats st;
    memset(f, 0, 3 * MN * sizeof(double));
    nm_penalty_forces(p, ct, &s->cand, NULL, x, f);
    nm_penalty_get_stats(p, &st);
    return st.energy;
}

/* The block pressed 0.1 into the plate at four places over it (over a node, over the
 * middle of an edge, over a hollow, anywhere): the centre particle's upward force is the
 * same to 1 %, its lateral force under 1 % of it; the sum of all forces is zero. */
NM_TEST(penalty_master_sees_a_flat_lattice_plate)
{
    static mscene s;
    static double f[3 * MN];
    const double place[4][2] = {{0.0, 0.0}, {0.5, 0.0}, {0.5, 0.5}, {0.25, 0.1}};
    double fz[4], flat[4];
    int i, j, k, P = MPL + 12;
    for (j = 0; j < 4; j++) {
        nm_penalty *p;
        nm_contact *ct;
        double sum[3] = {0, 0, 0};
        mscene_init(&s, 0, 0.0);   /* a free plate: the master by its size */
        mscene_place(&s, place[j][0], place[j][1], 0.9, 0.0);
        if (!mscene_open(&s, &p, &ct)) {
            CHECK(0, "create");
            return;
        }
        (void)mscene_forces(p, ct, &s, s.X, f);
        for (i = 0; i < MN; i++)
            for (k = 0; k < 3; k++) sum[k] += f[3 * i + k];
        fz[j] = -f[3 * P + 2];
        flat[j] = sqrt(f[3 * P] * f[3 * P] + f[3 * P + 1] * f[3 * P + 1]);
        CHECK(fabs(sum[0]) + fabs(sum[1]) + fabs(sum[2]) <= 1e-12 * 50.0 * fabs(fz[j]), "momentum (place %d)", j);
        nm_penalty_destroy(p);
        nm_contact_destroy(ct);
    }
    printf("  master surface, upward force at 4 places %.5g %.5g %.5g %.5g (lateral %.2g %.2g %.2g %.2g)\n", fz[0], fz[1],
           fz[2], fz[3], flat[0], flat[1], flat[2], flat[3]);
    CHECK(fz[0] > 0.0, "no upward force on the block (%g)", fz[0]);
    for (j = 0; j < 4; j++) {
        CHECK(fabs(fz[j] / fz[0] - 1.0) <= 0.01, "force at place %d %.6g against %.6g at a node", j, fz[j], fz[0]);
        CHECK(flat[j] <= 0.01 * fz[j], "lateral force %.3g at place %d (normal %.3g)", flat[j], j, fz[j]);
    }
}

/* A block one reach (plus 1e-9) above the fixed plate feels nothing, pressed 0.05 into
 * it its deepest overlap is 0.05: the plate's normal alone measures the gap, the block's
 * rim (where its own normal tilts: normal-gap pushed such pairs) does not enter. */
NM_TEST(penalty_master_does_not_push_what_does_not_touch)
{
    static mscene s;
    static double f[3 * MN];
    nm_penalty *p;
    nm_contact *ct;
    nm_penalty_stats st;
    double U;
    mscene_init(&s, 1, 0.0);
    mscene_place(&s, 0.25, 0.1, 1.0 + 1e-9, 0.0);   /* just clear */
    if (!mscene_open(&s, &p, &ct)) {
        CHECK(0, "create");
        return;
    }
    U = mscene_forces(p, ct, &s, s.X, f);
    nm_penalty_get_stats(p, &st);
    CHECK(st.pairs == 0 && U == 0.0, "%d pairs, energy %g, for a block clear of the plate", st.pairs, U);
    mscene_place(&s, 0.25, 0.1, 0.95, 0.0);
    U = mscene_forces(p, ct, &s, s.X, f);
    nm_penalty_get_stats(p, &st);
    CHECK(st.pairs > 0 && U > 0.0, "the block pressed 0.05 into the plate: %d pairs, energy %g", st.pairs, U);
    CHECK(st.overlap_max <= 0.05 * 1.0000001, "deepest overlap %.6g, the block's 0.05", st.overlap_max);
    nm_penalty_destroy(p);
    nm_contact_destroy(ct);
}

/* Jittered fixed plate and jittered block in contact: f_int at the block's particles is
 * the gradient of the stored energy (central differences, step 1e-6). */
NM_TEST(penalty_master_force_is_minus_the_energy_gradient)
{
    static mscene s;
    static double f[3 * MN], g[3 * MN], x[3 * MN];
    nm_penalty *p;
    nm_contact *ct;
    double fmax = 0.0, err = 0.0, hs = 1e-6;
    int i;
    mscene_init(&s, 1, 0.08);
    mscene_place(&s, 0.3, 0.15, 0.85, 0.08);
    if (!mscene_open(&s, &p, &ct)) {
        CHECK(0, "create");
        return;
    }
    memcpy(x, s.X, sizeof x);
    (void)mscene_forces(p, ct, &s, x, f);
    for (i = 3 * MPL; i < 3 * MN; i++) {
        double x0 = x[i], Up, Um;
        x[i] = x0 + hs;
        Up = mscene_forces(p, ct, &s, x, g);
        x[i] = x0 - hs;
        Um = mscene_forces(p, ct, &s, x, g);
        x[i] = x0;
        if (fabs(f[i]) > fmax) fmax = fabs(f[i]);
        if (fabs((Up - Um) / (2.0 * hs) - f[i]) > err) err = fabs((Up - Um) / (2.0 * hs) - f[i]);
    }
    printf("  master surface: largest force %.6g, largest |dU/dx - f| %.3g\n", fmax, err);
    CHECK(fmax > 1.0, "no contact force (%g)", fmax);
    CHECK(err <= 1e-6 * fmax, "force against -dU/dx: %.3g of %.3g", err, fmax);
    nm_penalty_destroy(p);
    nm_contact_destroy(ct);
}

/* The block (tilted by jitter, moving down and sideways) bounces off the fixed plate,
 * velocity Verlet on the pair forces alone: kinetic + stored energy is conserved to
 * 1e-4 through the contact, and the block leaves with its kinetic energy (1e-4). */
NM_TEST(penalty_master_bounce_returns_the_energy)
{
    static mscene s;
    static double f[3 * MN], x[3 * MN], v[3 * MN];
    nm_penalty *p;
    nm_contact *ct;
    double K0 = 0.0, K, U, drift = 0.0, dt = 2e-3, Umax = 0.0;
    int i, step, touched = 0, left = -1;
    mscene_init(&s, 1, 0.05);
    mscene_place(&s, 0.2, -0.3, 1.5, 0.05);
    if (!mscene_open(&s, &p, &ct)) {
        CHECK(0, "create");
        return;
    }
    memcpy(x, s.X, sizeof x);
    memset(v, 0, sizeof v);
    for (i = MPL; i < MN; i++) {
        v[3 * i] = 0.3;
        v[3 * i + 2] = -1.0;
    }
    for (i = 3 * MPL; i < 3 * MN; i++) K0 += 0.5 * v[i] * v[i];
    U = mscene_forces(p, ct, &s, x, f);
    CHECK(U == 0.0, "the block should start clear of the plate (energy %g)", U);
    for (step = 0; step < 20000 && left < 0; step++) {
        for (i = 3 * MPL; i < 3 * MN; i++) {   /* unit masses; physical force -f_int */
            v[i] -= 0.5 * dt * f[i];
            x[i] += dt * v[i];
        }
        U = mscene_forces(p, ct, &s, x, f);
        K = 0.0;
        for (i = 3 * MPL; i < 3 * MN; i++) {
            v[i] -= 0.5 * dt * f[i];
            K += 0.5 * v[i] * v[i];
        }
        if (U > 0.0) touched = 1;
        if (U > Umax) Umax = U;
        if (fabs(K + U - K0) > drift) drift = fabs(K + U - K0);
        if (touched && U == 0.0) left = step;
    }
    printf("  master surface bounce: kinetic %.9g before, %.9g after (step %d); stored at most %.4g; largest |K + U - K0| %.3g\n",
           K0, K, left, Umax, drift);
    CHECK(touched && left > 0, "the block should touch and leave (touched %d, left at %d)", touched, left);
    CHECK(Umax > 0.1 * K0, "the contact should store a good part of the energy (%.3g of %.3g)", Umax, K0);
    CHECK(drift <= 1e-4 * K0, "energy drift %.3g of %.3g", drift, K0);
    CHECK(fabs(K - K0) <= 1e-4 * K0, "kinetic energy after %.9g, before %.9g", K, K0);
    nm_penalty_destroy(p);
    nm_contact_destroy(ct);
}
