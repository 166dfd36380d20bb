/* contact_penalty.c - the particle-pair penalty contact (contact_penalty.h has the laws,
 * the directions and the pair rule; VALIDATION.md 4c session 8 the measurements).
 *
 * Hertz law after LAMMPS MACHDYN's smd/hertz pair style (Ganzenmueller 2015):
 *     F = (16/15) K sqrt(R) delta^(3/2),  R = r_I r_J / (r_I + r_J),  U = (2/5) F delta,
 * with K the contact stiffness (there a pair coefficient, "roughly half the Young's or the
 * bulk modulus"; here coef x the harmonic mean of the particles' bulk moduli).  Linear law:
 *     F = k delta,  k = K (r_I + r_J),  U = k delta^2 / 2.
 * Stable step: each pair is a spring of stiffness k = dF/ddelta along e; for M^-1/2 K M^-1/2
 * of a sum of such springs Gershgorin gives omega^2 <= max_I sum_J k (1/m_I +
 * 1/sqrt(m_I m_J)); a node fixed in all three directions has no row and no coupling.
 * Sums run in ascending point order (bit-reproducible).  Calls contact.c, mem.c, error.c.
 */
#include <math.h>
#include <string.h>
#include "contact_penalty.h"
#include "error.h"
#include "mem.h"

#define PEN_GAP_REACH 2.0   /* lateral reach of --penalty-dir=normal-gap and master, initial spacings */
#define PEN_TAPER 0.4       /* --penalty-dir=master: the energy's taper below e.d = PEN_TAPER s */
#define PEN_SURFACE 0.1     /* --penalty-dir=master: least |sum V W' e| / sum V |W'| of a surface node */

struct nm_penalty {
    int n, law, dir;
    double coef, rscale;
    double *r;          /* [n] contact radii */
    double *K;          /* [n] bulk moduli (times coef) */
    double *invm;       /* [n] 1/mass, 0 for a node fixed in x, y and z */
    double *f, *fold;   /* [3n] pair forces of this and the previous evaluation (f_int sign) */
    double *g;          /* [n] Gershgorin rows of the pair springs */
    double *nrm;        /* [3n] outward normals of the point's body (NM_PDIR_NORMAL) */
    unsigned char *nok; /* [n] 0 not computed, 1 defined, 2 undefined */
    double *h;          /* [n] initial spacings V0^(1/3) (NM_PDIR_MASTER) */
    double *vol;        /* [n] initial volumes (NM_PDIR_MASTER: the surface normal's weights) */
    int nbody;          /* bodies (NM_PDIR_MASTER) */
    int *bcount;        /* [nbody] particles of each body */
    unsigned char *bfixed; /* [nbody] 1: every node of the body fixed in x, y and z */
    double omega2;
    nm_penalty_stats st;
};

double nm_penalty_law(int law, double K, double R, double s, double delta, double *energy, double *stiff)
{
    double F, k;
    if (!(delta > 0.0)) {
        if (energy) *energy = 0.0;
        if (stiff) *stiff = 0.0;
        return 0.0;
    }
    if (law == NM_PLAW_LINEAR) {
        k = K * s;
        F = k * delta;
        if (energy) *energy = 0.5 * k * delta * delta;
    } else {
        F = (16.0 / 15.0) * K * sqrt(R) * delta * sqrt(delta);
        k = 1.5 * F / delta;
        if (energy) *energy = 0.4 * F * delta;
    }
    if (stiff) *stiff = k;
    return F;
}

const char *nm_penalty_law_name(int law)
{
    return law == NM_PLAW_LINEAR ? "linear" : "Hertz";
}

const char *nm_penalty_dir_name(int dir)
{
    return dir == NM_PDIR_NORMAL ? "surface normal" : dir == NM_PDIR_NORMAL_GAP ? "normal gap"
           : dir == NM_PDIR_MASTER ? "master surface" : "centre line";
}

