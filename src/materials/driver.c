/* driver.c - the material-point driver (see driver.h): drives one point of any model
 * along a strain or mixed strain/stress path and reports a row per increment; and the
 * command `nmap material`, which writes those rows as CSV.
 * The only file of src/ that prints (the command's usage and its CSV), like prepro.c.
 * Calls: material.h (the registry, setup, options), control.h (a deck's material set),
 * error.h, libc, libm. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "control.h"
#include "error.h"
#include "material.h"
#include "materials/driver.h"

#define NM_MP_MAXHIST 64
#define NEWTON_MAXIT 60

static const char *const path_names[NM_MP_NPATH] = {
    "hydro", "uniaxial-strain", "unconfined", "tension", "triaxial-c", "triaxial-e", "shear", "strain" };

int nm_mp_path_of(const char *name)
{
    int k;
    for (k = 0; k < NM_MP_NPATH; k++)
        if (strcmp(name, path_names[k]) == 0) return k;
    return -1;
}

const char *nm_mp_path_name(int type)
{
    return type >= 0 && type < NM_MP_NPATH ? path_names[type] : "?";
}

/* ---------------------------------------------------------------- small tensors */

/* Rodrigues: R = I + sin(phi) [n]x + (1 - cos(phi)) [n]x^2, row-major. */
static void rotation(const double axis[3], double phi, double R[9])
{
    double n[3], len = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    double s = sin(phi), c1 = 1.0 - cos(phi), K[9], K2[9];
    int i, j, k;
    for (i = 0; i < 3; i++) n[i] = len > 0.0 ? axis[i] / len : (i == 2);
    K[0] = 0; K[1] = -n[2]; K[2] = n[1];
    K[3] = n[2]; K[4] = 0; K[5] = -n[0];
    K[6] = -n[1]; K[7] = n[0]; K[8] = 0;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double t = 0.0;
            for (k = 0; k < 3; k++) t += K[3 * i + k] * K[3 * k + j];
            K2[3 * i + j] = t;
        }
    for (i = 0; i < 9; i++) R[i] = (i % 4 == 0 ? 1.0 : 0.0) + s * K[i] + c1 * K2[i];
}

/* out = A a A^T (tr = 0) or A^T a A (tr = 1), symmetric Voigt a. */
static void transform(const double A[9], int tr, const double a[6], double out[6])
{
    double M[3][3], T[3][3], B[3][3];
    int i, j, k;
    M[0][0] = a[0]; M[1][1] = a[1]; M[2][2] = a[2];
    M[0][1] = M[1][0] = a[3]; M[1][2] = M[2][1] = a[4]; M[0][2] = M[2][0] = a[5];
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double t = 0.0;
            for (k = 0; k < 3; k++) t += (tr ? A[3 * k + i] : A[3 * i + k]) * M[k][j];
            T[i][j] = t;
        }
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double t = 0.0;
            for (k = 0; k < 3; k++) t += T[i][k] * (tr ? A[3 * k + j] : A[3 * j + k]);
            B[i][j] = t;
        }
    out[0] = B[0][0]; out[1] = B[1][1]; out[2] = B[2][2];
    out[3] = 0.5 * (B[0][1] + B[1][0]);
    out[4] = 0.5 * (B[1][2] + B[2][1]);
    out[5] = 0.5 * (B[0][2] + B[2][0]);
}

