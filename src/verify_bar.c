/* verify_bar.c - see verify_bar.h. */
#include <math.h>
#include <string.h>
#include "error.h"
#include "mem.h"
#include "verify_bar.h"

static double wrap4(double s, double L)
{
    double r = fmod(s, 4.0 * L);
    return r < 0.0 ? r + 4.0 * L : r;
}

static double square_wave(double s, double L) { return wrap4(s, L) < 2.0 * L ? 1.0 : -1.0; }

static double triangle_wave(double s, double L)
{
    double r = wrap4(s, L);
    return r <= 2.0 * L ? r : 4.0 * L - r;
}

double nm_bar_exact_u(double xi, double t, double L, double c, double W0)
{
    return W0 / (2.0 * c) * (triangle_wave(xi + c * t, L) - triangle_wave(xi - c * t, L));
}

double nm_bar_exact_v(double xi, double t, double L, double c, double W0)
{
    return 0.5 * W0 * (square_wave(xi + c * t, L) + square_wave(xi - c * t, L));
}

static int count_nodes_at(const nm_model *m, int axis, double x, double tol, int *out)
{
    int i, k = 0;
    for (i = 0; i < m->n; i++)
        if (fabs(m->X[3 * i + axis] - x) <= tol) {
            if (out) out[k] = i;
            k++;
        }
    return k;
}

int nm_barcheck_init(nm_barcheck *b, const nm_case *cs, const char *csv_path)
{
    const nm_model *m = &cs->mdl;
    const nm_material *mat = &cs->mats[0];
    double lo[3], hi[3], tol, xfree, xmid, best;
    int i, d, axis = 0, nfixed = 0, fixed_lo = 0, fixed_hi = 0;
    memset(b, 0, sizeof *b);
    if (cs->ctl.nmat != 1 || mat->cls->type != NM_MAT_ELASTIC)
        return nm_fail(NULL, 0, "--verify=wavebar needs a single linear elastic material");
    for (d = 0; d < 3; d++) lo[d] = hi[d] = m->X[d];
    for (i = 0; i < m->n; i++)
        for (d = 0; d < 3; d++) {
            if (m->X[3 * i + d] < lo[d]) lo[d] = m->X[3 * i + d];
            if (m->X[3 * i + d] > hi[d]) hi[d] = m->X[3 * i + d];
        }
    for (d = 1; d < 3; d++)
        if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
    b->axis = axis;
    b->L = hi[axis] - lo[axis];
    tol = 1e-9 * b->L;
    for (i = 0; i < m->n; i++) {
        if (m->dof[3 * i + axis] != NM_DOF_FIXED) continue;
        nfixed++;
        if (fabs(m->X[3 * i + axis] - lo[axis]) <= tol) fixed_lo++;
        else if (fabs(m->X[3 * i + axis] - hi[axis]) <= tol) fixed_hi++;
    }
    if (nfixed == 0 || (fixed_lo != nfixed && fixed_hi != nfixed))
        return nm_fail(NULL, 0, "--verify=wavebar needs all fixed nodes at one end of the bar (found %d fixed, "
                                "%d at the low end, %d at the high end)", nfixed, fixed_lo, fixed_hi);
    b->x_fixed = fixed_lo == nfixed ? lo[axis] : hi[axis];
    xfree = fixed_lo == nfixed ? hi[axis] : lo[axis];
    b->e = xfree > b->x_fixed ? 1.0 : -1.0;
    b->c = sqrt(mat->E / mat->rho);
    if (mat->nu != 0.0)
        nm_warn(NULL, 0, "--verify=wavebar: NU = %g; the 1-D solution is exact only for NU = 0", mat->nu);
    b->nfree = count_nodes_at(m, axis, xfree, tol, NULL);
    b->free_nodes = nm_alloc((size_t)b->nfree, sizeof(int), "bar check nodes");
    count_nodes_at(m, axis, xfree, tol, b->free_nodes);
    b->W0 = b->e * m->v0[3 * b->free_nodes[0] + axis];
    /* the node plane nearest mid-length */
    xmid = 0.5 * (lo[axis] + hi[axis]);
    best = m->X[axis];
    for (i = 0; i < m->n; i++)
        if (fabs(m->X[3 * i + axis] - xmid) < fabs(best - xmid)) best = m->X[3 * i + axis];
    b->nmid = count_nodes_at(m, axis, best, tol, NULL);
    b->mid_nodes = nm_alloc((size_t)b->nmid, sizeof(int), "bar check nodes");
    count_nodes_at(m, axis, best, tol, b->mid_nodes);
    b->xi_mid = b->e * (best - b->x_fixed);
    b->nfixed = count_nodes_at(m, axis, b->x_fixed, tol, NULL);
    b->fixed_nodes = nm_alloc((size_t)b->nfixed, sizeof(int), "bar check nodes");
    count_nodes_at(m, axis, b->x_fixed, tol, b->fixed_nodes);
    if (csv_path) {
        b->csv = fopen(csv_path, "w");
        if (!b->csv) return nm_fail(csv_path, 0, "cannot write");
        fprintf(b->csv, "# wave bar: L = %.17g, c = %.17g, W0 = %.17g, mid xi = %.17g\n",
                b->L, b->c, b->W0, b->xi_mid);
        fprintf(b->csv, "time,u_free,u_free_exact,v_free,v_free_exact,u_mid,u_mid_exact,v_mid,v_mid_exact\n");
    }
    return NM_OK;
}