/* --penalty-dir=master: the spacings, volumes and the bodies' sizes and fixity. */
static void master_setup(nm_penalty *p, const nm_model *m)
{
    int i, nb = 0;
    for (i = 0; i < m->n; i++)
        if (m->body[i] + 1 > nb) nb = m->body[i] + 1;
    p->nbody = nb;
    p->h = nm_alloc((size_t)m->n, sizeof(double), "penalty contact spacings");
    p->vol = nm_alloc((size_t)m->n, sizeof(double), "penalty contact volumes");
    p->bcount = nm_alloc((size_t)nb, sizeof(int), "penalty contact bodies");
    p->bfixed = nm_alloc((size_t)nb, sizeof(unsigned char), "penalty contact bodies");
    memset(p->bfixed, 1, (size_t)nb);
    for (i = 0; i < m->n; i++) {
        p->h[i] = cbrt(m->vol[i]);
        p->vol[i] = m->vol[i];
        p->bcount[m->body[i]]++;
        if (p->invm[i] != 0.0) p->bfixed[m->body[i]] = 0;
    }
}

int nm_penalty_create(const nm_penalty_options *o, const nm_model *m, const nm_material *mats, nm_penalty **out)
{
    nm_penalty *p;
    int i, n = m->n;
    *out = NULL;
    if (!o || o->method != NM_CMETHOD_PENALTY) return NM_OK;
    if (o->coef < 0.0 || o->radius < 0.0 || (o->law != NM_PLAW_HERTZ && o->law != NM_PLAW_LINEAR)
        || (o->dir != NM_PDIR_LINE && o->dir != NM_PDIR_NORMAL && o->dir != NM_PDIR_NORMAL_GAP && o->dir != NM_PDIR_MASTER))
        return nm_fail(NULL, 0, "penalty contact: law %d, direction %d, coefficient %g, radius %g: not valid",
                       o->law, o->dir, o->coef, o->radius);
    p = nm_alloc(1, sizeof *p, "penalty contact");
    p->n = n;
    p->law = o->law;
    p->dir = o->dir;
    p->coef = o->coef > 0.0 ? o->coef : 1.0;
    p->rscale = o->radius > 0.0 ? o->radius : 1.0;
    p->r = nm_alloc((size_t)n, sizeof(double), "penalty contact radii");
    p->K = nm_alloc((size_t)n, sizeof(double), "penalty contact moduli");
    p->invm = nm_alloc((size_t)n, sizeof(double), "penalty contact masses");
    p->f = nm_alloc(3 * (size_t)n, sizeof(double), "penalty contact forces");
    p->fold = nm_alloc(3 * (size_t)n, sizeof(double), "previous penalty contact forces");
    p->g = nm_alloc((size_t)n, sizeof(double), "penalty contact stiffness rows");
    p->nrm = nm_alloc(3 * (size_t)n, sizeof(double), "penalty contact normals");
    p->nok = nm_alloc((size_t)n, sizeof(unsigned char), "penalty contact normals");
    for (i = 0; i < n; i++) {
        int fixed = m->dof && m->dof[3 * i] == NM_DOF_FIXED && m->dof[3 * i + 1] == NM_DOF_FIXED
                    && m->dof[3 * i + 2] == NM_DOF_FIXED;
        if (!(m->vol[i] > 0.0) || !(m->mass[i] > 0.0)) {
            nm_penalty_destroy(p);
            return nm_fail(NULL, 0, "penalty contact: node %d has no volume or mass", i + 1);
        }
        p->r[i] = 0.5 * p->rscale * cbrt(m->vol[i]);   /* half the initial spacing */
        p->K[i] = p->coef * mats[m->mat[i]].K;
        p->invm[i] = fixed ? 0.0 : 1.0 / m->mass[i];
    }
    if (p->dir == NM_PDIR_MASTER) master_setup(p, m);
    p->st.law = p->law;
    p->st.dir = p->dir;
    p->st.coef = p->coef;
    p->st.radius = p->rscale;
    *out = p;
    return NM_OK;
}