static double von_mises(const double s[6])
{
    double a = s[0] - s[1], b = s[1] - s[2], c = s[2] - s[0];
    return sqrt(0.5 * (a * a + b * b + c * c) + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
}

/* ---------------------------------------------------------------- one increment */

typedef struct {
    const nm_material *m;
    const nm_mp_path *path;
    double sig[6];           /* lab frame */
    double hist[NM_MP_MAXHIST];
    double eps[6];           /* material frame */
    double ev;               /* tr eps */
    double work;
    int n, ntot;             /* increments done, in all */
} mp_state;

/* Apply the material-frame increment d from the state st into (sigA, hist_out);
 * sigA is the stress rotated back to the material frame. */
static int trial(const mp_state *st, const double d[6], double dt, double sigA[6], double *hist_out)
{
    const nm_mp_path *pa = st->path;
    double Rn[9], R1[9], dQ[9], dB[6], sB[6], ev1;
    nm_matctx ctx;
    int i, j, k, rot = pa->rot_angle != 0.0;
    memcpy(hist_out, st->hist, (size_t)st->m->cls->nhist * sizeof(double));
    for (i = 0; i < 6; i++) { dB[i] = d[i]; sB[i] = st->sig[i]; }
    ev1 = st->ev + d[0] + d[1] + d[2];
    ctx.dt = dt;
    ctx.J = exp(ev1);
    ctx.h = pa->h;
    ctx.Q = NULL;
    if (rot) {
        rotation(pa->rot_axis, pa->rot_angle * st->n / st->ntot, Rn);
        rotation(pa->rot_axis, pa->rot_angle * (st->n + 1) / st->ntot, R1);
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                double t = 0.0;
                for (k = 0; k < 3; k++) t += R1[3 * i + k] * Rn[3 * j + k];
                dQ[3 * i + j] = t;
            }
        transform(R1, 0, d, dB);
        transform(dQ, 0, st->sig, sB);
        ctx.Q = dQ;
    }
    if (st->m->cls->update(st->m, &ctx, dB, sB, hist_out) != NM_OK) return NM_ERR;
    if (rot) transform(R1, 1, sB, sigA);
    else for (i = 0; i < 6; i++) sigA[i] = sB[i];
    return NM_OK;
}

/* Gaussian elimination with partial pivoting of the n x (n+1) system A (n <= 3);
 * returns 1 when a pivot is below tiny. */
static int solve_small(int n, double A[3][4], double tiny, double x[3])
{
    int c, r, j;
    for (c = 0; c < n; c++) {
        int piv = c;
        for (r = c + 1; r < n; r++)
            if (fabs(A[r][c]) > fabs(A[piv][c])) piv = r;
        if (!(fabs(A[piv][c]) > tiny)) return 1;
        if (piv != c)
            for (j = 0; j <= n; j++) { double t = A[c][j]; A[c][j] = A[piv][j]; A[piv][j] = t; }
        for (r = c + 1; r < n; r++) {
            double f = A[r][c] / A[c][c];
            for (j = c; j <= n; j++) A[r][j] -= f * A[c][j];
        }
    }
    for (r = n - 1; r >= 0; r--) {
        double t = A[r][n];
        for (j = r + 1; j < n; j++) t -= A[r][j] * x[j];
        x[r] = t / A[r][r];
    }
    return 0;
}

/* Solve the stress-held components: d[idx[j]] such that sigA[idx[j]] = tgt[j]. */
static int solve_mixed(const mp_state *st, double d[6], const int *idx, const double *tgt, int nu,
                       double dt, double scale, double escale, double sigA[6], double *hist_out)
{
    double r[3], rn, J[3][3], u0[3];
    int it, i, j;
    if (trial(st, d, dt, sigA, hist_out) != NM_OK) return NM_ERR;
    if (nu == 0) return NM_OK;
    for (it = 0; it < NEWTON_MAXIT; it++) {
        double tol = 1e-10 * scale, du[3], lam;
        int ls;
        rn = 0.0;
        for (j = 0; j < nu; j++) {
            r[j] = sigA[idx[j]] - tgt[j];
            if (fabs(r[j]) > rn) rn = fabs(r[j]);
        }
        if (rn <= tol) return NM_OK;
        /* finite-difference Jacobian */
        for (j = 0; j < nu; j++) {
            double dd[6], sp[6], hp[NM_MP_MAXHIST], del = 1e-7 * (fabs(d[idx[j]]) > escale ? fabs(d[idx[j]]) : escale);
            memcpy(dd, d, sizeof dd);
            dd[idx[j]] += del;
            if (trial(st, dd, dt, sp, hp) != NM_OK) return NM_ERR;
            for (i = 0; i < nu; i++) J[i][j] = (sp[idx[i]] - sigA[idx[i]]) / del;
        }
        /* Newton step over the unknowns that move the stress (a column of zeros: a failed
         * direction that carries nothing at this state; its value is kept and its
         * residual checked at the end).  A singular system (directions that move the
         * stress only together, at failure) gets a small diagonal shift. */
        {
            double A[3][4], x[3], Mref = st->m->K + 4.0 * st->m->G / 3.0;
            int act[3], na = 0, reg;
            for (j = 0; j < nu; j++) {
                double cm = 0.0;
                for (i = 0; i < nu; i++) if (fabs(J[i][j]) > cm) cm = fabs(J[i][j]);
                du[j] = 0.0;
                if (cm > 1e-10 * Mref) act[na++] = j;
            }
            if (na == 0) break;
            for (reg = 0; reg < 2; reg++) {
                for (i = 0; i < na; i++) {
                    for (j = 0; j < na; j++) A[i][j] = J[act[i]][act[j]] + (reg && i == j ? 1e-6 * Mref : 0.0);
                    A[i][na] = -r[act[i]];
                }
                if (solve_small(na, A, 1e-14 * Mref, x) == 0) break;
            }
            if (reg == 2) return NM_ERR;
            for (i = 0; i < na; i++) du[act[i]] = x[i];
        }
        /* backtracking on the largest residual */
        for (j = 0; j < nu; j++) u0[j] = d[idx[j]];
        lam = 1.0;
        for (ls = 0; ls < 12; ls++) {
            double rt = 0.0;
            for (j = 0; j < nu; j++) d[idx[j]] = u0[j] + lam * du[j];
            if (trial(st, d, dt, sigA, hist_out) != NM_OK) return NM_ERR;
            for (j = 0; j < nu; j++)
                if (fabs(sigA[idx[j]] - tgt[j]) > rt) rt = fabs(sigA[idx[j]] - tgt[j]);
            if (rt < rn) break;
            lam *= 0.5;
        }
    }
    rn = 0.0;
    for (j = 0; j < nu; j++)
        if (fabs(sigA[idx[j]] - tgt[j]) > rn) rn = fabs(sigA[idx[j]] - tgt[j]);
    return rn <= 1e-6 * scale ? NM_OK : NM_ERR;
}