/* Mean of u^h and v^h along the axis (as xi components) over a node set. */
static void mean_fields(const nm_barcheck *b, const nm_solver *s, const int *nodes, int nn,
                        double *u, double *v)
{
    const nm_smooth *sm = s->sm;
    int j, k;
    double su = 0.0, sv = 0.0;
    for (j = 0; j < nn; j++) {
        int L = nodes[j];
        for (k = sm->nb.off[L]; k < sm->nb.off[L + 1]; k++) {
            int I = sm->nb.idx[k];
            su += sm->psi[k] * s->d[3 * I + b->axis];
            sv += sm->psi[k] * s->v[3 * I + b->axis];
        }
    }
    *u = b->e * su / nn;
    *v = b->e * sv / nn;
}

void nm_barcheck_sample(nm_barcheck *b, const nm_solver *s)
{
    double u[2], v[2], ue[2], ve[2], t = s->t - s->ctl->tims[0];
    int p;
    mean_fields(b, s, b->free_nodes, b->nfree, &u[0], &v[0]);
    mean_fields(b, s, b->mid_nodes, b->nmid, &u[1], &v[1]);
    ue[0] = nm_bar_exact_u(b->L, t, b->L, b->c, b->W0);
    ve[0] = nm_bar_exact_v(b->L, t, b->L, b->c, b->W0);
    ue[1] = nm_bar_exact_u(b->xi_mid, t, b->L, b->c, b->W0);
    ve[1] = nm_bar_exact_v(b->xi_mid, t, b->L, b->c, b->W0);
    for (p = 0; p < 2; p++) {
        b->su2[p] += ue[p] * ue[p];
        b->se_u2[p] += (u[p] - ue[p]) * (u[p] - ue[p]);
        b->sv2[p] += ve[p] * ve[p];
        b->se_v2[p] += (v[p] - ve[p]) * (v[p] - ve[p]);
    }
    b->nsample++;
    {   /* u^h at each fixed node, all three components */
        const nm_smooth *sm = s->sm;
        int j, k, d;
        for (j = 0; j < b->nfixed; j++) {
            int L = b->fixed_nodes[j];
            for (d = 0; d < 3; d++) {
                double uh = 0.0;
                for (k = sm->nb.off[L]; k < sm->nb.off[L + 1]; k++) uh += sm->psi[k] * s->d[3 * sm->nb.idx[k] + d];
                if (fabs(uh) > b->fixed_slip_max) b->fixed_slip_max = fabs(uh);
            }
        }
    }
    if (b->csv)
        fprintf(b->csv, "%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e\n", s->t,
                u[0], ue[0], v[0], ve[0], u[1], ue[1], v[1], ve[1]);
}

void nm_barcheck_errors(const nm_barcheck *b, double err_u[2], double err_v[2])
{
    int p;
    for (p = 0; p < 2; p++) {
        err_u[p] = b->su2[p] > 0.0 ? sqrt(b->se_u2[p] / b->su2[p]) : 0.0;
        err_v[p] = b->sv2[p] > 0.0 ? sqrt(b->se_v2[p] / b->sv2[p]) : 0.0;
    }
}

double nm_barcheck_fixed_slip(const nm_barcheck *b)
{
    return b->fixed_slip_max / fabs(b->W0 * b->L / b->c);
}

void nm_barcheck_free(nm_barcheck *b)
{
    nm_free(b->fixed_nodes);
    nm_free(b->free_nodes);
    nm_free(b->mid_nodes);
    if (b->csv) fclose(b->csv);
    memset(b, 0, sizeof *b);
}

void nm_barcheck_report(FILE *f, const nm_barcheck *b, double wall)
{
    double eu[2], ev[2];
    nm_barcheck_errors(b, eu, ev);
    fprintf(f, "wave bar vs exact d'Alembert solution (relative L2 over the history, %d samples):\n", b->nsample);
    fprintf(f, "  free end:  displacement %.4e  velocity %.4e\n", eu[0], ev[0]);
    fprintf(f, "  mid point: displacement %.4e  velocity %.4e\n", eu[1], ev[1]);
    fprintf(f, "  fixed end: largest |u^h| at a fixed node %.3e of the free-end amplitude (the condition is\n"
               "             imposed on the RK coefficients, which do not interpolate)\n", nm_barcheck_fixed_slip(b));
    fprintf(f, "  wall time %.3f s\n", wall);
}