void nm_penalty_destroy(nm_penalty *p)
{
    if (!p) return;
    nm_free(p->r); nm_free(p->K); nm_free(p->invm); nm_free(p->f); nm_free(p->fold);
    nm_free(p->g); nm_free(p->nrm); nm_free(p->nok);
    nm_free(p->h); nm_free(p->vol); nm_free(p->bcount); nm_free(p->bfixed);
    nm_free(p);
}

/* Q holds P in its (ascending) candidate row. */
static int row_holds(const nm_csr *c, int Q, int P)
{
    int lo = c->off[Q], hi = c->off[Q + 1] - 1;
    while (lo <= hi) {
        int mid = lo + (hi - lo) / 2, v = c->idx[mid];
        if (v == P) return 1;
        if (v < P) lo = mid + 1;
        else hi = mid - 1;
    }
    return 0;
}

/* The outward normal of P's body at x_P (computed once per evaluation): the density
 * normal over P's candidates within two contact reaches. */
static int point_normal(nm_penalty *p, const nm_contact *ct, const nm_csr *c, int P, double n[3])
{
    if (!p->nok[P]) {
        double R = 4.0 * p->r[P];
        int ok = nm_contact_density_normal_ball(ct, P, c->off[P + 1] - c->off[P], c->idx + c->off[P], R,
                                                p->dir == NM_PDIR_NORMAL_GAP, p->nrm + 3 * P);
        p->nok[P] = (unsigned char)(ok ? 1 : 2);
    }
    if (p->nok[P] != 1) return 0;
    memcpy(n, p->nrm + 3 * P, 3 * sizeof(double));
    return 1;
}

/* e = (n_P - n_Q)/|n_P - n_Q| from the two bodies' outward normals; 0 when undefined. */
static int pair_normal(nm_penalty *p, const nm_contact *ct, const nm_csr *c, int P, int Q, double e[3])
{
    double nP[3], nQ[3], s = 0.0;
    int k;
    if (!point_normal(p, ct, c, P, nP) || !point_normal(p, ct, c, Q, nQ)) return 0;
    for (k = 0; k < 3; k++) {
        e[k] = nP[k] - nQ[k];
        s += e[k] * e[k];
    }
    s = sqrt(s);
    if (!(s > 1e-6)) return 0;
    for (k = 0; k < 3; k++) e[k] /= s;
    return 1;
}

/* Direction e of pair (P, Q), unit, from P towards Q: the centre line d/r, or
 * (NM_PDIR_NORMAL) the normals' (falls back to the centre line, counted). */
static void pair_direction(nm_penalty *p, const nm_contact *ct, const nm_csr *c, int P, int Q, const double d[3],
                           double r, double e[3])
{
    int k;
    if (p->dir == NM_PDIR_NORMAL) {
        if (pair_normal(p, ct, c, P, Q, e)) return;
        p->st.fallbacks += 1.0;
    }
    for (k = 0; k < 3; k++) e[k] = d[k] / r;
}

/* The lateral weight of --penalty-dir=normal-gap: the radial cubic B-spline W(q),
 * W(0) = 1, and its slope, q = rho / Rw. */
static double bspline(double q, double *slope)
{
    if (q <= 0.5) {
        *slope = -12.0 * q + 18.0 * q * q;
        return 1.0 - 6.0 * q * q + 6.0 * q * q * q;
    }
    if (q < 1.0) {
        *slope = -6.0 * (1.0 - q) * (1.0 - q);
        return 2.0 * (1.0 - q) * (1.0 - q) * (1.0 - q);
    }
    *slope = 0.0;
    return 0.0;
}

