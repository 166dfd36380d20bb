/* integrate.c - explicit Newmark time integration (beta = 0, gamma = GAMMA; gamma = 1/2
 * is the central difference method the manual recommends, chapter 1), lumped mass
 * m_I = rho V_I, mass-proportional damping DAMP, essential and natural conditions, and
 * the energy ledger.
 *
 * One step from t_n to t_{n+1} = t_n + dt (manual Fig. 5, smain.f):
 *   predictor   d~ = d + dt v + dt^2/2 a,   v~ = v + (1 - gamma) dt a
 *   conditions  fixed dofs keep d; prescribed dofs d = u0 + ubar * DCURVE scale * n/N
 *               (equal increments of the total, manual ch. 2)
 *   force       f_int(d~) (force.c),  f_ext = FCURVE scale * f_node - m G_DIR (LGRAV)
 *   corrector   m a = f_ext - f_int - DAMP m (v~ + gamma dt a)   (damping taken at the
 *               corrected velocity, so it is unconditionally stable), v = v~ + gamma dt a
 * Energy (trapezoidal work sums, exact for the central difference up to O(dt^2)):
 *   W_int += (f_int^n + f_int^{n+1})/2 . (d^{n+1} - d^n), likewise W_ext; prescribed dofs
 *   add the work of the boundary that drives them; W_damp += DAMP m v . dd.
 * Semi-Lagrangian runs (LSEMI = 1, force_semilag.c) may re-estimate dt every step
 * (dt = safety * alpha * min_L h_L/c_L, never above TIMS(3)); each step then uses its own
 * dt in the same formulas, the last one is cut to end exactly at TIMS(2), and prescribed
 * displacements follow the time fraction (t - TIMS(1)) / (TIMS(2) - TIMS(1)).
 */
#include <math.h>
#include <string.h>
#include "error.h"
#include "kinematics.h"
#include "linalg.h"
#include "mem.h"
#include "parallel.h"
#include "semilag.h"
#include "solver.h"
#include "stability.h"
#include "timestep.h"
#include "timers.h"

static int scene_has_external_force(const nm_control *c, const nm_model *m)
{
    return m->nforced > 0 || c->lgrav;
}

static void external_force(nm_solver *s, double *fext)
{
    const nm_model *m = s->mdl;
    int i, d;
    for (i = 0; i < s->n; i++)
        for (d = 0; d < 3; d++) {
            double f = s->fscale * m->fnode[3 * i + d];
            if (s->ctl->lgrav) f -= m->mass[i] * s->ctl->gdir[d];   /* F = -m a (G_DIR) */
            fext[3 * i + d] = f;
        }
}

static void allocate_point_history(nm_solver *s)
{
    int L, total = 0, any = 0;
    for (L = 0; L < s->n; L++)
        if (s->mats[s->mdl->mat[L]].cls->nhist > 0) any = 1;
    if (!any) return;   /* an elastic scene carries no history */
    s->hist_off = nm_alloc((size_t)s->n + 1, sizeof(int), "history offsets");
    for (L = 0; L < s->n; L++) {
        s->hist_off[L] = total;
        total += s->mats[s->mdl->mat[L]].cls->nhist;
    }
    s->hist_off[s->n] = total;
    s->hist = nm_alloc((size_t)total, sizeof(double), "material history");
    for (L = 0; L < s->n; L++) {
        const nm_material *mat = &s->mats[s->mdl->mat[L]];
        if (mat->cls->init_history) mat->cls->init_history(mat, s->hist + s->hist_off[L]);
    }
}

static int internal_force(nm_solver *s)
{
    return s->sl ? nm_force_semilag(s, s->d, s->fint) : nm_force_lagrangian(s, s->d, s->fint);
}