static void fill_row(const mp_state *st, int stage, double e, nm_mp_row *row)
{
    const nm_material_class *cls = st->m->cls;
    double sA[6];
    int i;
    if (st->path->rot_angle != 0.0) {
        double R[9];
        rotation(st->path->rot_axis, st->path->rot_angle * st->n / st->ntot, R);
        transform(R, 1, st->sig, sA);
    } else {
        for (i = 0; i < 6; i++) sA[i] = st->sig[i];
    }
    row->step = st->n;
    row->stage = stage;
    row->e = e;
    for (i = 0; i < 6; i++) { row->eps[i] = st->eps[i]; row->sig[i] = sA[i]; }
    row->p = -(sA[0] + sA[1] + sA[2]) / 3.0;
    row->q = von_mises(sA);
    row->ev = st->ev;
    row->mu = exp(-st->ev) - 1.0;
    row->dmg_s = cls->hist_damage_shear >= 0 ? st->hist[cls->hist_damage_shear] : 0.0;
    row->dmg_t = cls->hist_damage_tension >= 0 ? st->hist[cls->hist_damage_tension] : 0.0;
    row->eps_p = cls->hist_eps_p >= 0 ? st->hist[cls->hist_eps_p] : 0.0;
    row->work = st->work;
}

/* The strain/stress split of one increment of the path. */
static int increment_spec(const nm_mp_path *pa, int stage, double de, const double dv[6], double frac,
                          double d[6], int *idx, double *tgt)
{
    int nu = 0, i;
    for (i = 0; i < 6; i++) d[i] = 0.0;
    if (stage == 0) {          /* triaxial confinement: hydrostatic stress ramp */
        for (i = 0; i < 3; i++) { idx[nu] = i; tgt[nu] = -pa->confine * frac; d[i] = -1e-12; nu++; }
        return nu;
    }
    switch (pa->type) {
    case NM_MP_HYDRO:
        d[0] = d[1] = d[2] = de / 3.0;
        break;
    case NM_MP_UNIAXIAL_STRAIN:
        d[0] = de;
        break;
    case NM_MP_UNCONFINED:
    case NM_MP_TENSION:
        d[0] = de;
        idx[0] = 1; tgt[0] = 0.0;
        idx[1] = 2; tgt[1] = 0.0;
        nu = 2;
        break;
    case NM_MP_TRIAXIAL_C:
    case NM_MP_TRIAXIAL_E:
        d[0] = de;
        idx[0] = 1; tgt[0] = -pa->confine;
        idx[1] = 2; tgt[1] = -pa->confine;
        nu = 2;
        break;
    case NM_MP_STRAIN:
        for (i = 0; i < 6; i++) d[i] = dv[i];
        break;
    default:
        d[3] = de;
        break;
    }
    return nu;
}