/* --penalty-dir=master: U = w G(delta) T(u), u = e.d / s = 1 - delta / s, T the C1
 * smooth step, 0 at u <= 0 (the other node behind the master node's tangent plane: the
 * far side of a plate, or a corner node's tilted normal), 1 at u >= PEN_TAPER (overlaps up
 * to 1 - PEN_TAPER of s, where every real contact stays: at most 0.4 s in the Taylor bar),
 * so that the potential has no jump where a pair crosses the plane.  fQ = dU/dd. */
static double tapered(double w, double wp, double F, double G, double kl, double u, double s, double rho,
                      const double t[3], const double e[3], double fQ[3], double *k)
{
    double q = u / PEN_TAPER, T = 1.0, Tp = 0.0;
    int i;
    if (!(u > 0.0)) return 0.0;
    if (q < 1.0) {
        T = q * q * (3.0 - 2.0 * q);
        Tp = 6.0 * q * (1.0 - q) / PEN_TAPER;
    }
    for (i = 0; i < 3; i++)
        fQ[i] = -w * F * T * e[i] + (rho > 0.0 ? G * T * wp * t[i] / rho : 0.0) + w * G * Tp * e[i] / s;
    *k = w * kl * T;
    return w * G * T;
}

/* Pair (P, Q) of --penalty-dir=normal-gap and master (contact_penalty.h): overlap along
 * e, delta = s - e.d, lateral weight w(rho) over a square lattice of spacing a, U = w
 * G(delta); forces -dU/dx with e held fixed.  Writes the f_int contribution of Q into fQ
 * (P's is -fQ) and w dF/ddelta into *k; returns U (0: no contact). */
static double gap_pair(const nm_penalty *p, double K, double R, double s, double a, int taper, const double d[3],
                       const double e[3], double fQ[3], double *k)
{
    double dn = e[0] * d[0] + e[1] * d[1] + e[2] * d[2], delta = s - dn, t[3], rho, Rw, A, w, wp, F, G, kl;
    int i;
    if (!(delta > 0.0)) return 0.0;
    for (i = 0; i < 3; i++) t[i] = d[i] - dn * e[i];
    rho = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    (void)p;
    A = a;                               /* the initial spacing */
    Rw = PEN_GAP_REACH * A;
    A = A * A / (0.175 * 3.141592653589793 * Rw * Rw);   /* 1 / (integral of W dA) per lattice cell */
    w = A * bspline(rho / Rw, &wp);
    wp *= A / Rw;
    if (!(w > 0.0)) return 0.0;
    F = nm_penalty_law(p->law, K, R, s, delta, &G, &kl);
    if (taper) return tapered(w, wp, F, G, kl, dn / s, s, rho, t, e, fQ, k);
    for (i = 0; i < 3; i++) fQ[i] = -w * F * e[i] + (rho > 0.0 ? G * wp * t[i] / rho : 0.0);
    *k = w * kl;
    return w * G;
}

/* --penalty-dir=master: the outward normal of node M's own body at x_M,
 * n = sum_k V_k W'(r/Rn) (x_k - x_M)/r / |...| over M's own-body candidates within
 * Rn = 2 initial spacings (W' <= 0: away from the neighbours), kept only where the node is
 * a surface node (|sum| >= PEN_SURFACE sum V_k |W'|: an interior node's sum is ~0 and its
 * direction noise).  Computed once per evaluation, once per run at a node fixed in x, y
 * and z (its neighbours of a fixed body do not move).  Returns 1 at a surface node. */