static double kinetic_energy(const nm_solver *s)
{
    double ke = 0.0;
    int i;
    for (i = 0; i < s->n; i++) {
        const double *v = s->v + 3 * i;
        ke += 0.5 * s->mdl->mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    return ke;
}

static void energy_error(nm_energy *e)
{
    double scale = fabs(e->kinetic);
    if (fabs(e->internal) > scale) scale = fabs(e->internal);
    if (fabs(e->external) > scale) scale = fabs(e->external);
    if (fabs(e->kinetic0) > scale) scale = fabs(e->kinetic0);
    e->error = scale > 0.0 ? fabs(e->kinetic + e->internal + e->damping - e->kinetic0 - e->external) / scale
                           : 0.0;
}

/* Acceleration of the free dofs from the force balance (corrector). */
static void solve_acceleration(nm_solver *s, const double *vpred)
{
    int i, d;
    double gdt = s->ctl->gamma * s->dt;
    for (i = 0; i < s->n; i++) {
        double c = s->has_damping ? s->damp[i] : 0.0;
        double m = s->mdl->mass[i];
        for (d = 0; d < 3; d++) {
            int k = 3 * i + d;
            double f = (s->fext ? s->fext[k] : 0.0) - s->fint[k] - c * m * vpred[k];
            if (s->mdl->dof[k] != NM_DOF_FREE) continue;
            s->a[k] = f * s->minv[i] / (1.0 + c * gdt);
        }
    }
}

int nm_solver_init(nm_solver *s, const nm_control *c, const nm_model *m,
                   const nm_material *mats, const nm_smooth *sm, double dt, int bc_mode)
{
    return nm_solver_init_ex(s, c, m, mats, sm, dt, bc_mode, NULL);
}

int nm_solver_init_ex(nm_solver *s, const nm_control *c, const nm_model *m,
                      const nm_material *mats, const nm_smooth *sm, double dt, int bc_mode,
                      const struct nm_semilag_options *semilag_options)
{
    int i, k;
    size_t n3;
    memset(s, 0, sizeof *s);
    s->ctl = c;
    s->mdl = m;
    s->mats = mats;
    s->sm = sm;
    s->n = m->n;
    s->bc_mode = bc_mode;
    s->dt = dt;
    s->t = c->tims[0];
    s->nstep = (int)floor((c->tims[1] - c->tims[0]) / dt + 0.5);
    if (s->nstep < 1) s->nstep = 1;
    s->fscale = c->fcurve[1] - c->fcurve[0];
    s->dscale = c->dcurve[1] - c->dcurve[0];
    n3 = 3 * (size_t)s->n;

    s->d = nm_alloc(n3, sizeof(double), "displacement coefficients");
    s->v = nm_alloc(n3, sizeof(double), "velocity coefficients");
    s->a = nm_alloc(n3, sizeof(double), "acceleration coefficients");
    s->fint = nm_alloc(n3, sizeof(double), "internal force");
    s->fint_old = nm_alloc(n3, sizeof(double), "previous internal force");
    if (scene_has_external_force(c, m)) {
        s->fext = nm_alloc(n3, sizeof(double), "external force");
        s->fext_old = nm_alloc(n3, sizeof(double), "previous external force");
    }
    s->minv = nm_alloc((size_t)s->n, sizeof(double), "inverse mass");
    for (i = 0; i < s->n; i++) {
        if (!(m->mass[i] > 0.0))
            return nm_fail(NULL, 0, "node %d has mass %g (volume %g): every node needs a positive mass",
                           i + 1, m->mass[i], m->vol[i]);
        s->minv[i] = 1.0 / m->mass[i];
        if (mats[m->mat[i]].damp > 0.0) s->has_damping = 1;
    }
    if (s->has_damping) {
        s->damp = nm_alloc((size_t)s->n, sizeof(double), "damping coefficients");
        for (i = 0; i < s->n; i++) s->damp[i] = mats[m->mat[i]].damp;
    }
    if (c->lsemi == 1) {
        /* no total F in the semi-Lagrangian path: its own state instead */
        if (nm_semilag_create(c, m, mats, semilag_options, &s->sl) != NM_OK)
            return NM_ERR;
        s->variable_dt = s->sl->adaptive;
    } else {
        const nm_semilag_options *o = semilag_options;
        if (o && o->dt_crit0 > 0.0 && o->dt_safety > 0.0) {
            s->lag_dt_crit0 = o->dt_crit0;
            s->lag_safety = o->dt_safety;
        }
        s->F = nm_alloc(9 * (size_t)s->n, sizeof(double), "deformation gradients");
        s->P = nm_alloc(9 * (size_t)s->n, sizeof(double), "Piola stresses");
        for (i = 0; i < s->n; i++) s->F[9 * i] = s->F[9 * i + 4] = s->F[9 * i + 8] = 1.0;
    }
    s->variable_from = -1;
    s->dt_min = HUGE_VAL;
    s->dt_max = 0.0;
    s->sig = nm_alloc(6 * (size_t)s->n, sizeof(double), "stresses");
    s->eps = nm_alloc(6 * (size_t)s->n, sizeof(double), "strains");
    allocate_point_history(s);
    s->work = nm_alloc(3 * n3, sizeof(double), "step scratch");
    s->u_node = nm_alloc(n3, sizeof(double), "nodal displacements");
    s->v_node = nm_alloc(n3, sizeof(double), "nodal velocities");

    /* initial conditions (input_initial.dat); fixed dofs start at rest */
    for (k = 0; k < (int)n3; k++) {
        s->d[k] = m->u0[k];
        s->v[k] = m->dof[k] == NM_DOF_FREE ? m->v0[k] : 0.0;
    }
    if (internal_force(s) != NM_OK) return NM_ERR;
    if (s->fext) external_force(s, s->fext);
    solve_acceleration(s, s->v);
    s->en.kinetic0 = s->en.kinetic = kinetic_energy(s);
    return NM_OK;
}

/* Predictor and essential conditions; returns the predicted velocity in vpred.
 * tnew: the time at the end of the step (used for the prescribed fraction with a
 * variable step). */
static void predict(nm_solver *s, double *vpred, double tnew)
{
    const nm_model *m = s->mdl;
    double dt = s->dt, omg = 1.0 - s->ctl->gamma;
    double frac = s->variable_dt ? (tnew - s->ctl->tims[0]) / (s->ctl->tims[1] - s->ctl->tims[0])
                                 : (double)(s->step + 1) / (double)s->nstep;
    int k, n3 = 3 * s->n;
    for (k = 0; k < n3; k++) {
        switch (m->dof[k]) {
        case NM_DOF_FREE:
            s->d[k] += dt * s->v[k] + 0.5 * dt * dt * s->a[k];
            vpred[k] = s->v[k] + omg * dt * s->a[k];
            break;
        case NM_DOF_FIXED:
            vpred[k] = 0.0;
            break;
        default: { /* prescribed total displacement in equal increments */
            double dnew = m->u0[k] + m->ubar[k] * s->dscale * frac;
            vpred[k] = (dnew - s->d[k]) / dt;
            s->d[k] = dnew;
            break;
        }
        }
    }
}

/* Work of one step (trapezoidal), reaction work on prescribed dofs included. */
static void account_work(nm_solver *s, const double *dold, const double *vold)
{
    const nm_model *m = s->mdl;
    int i, d;
    for (i = 0; i < s->n; i++) {
        double c = s->has_damping ? s->damp[i] : 0.0;
        for (d = 0; d < 3; d++) {
            int k = 3 * i + d;
            double dd = s->d[k] - dold[k];
            double fi = 0.5 * (s->fint[k] + s->fint_old[k]);
            double fe = s->fext ? 0.5 * (s->fext[k] + s->fext_old[k]) : 0.0;
            if (dd == 0.0) continue;
            s->en.internal += fi * dd;
            if (s->sl && s->sl->st.fstab)
                s->en.stabilization += 0.5 * (s->sl->st.fstab[k] + s->sl->st.fstab_old[k]) * dd;
            if (s->sl && s->sl->st.fhg)
                s->en.hourglass += 0.5 * (s->sl->st.fhg[k] + s->sl->st.fhg_old[k]) * dd;
            if (s->sl && s->sl->pen)   /* contact_penalty.h */
                s->en.contact += 0.5 * (nm_penalty_fnow(s->sl->pen)[k] + nm_penalty_fold(s->sl->pen)[k]) * dd;
            s->en.damping += c * m->mass[i] * 0.5 * (s->v[k] + vold[k]) * dd;
            if (m->dof[k] == NM_DOF_PRESCRIBED) {
                /* The boundary imposes this motion: it supplies the force f_int + c m v - f_ext
                 * that holds the dof on its path, plus the kinetic energy the imposed velocity
                 * change gives the dof's mass (exactly 1/2 m (v^2 - v_old^2): the velocity
                 * jumps, so a trapezoidal m a . dd would not balance).  With f_ext's own work
                 * the total input is (f_int + c m v) . dd + d(1/2 m v^2). */
                double vavg = 0.5 * (s->v[k] + vold[k]);
                s->en.external += (fi + c * m->mass[i] * vavg) * dd
                                + 0.5 * m->mass[i] * (s->v[k] * s->v[k] - vold[k] * vold[k]);
            } else {
                s->en.external += fe * dd;
            }
        }
    }
}

/* Lagrangian stable-step bound of the current configuration.  The smoothed gradients
 * there are b0 F^-1 and the volumes J V0, so the stiffness of the nodal-integration
 * operator grows at most like J / sigma_min(F)^2 and omega_max like sqrt(J)/sigma_min(F):
 *     dt <= safety * (2/omega_max at t = 0) * min_L sigma_min(F_L) / sqrt(J_L).
 * (The material tangent only softens under plastic flow, so the elastic bound holds.)
 * It is evaluated every 10 steps with a 5 % margin for the deformation in between. */
static void update_lagrangian_bound(nm_solver *s)
{
    double worst = HUGE_VAL;
    int L;
    for (L = 0; L < s->n; L++) {
        const double *F = s->F + 9 * L;
        double J = nm_det3(F), r;
        if (!nm_force_owns_point(s, L)) continue;   /* F is current on its rank only */
        if (!(J > 0.0)) continue;   /* force.c stops the run on det F <= 0 */
        r = nm_smallest_singular_value(F) / sqrt(J);
        if (r < worst) worst = r;
    }
    worst = nm_par_min(worst);   /* MPI: each rank's own points, then the ranks (exact) */
    s->lag_dt_bound = nm_dt_lagrangian(s->lag_safety, s->lag_dt_crit0, worst);   /* timestep.h */
    if (!s->variable_dt && s->lag_dt_bound < s->dt) {
        s->variable_dt = 1;
        s->variable_from = s->step;
        nm_warn(NULL, 0, "time step: at step %d (t = %.6g) the deformation lowers the stable step below %.6g; "
                         "the step now follows it (%.6g)", s->step, s->t, s->dt, s->lag_dt_bound);
    }
}

/* The step of a variable-dt run: the semi-Lagrangian estimate or the Lagrangian bound,
 * never above TIMS(3), cut to end at TIMS(2); returns the time at the end of the step. */
static double choose_variable_step(nm_solver *s)
{
    int last;
    s->dt = nm_dt_variable(s->sl ? nm_semilag_stable_dt(s->sl) : s->lag_dt_bound, s->dt, s->ctl->tims[2], s->t,
                           s->ctl->tims[1], &last);   /* the policy: timestep.h */
    return last ? s->ctl->tims[1] : s->t + s->dt;
}

int nm_solver_done(const nm_solver *s)
{
    if (s->variable_dt) return !(s->t < s->ctl->tims[1]);
    return s->step >= s->nstep;
}

int nm_solver_step(nm_solver *s)
{
    size_t n3 = 3 * (size_t)s->n;
    double *dold, *vold, *vpred, tnew, gdt;
    int k, rc = NM_OK;

    nm_timer_start(NM_T_UPDATE);
    if (!s->sl && s->lag_dt_crit0 > 0.0 && s->step % 10 == 0) update_lagrangian_bound(s);
    if (s->variable_dt) {
        tnew = choose_variable_step(s);
        if (s->sl && s->dt < s->sl->stats.dt_min) s->sl->stats.dt_min = s->dt;
        if (s->sl && s->dt > s->sl->stats.dt_max) s->sl->stats.dt_max = s->dt;
    } else {
        tnew = s->ctl->tims[0] + (double)(s->step + 1) * s->dt;
    }
    gdt = s->ctl->gamma * s->dt;
    if (s->dt < s->dt_min) s->dt_min = s->dt;
    if (s->dt > s->dt_max) s->dt_max = s->dt;
    dold = s->work;          /* previous displacement, previous and predicted velocity */
    vold = dold + n3;
    vpred = vold + n3;
    memcpy(dold, s->d, n3 * sizeof(double));
    memcpy(vold, s->v, n3 * sizeof(double));
    memcpy(s->fint_old, s->fint, n3 * sizeof(double));
    if (s->fext) memcpy(s->fext_old, s->fext, n3 * sizeof(double));
    predict(s, vpred, tnew);
    s->t = tnew;
    nm_timer_stop(NM_T_UPDATE);

    s->step++;
    if (s->variable_dt) {
        double left = s->ctl->tims[1] - s->t;
        s->nstep = s->step + (left > 0.0 ? (int)ceil(left / s->dt) : 0);
    }
    if (internal_force(s) != NM_OK) { rc = NM_ERR; goto done; }

    nm_timer_start(NM_T_UPDATE);
    if (s->fext) external_force(s, s->fext);
    solve_acceleration(s, vpred);
    for (k = 0; k < (int)n3; k++) {
        if (s->mdl->dof[k] == NM_DOF_FREE) {
            s->v[k] = vpred[k] + gdt * s->a[k];
            if (!isfinite(s->v[k])) {
                nm_timer_stop(NM_T_UPDATE);
                rc = nm_fail(NULL, 0, "non-finite velocity at node %d, direction %c (step %d, t = %.6g)",
                             k / 3 + 1, "xyz"[k % 3], s->step, s->t);
                goto done;
            }
        } else {
            s->v[k] = vpred[k];
            s->a[k] = (s->v[k] - vold[k]) / s->dt;
        }
    }
    account_work(s, dold, vold);
    s->en.kinetic = kinetic_energy(s);
    energy_error(&s->en);
    nm_timer_stop(NM_T_UPDATE);
    if (!s->sl) rc = nm_stability_check(s);   /* loss of stability under pressure (stability.h) */
done:
    return rc;
}

void nm_solver_nodal_fields(nm_solver *s)
{
    const nm_smooth *sm = s->sm;
    int L, k, d;
    if (s->sl) {
        /* semi-Lagrangian: the coefficients are the particles' own displacement and
         * velocity (x = X + d) */
        memcpy(s->u_node, s->d, 3 * (size_t)s->n * sizeof(double));
        memcpy(s->v_node, s->v, 3 * (size_t)s->n * sizeof(double));
        return;
    }
    for (L = 0; L < s->n; L++) {
        double u[3] = {0, 0, 0}, v[3] = {0, 0, 0};
        for (k = sm->nb.off[L]; k < sm->nb.off[L + 1]; k++) {
            int I = sm->nb.idx[k];
            double p = sm->psi[k];
            for (d = 0; d < 3; d++) {
                u[d] += p * s->d[3 * I + d];
                v[d] += p * s->v[3 * I + d];
            }
        }
        for (d = 0; d < 3; d++) {
            s->u_node[3 * L + d] = u[d];
            s->v_node[3 * L + d] = v[d];
        }
    }
}

void nm_solver_free(nm_solver *s)
{
    nm_free(s->d);
    nm_free(s->v);
    nm_free(s->a);
    nm_free(s->fint);
    nm_free(s->fint_old);
    nm_free(s->fext);
    nm_free(s->fext_old);
    nm_free(s->minv);
    nm_free(s->damp);
    nm_free(s->F);
    nm_free(s->P);
    nm_free(s->sig);
    nm_free(s->eps);
    nm_free(s->hist);
    nm_free(s->hist_off);
    nm_free(s->u_node);
    nm_free(s->v_node);
    nm_free(s->work);
    nm_semilag_destroy(s->sl);
    nm_force_dist_free(s);
    memset(s, 0, sizeof *s);
}