int nm_mp_run(const nm_material *m, const nm_mp_path *pa, nm_mp_row_fn row, void *user,
              char *err, int errlen)
{
    mp_state st;
    nm_mp_row r;
    double e = 0.0, last_u[6] = { 0, 0, 0, 0, 0, 0 };
    int triax = pa->type == NM_MP_TRIAXIAL_C || pa->type == NM_MP_TRIAXIAL_E;
    int nconf = triax ? (pa->confine_steps > 0 ? pa->confine_steps : pa->steps) : 0;
    int full = pa->type == NM_MP_STRAIN, nseg = full ? pa->ntarget / 6 : pa->ntarget;
    int seg, k, i;
    if (m->cls->nhist > NM_MP_MAXHIST) {
        snprintf(err, (size_t)errlen, "model history of %d values exceeds the driver's %d", m->cls->nhist, NM_MP_MAXHIST);
        return NM_ERR;
    }
    if (pa->steps < 1 || pa->ntarget < 1 || pa->ntarget > NM_MP_MAXTARGET || !(pa->rate > 0.0)
        || (full && pa->ntarget % 6 != 0)) {
        snprintf(err, (size_t)errlen, "path: need steps >= 1, 1..%d targets (strain: six per target) and rate > 0",
                 NM_MP_MAXTARGET);
        return NM_ERR;
    }
    memset(&st, 0, sizeof st);
    st.m = m;
    st.path = pa;
    st.ntot = nconf + nseg * pa->steps;
    if (m->cls->init_history) m->cls->init_history(m, st.hist);
    fill_row(&st, triax ? 0 : 1, 0.0, &r);
    if (row && row(&r, user)) return NM_OK;
    for (seg = -1; seg < nseg; seg++) {
        int stage = seg < 0 ? 0 : 1, nsteps = stage == 0 ? nconf : pa->steps;
        double de = stage == 0 ? 0.0 : (pa->target[seg] - e) / pa->steps, dv[6] = { 0, 0, 0, 0, 0, 0 };
        if (full && stage == 1) {   /* the strain path: de the largest component increment */
            de = 0.0;
            for (i = 0; i < 6; i++) {
                dv[i] = (pa->target[6 * seg + i] - st.eps[i]) / pa->steps;
                if (fabs(dv[i]) > fabs(de)) de = dv[i];
            }
        }
        double scale = fabs(pa->confine) + m->G * (fabs(de) > 1e-6 ? fabs(de) : 1e-6);
        /* strain scale of one increment (finite-difference steps) */
        double escale = stage == 0 ? fabs(pa->confine) / (3.0 * m->K * (nconf > 0 ? nconf : 1)) : fabs(de);
        if (!(escale > 1e-12)) escale = 1e-12;
        for (k = 0; k < nsteps; k++) {
            double d[6], tgt[3], sA[6], hnew[NM_MP_MAXHIST], dt, dw = 0.0;
            int idx[3], nu;
            nu = increment_spec(pa, stage, de, dv, (double)(k + 1) / (nsteps > 0 ? nsteps : 1), d, idx, tgt);
            if (full && stage == 1 && k == nsteps - 1)   /* land on the target */
                for (i = 0; i < 6; i++) d[i] = pa->target[6 * seg + i] - st.eps[i];
            for (i = 0; i < nu; i++)
                if (last_u[idx[i]] != 0.0) d[idx[i]] = last_u[idx[i]];
            dt = stage == 0 ? 1e-3 / pa->rate / (nconf > 0 ? nconf : 1) : fabs(de) / pa->rate;
            if (!(dt > 0.0)) dt = 1e-12;
            if (solve_mixed(&st, d, idx, tgt, nu, dt, scale + 1e-3 * von_mises(st.sig) + 1e-3 * fabs(st.sig[0] + st.sig[1] + st.sig[2]),
                            escale, sA, hnew) != NM_OK) {
                snprintf(err, (size_t)errlen, "%s path, step %d (e = %g): the model failed or the stress "
                         "control did not converge", nm_mp_path_name(pa->type), st.n + 1, e + de);
                return NM_ERR;
            }
            for (i = 0; i < 6; i++) last_u[i] = 0.0;
            for (i = 0; i < nu; i++) last_u[idx[i]] = d[idx[i]];
            /* work: trapezoid of sig : d eps in the material frame (tensor shears twice) */
            {
                double s0[6];
                if (pa->rot_angle != 0.0) {
                    double R[9];
                    rotation(pa->rot_axis, pa->rot_angle * st.n / st.ntot, R);
                    transform(R, 1, st.sig, s0);
                } else {
                    for (i = 0; i < 6; i++) s0[i] = st.sig[i];
                }
                for (i = 0; i < 6; i++) dw += (i < 3 ? 0.5 : 1.0) * (s0[i] + sA[i]) * d[i];
            }
            /* accept: the stored stress is the lab one */
            {
                double Rl[9];
                if (pa->rot_angle != 0.0) {
                    rotation(pa->rot_axis, pa->rot_angle * (st.n + 1) / st.ntot, Rl);
                    transform(Rl, 0, sA, st.sig);
                } else {
                    for (i = 0; i < 6; i++) st.sig[i] = sA[i];
                }
            }
            memcpy(st.hist, hnew, (size_t)m->cls->nhist * sizeof(double));
            for (i = 0; i < 6; i++) st.eps[i] += d[i];
            st.ev += d[0] + d[1] + d[2];
            st.work += dw;
            st.n++;
            if (stage == 1) e = full ? st.eps[0] : e + de;
            fill_row(&st, stage, e, &r);
            if (row && row(&r, user)) return NM_OK;
        }
        if (stage == 1) e = full ? st.eps[0] : pa->target[seg];
    }
    return NM_OK;
}