static int master_normal(nm_penalty *p, const nm_contact *ct, const nm_csr *c, const double *x, int M, double n[3])
{
    if (!p->nok[M]) {
        double g[3] = {0.0, 0.0, 0.0}, wsum = 0.0, Rn = PEN_GAP_REACH * p->h[M], gn;
        int j, k, bM = nm_contact_body(ct, M);
        for (j = c->off[M]; j < c->off[M + 1]; j++) {
            int Q = c->idx[j];
            double d[3], r, slope, w;
            if (nm_contact_body(ct, Q) != bM) continue;
            for (k = 0; k < 3; k++) d[k] = x[3 * Q + k] - x[3 * M + k];
            r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (!(r > 0.0) || !(r < Rn)) continue;
            (void)bspline(r / Rn, &slope);
            w = slope * p->vol[Q];
            wsum -= w;
            for (k = 0; k < 3; k++) g[k] += w * d[k] / r;
        }
        gn = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        p->nok[M] = 2;
        if (wsum > 0.0 && gn >= PEN_SURFACE * wsum) {
            for (k = 0; k < 3; k++) p->nrm[3 * M + k] = g[k] / gn;
            p->nok[M] = 1;
        }
    }
    if (p->nok[M] != 1) return 0;
    memcpy(n, p->nrm + 3 * M, 3 * sizeof(double));
    return 1;
}

/* The master of bodies A and B (contact_penalty.h): the one whose nodes are all fixed,
 * else the one with more particles, else the lower index. */
static int master_body(const nm_penalty *p, int A, int B)
{
    if (p->bfixed[A] != p->bfixed[B]) return p->bfixed[A] ? A : B;
    if (p->bcount[A] != p->bcount[B]) return p->bcount[A] > p->bcount[B] ? A : B;
    return A < B ? A : B;
}

/* Pair (P, Q) of --penalty-dir=master: e (from P towards Q) the master node's outward
 * normal n_M (M = P: e = n_P; M = Q: e = -n_Q), the weight's lattice the master's
 * spacing, the energy tapered (tapered); no force where the master node is not a surface
 * node.  As gap_pair; *e set. */
static double master_pair(nm_penalty *p, const nm_contact *ct, const nm_csr *c, const double *x, int P, int Q,
                          double K, double R, double s, const double d[3], double e[3], double fQ[3], double *k)
{
    int M = master_body(p, nm_contact_body(ct, P), nm_contact_body(ct, Q)) == nm_contact_body(ct, P) ? P : Q, i;
    if (!master_normal(p, ct, c, x, M, e)) return 0.0;
    if (M == Q)
        for (i = 0; i < 3; i++) e[i] = -e[i];
    return gap_pair(p, K, R, s, p->h[M], 1, d, e, fQ, k);
}

/* One pair (P, Q): its forces into out [3n] (f_int sign), its spring into the
 * Gershgorin rows; returns its stored energy. */
static double pair(nm_penalty *p, const nm_contact *ct, const nm_csr *c, int P, int Q, const double *x, double *out)
{
    double d[3], r2, r, s = p->r[P] + p->r[Q], delta, e[3], F, U = 0.0, k = 0.0, K, R, cross, fQ[3], reach = s;
    int i;
    if (p->dir == NM_PDIR_NORMAL_GAP) reach = sqrt(s * s + PEN_GAP_REACH * PEN_GAP_REACH * s * s / (p->rscale * p->rscale));
    if (p->dir == NM_PDIR_MASTER) {
        double hm = p->h[P] > p->h[Q] ? p->h[P] : p->h[Q];
        reach = sqrt(s * s + PEN_GAP_REACH * PEN_GAP_REACH * hm * hm);
    }
    for (i = 0; i < 3; i++) d[i] = x[3 * Q + i] - x[3 * P + i];
    r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (!(r2 < reach * reach)) return 0.0;
    r = sqrt(r2);
    if (!(r > 1e-12 * s)) return 0.0;   /* coincident: no direction */
    K = 2.0 * p->K[P] * p->K[Q] / (p->K[P] + p->K[Q]);
    R = p->r[P] * p->r[Q] / s;
    if (p->dir == NM_PDIR_MASTER) {
        U = master_pair(p, ct, c, x, P, Q, K, R, s, d, e, fQ, &k);
        if (U <= 0.0) return 0.0;
        delta = s - (e[0] * d[0] + e[1] * d[1] + e[2] * d[2]);
    } else if (p->dir == NM_PDIR_NORMAL_GAP && pair_normal(p, ct, c, P, Q, e)) {
        U = gap_pair(p, K, R, s, s / p->rscale, 0, d, e, fQ, &k);
        if (U <= 0.0) return 0.0;
        delta = s - (e[0] * d[0] + e[1] * d[1] + e[2] * d[2]);
    } else {
        if (r >= s) return 0.0;
        if (p->dir == NM_PDIR_NORMAL_GAP) p->st.fallbacks += 1.0;
        delta = s - r;
        F = nm_penalty_law(p->law, K, R, s, delta, &U, &k);
        pair_direction(p, ct, c, P, Q, d, r, e);
        for (i = 0; i < 3; i++) fQ[i] = -F * e[i];   /* physical force -F e on P, +F e on Q */
    }
    for (i = 0; i < 3; i++) {
        out[3 * P + i] -= fQ[i];
        out[3 * Q + i] += fQ[i];
    }
    cross = sqrt(p->invm[P] * p->invm[Q]);
    p->g[P] += k * (p->invm[P] + cross);
    p->g[Q] += k * (p->invm[Q] + cross);
    p->st.pairs++;
    if (delta / s > p->st.overlap_max) p->st.overlap_max = delta / s;
    return U;
}