/* ---------------------------------------------------------------- the command */

static void driver_usage(FILE *f)
{
    fprintf(f,
        "usage: nmap material (--type N --params \"P1 P2 ...\" | --deck NMAP_Input.dat --set ID)\n"
        "                     [--path PATH] [--to E1,E2,...] [--steps N] [--confine P]\n"
        "                     [--confine-steps N] [--rate R] [--h L] [--rotate ANGLE]\n"
        "                     [--axis X,Y,Z] [--option NAME=VALUE]... [-o FILE.csv]\n"
        "       nmap material --list\n"
        "\n"
        "Drives one material point of model type N (1 elastic, 2 Drucker-Prager, 3 J2, 4 AFC\n"
        "macroscale, 5 AFC multiscale) with the parameters of Tables 1-4 (as in a control\n"
        "file; CONVERT applied by the AFC), or of material set ID of a control file, along\n"
        "a path, and writes one CSV row per increment (stdout without -o): step, stage, e,\n"
        "strains, stresses (tension positive), p, q (von Mises), ev = tr eps, mu, shear and\n"
        "tension damage, plastic strain, work per unit volume.\n"
        "\n"
        "  --path      hydro (e = tr eps) | uniaxial-strain (e = eps_xx) | unconfined and\n"
        "              tension (e = eps_xx, sigma_yy = sigma_zz = 0) | triaxial-c and\n"
        "              triaxial-e (confinement to --confine, then e = eps_xx with\n"
        "              sigma_yy = sigma_zz = -confine; e < 0 compression, e > 0 extension) |\n"
        "              shear (e = eps_xy, tensor) | strain (every strain prescribed; --to\n"
        "              gives six values per target: eps_xx,eps_yy,eps_zz,eps_xy,eps_yz,eps_xz)\n"
        "                                                    default uniaxial-strain\n"
        "  --to        targets of e, comma separated (several: cyclic)   default -0.01\n"
        "  --steps     increments per target segment                     default 200\n"
        "  --confine   confining pressure, Pa (compression positive)     default 0\n"
        "  --rate      |de/dt| in 1/s (the time step the model sees)     default 1\n"
        "  --h         cell size, m (MIDM tension damage)                default 0.01\n"
        "  --rotate    superposed rigid rotation at the end of the path, rad; the rows give\n"
        "              the stress rotated back (objectivity audit)       default 0\n"
        "  --axis      rotation axis                                      default 1,1,1\n"
        "  --option    a model option (see --list), repeatable\n"
        "  --list      print the models, their parameter tables and options\n");
}

static void list_models(FILE *f)
{
    int t, j;
    for (t = 1; t <= 5; t++) {
        const nm_material_class *cls = nm_material_class_of(t);
        if (!cls) continue;
        fprintf(f, "type %d: %s, %d parameters:\n", t, cls->title, cls->nparam);
        for (j = 0; j < cls->nparam; j++) {
            static const char *const unit[] = { "dimensionless", "stress", "1/stress", "density",
                                                "1/s", "flag 0/1", "unit multiplier" };
            fprintf(f, "  %2d %-8s %-50s %s\n", j + 1, cls->param[j].name, cls->param[j].desc,
                    unit[cls->param[j].unit]);
        }
        for (j = 0; j < cls->nopt; j++)
            fprintf(f, "  option %s=%s (default %s): %s\n", cls->opt[j].name,
                    cls->opt[j].choices ? cls->opt[j].choices : "NUMBER", cls->opt[j].deflt, cls->opt[j].doc);
    }
}

static int write_row(const nm_mp_row *r, void *user)
{
    FILE *f = user;
    int i;
    fprintf(f, "%d,%d,%.10e", r->step, r->stage, r->e);
    for (i = 0; i < 6; i++) fprintf(f, ",%.10e", r->eps[i]);
    for (i = 0; i < 6; i++) fprintf(f, ",%.10e", r->sig[i]);
    fprintf(f, ",%.10e,%.10e,%.10e,%.10e,%.10e,%.10e,%.10e,%.10e\n", r->p, r->q, r->ev, r->mu,
            r->dmg_s, r->dmg_t, r->eps_p, r->work);
    return 0;
}

static int parse_list(const char *s, double *v, int max)
{
    int n = 0;
    char *end;
    while (*s) {
        double x = strtod(s, &end);
        if (end == s || n >= max || !isfinite(x)) return -1;
        v[n++] = x;
        s = end;
        while (*s == ',' || *s == ' ') s++;
    }
    return n;
}

static int bad(const char *what, const char *arg)
{
    fprintf(stderr, "error: nmap material: %s, found '%s' (nmap material --help)\n", what, arg ? arg : "");
    return 2;
}

/* the material of set `set` of a control file */
static int material_from_deck(const char *path, int set, nm_material *m)
{
    nm_control c;
    int k, rc = NM_ERR;
    char err[512] = "";
    memset(&c, 0, sizeof c);
    if (nm_control_read(path, &c) != NM_OK) return NM_ERR;
    for (k = 0; k < c.nmat; k++)
        if (c.mat[k].id == set) break;
    if (k == c.nmat) {
        nm_fail(path, 0, "no material set %d in the control file", set);
    } else {
        const nm_matset *ms = &c.mat[k];
        const nm_material_class *cls = nm_material_class_of(ms->type);
        if (!cls)
            nm_fail(path, ms->line, "material set %d: type %d is not implemented", set, ms->type);
        else if (nm_material_init(m, cls, ms->id, ms->param, ms->nparam, err, (int)sizeof err) != NM_OK)
            nm_fail(path, ms->param_line, "material set %d (%s): %s", set, cls->name, err);
        else
            rc = NM_OK;
    }
    nm_control_free(&c);
    return rc;
}