/* Every pair once into out [3n] (zeroed here). */
static void all_pairs(nm_penalty *p, const nm_contact *ct, const nm_csr *c, const unsigned char *mixed,
                      const double *x, double *out)
{
    int P, j, n = p->n;
    double U = 0.0, w = 0.0;
    memset(out, 0, 3 * (size_t)n * sizeof(double));
    memset(p->g, 0, (size_t)n * sizeof(double));
    if (p->dir != NM_PDIR_MASTER) memset(p->nok, 0, (size_t)n);
    else
        for (P = 0; P < n; P++)
            if (p->invm[P] != 0.0) p->nok[P] = 0;   /* a fixed node keeps its normal */
    p->st.pairs = 0;
    for (P = 0; P < n; P++) {
        int bP = nm_contact_body(ct, P);
        if (mixed && !mixed[P]) continue;
        for (j = c->off[P]; j < c->off[P + 1]; j++) {
            int Q = c->idx[j];
            if (nm_contact_body(ct, Q) == bP) continue;
            if (Q < P && row_holds(c, Q, P)) continue;   /* taken at Q */
            U += pair(p, ct, c, P, Q, x, out);
        }
    }
    for (P = 0; P < n; P++)
        if (p->g[P] > w) w = p->g[P];
    p->omega2 = w;
    p->st.energy = U;
    if (p->st.pairs > p->st.pairs_max) p->st.pairs_max = p->st.pairs;
}

void nm_penalty_forces(nm_penalty *p, const nm_contact *ct, const nm_csr *cand, const unsigned char *mixed,
                       const double *x, double *fint)
{
    int i;
    double *t = p->fold;
    p->fold = p->f;
    p->f = t;
    all_pairs(p, ct, cand, mixed, x, p->f);
    for (i = 0; i < 3 * p->n; i++) fint[i] += p->f[i];
}

void nm_penalty_restore(nm_penalty *p, const double *f, double omega2)
{
    memcpy(p->f, f, 3 * (size_t)p->n * sizeof(double));   /* swapped into fold by the next evaluation */
    p->omega2 = omega2;
}

const double *nm_penalty_fnow(const nm_penalty *p)
{
    return p->f;
}

const double *nm_penalty_fold(const nm_penalty *p)
{
    return p->fold;
}

double nm_penalty_omega2(const nm_penalty *p)
{
    return p ? p->omega2 : 0.0;
}

void nm_penalty_get_stats(const nm_penalty *p, nm_penalty_stats *st)
{
    *st = p->st;
}