int nm_material_driver_main(int argc, char **argv)
{
    nm_material m;
    nm_mp_path pa;
    const char *deck = NULL, *params = NULL, *out = NULL;
    const char *opt[32];
    int nopt = 0, type = 0, set = -1, i, rc;
    char err[512] = "";
    FILE *f = stdout;
    memset(&pa, 0, sizeof pa);
    pa.type = NM_MP_UNIAXIAL_STRAIN;
    pa.ntarget = 1;
    pa.target[0] = -0.01;
    pa.steps = 200;
    pa.rate = 1.0;
    pa.h = 0.01;
    pa.rot_axis[0] = pa.rot_axis[1] = pa.rot_axis[2] = 1.0;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        char *end;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) { driver_usage(stdout); return 0; }
        if (strcmp(a, "--list") == 0) { list_models(stdout); return 0; }
        if (!v) return bad("missing value after the option", a);
        i++;
        if (strcmp(a, "--type") == 0) {
            type = (int)strtol(v, &end, 10);
            if (*end || !nm_material_class_of(type)) return bad("--type: expected a material type 1-5", v);
        } else if (strcmp(a, "--params") == 0) params = v;
        else if (strcmp(a, "--deck") == 0) deck = v;
        else if (strcmp(a, "--set") == 0) {
            set = (int)strtol(v, &end, 10);
            if (*end) return bad("--set: expected a material set id", v);
        } else if (strcmp(a, "--path") == 0) {
            pa.type = nm_mp_path_of(v);
            if (pa.type < 0) return bad("--path: expected hydro, uniaxial-strain, unconfined, tension, triaxial-c, triaxial-e, shear or strain", v);
        } else if (strcmp(a, "--to") == 0) {
            pa.ntarget = parse_list(v, pa.target, NM_MP_MAXTARGET);
            if (pa.ntarget < 1) return bad("--to: expected 1 to 64 comma-separated strains", v);
        } else if (strcmp(a, "--steps") == 0 || strcmp(a, "--confine-steps") == 0) {
            long n = strtol(v, &end, 10);
            if (*end || n < 1 || n > 100000000L) return bad("expected a positive step count", v);
            if (a[2] == 's') pa.steps = (int)n; else pa.confine_steps = (int)n;
        } else if (strcmp(a, "--confine") == 0 || strcmp(a, "--rate") == 0 || strcmp(a, "--h") == 0
                   || strcmp(a, "--rotate") == 0) {
            double x = strtod(v, &end);
            if (*end || end == v || !isfinite(x)) return bad("expected a number", v);
            if (a[2] == 'c') pa.confine = x;
            else if (a[3] == 'a') { if (!(x > 0.0)) return bad("--rate: expected > 0", v); pa.rate = x; }
            else if (a[2] == 'h') { if (!(x > 0.0)) return bad("--h: expected > 0", v); pa.h = x; }
            else pa.rot_angle = x;
        } else if (strcmp(a, "--axis") == 0) {
            if (parse_list(v, pa.rot_axis, 3) != 3) return bad("--axis: expected X,Y,Z", v);
        } else if (strcmp(a, "--option") == 0) {
            if (nopt >= 32 || !strchr(v, '=')) return bad("--option: expected NAME=VALUE", v);
            opt[nopt++] = v;
        } else if (strcmp(a, "-o") == 0) out = v;
        else return bad("unknown option", a);
    }
    if (deck) {
        if (set < 0) return bad("--deck needs --set ID", deck);
        if (material_from_deck(deck, set, &m) != NM_OK) {
            fprintf(stderr, "error: %s\n", nm_errmsg());
            return 1;
        }
    } else {
        double p[NM_MAX_MAT_PARAMS + 1];
        const nm_material_class *cls = nm_material_class_of(type);
        int np;
        if (!cls || !params) return bad("expected --type N --params \"...\" or --deck FILE --set ID", "");
        np = parse_list(params, p, NM_MAX_MAT_PARAMS + 1);
        if (np < 0) return bad("--params: expected numbers", params);
        if (nm_material_init(&m, cls, 1, p, np, err, (int)sizeof err) != NM_OK) {
            fprintf(stderr, "error: nmap material: %s\n", err);
            return 1;
        }
    }
    for (i = 0; i < nopt; i++) {
        char name[64];
        const char *eq = strchr(opt[i], '=');
        size_t len = (size_t)(eq - opt[i]);
        if (len >= sizeof name) return bad("--option: name too long", opt[i]);
        memcpy(name, opt[i], len);
        name[len] = '\0';
        if (nm_material_set_option(&m, name, eq + 1, err, (int)sizeof err) != NM_OK) {
            fprintf(stderr, "error: nmap material: %s\n", err);
            return 1;
        }
    }
    if (pa.type == NM_MP_STRAIN && pa.ntarget % 6 != 0) {   /* refused before any CSV is written */
        fprintf(stderr, "error: nmap material: --path strain: --to needs six strains per target "
                        "(eps_xx,eps_yy,eps_zz,eps_xy,eps_yz,eps_xz), found %d values\n", pa.ntarget);
        return 1;
    }
    if (out) {
        f = fopen(out, "w");
        if (!f) { fprintf(stderr, "error: %s: cannot write\n", out); return 1; }
    }
    fprintf(f, "step,stage,e,eps_xx,eps_yy,eps_zz,eps_xy,eps_yz,eps_xz,sig_xx,sig_yy,sig_zz,sig_xy,"
               "sig_yz,sig_xz,p,q,ev,mu,damage_shear,damage_tension,eps_p,work\n");
    rc = nm_mp_run(&m, &pa, write_row, f, err, (int)sizeof err);
    if (out) fclose(f);
    if (rc != NM_OK) {
        fprintf(stderr, "error: nmap material: %s\n", err);
        return 1;
    }
    return 0;
}
