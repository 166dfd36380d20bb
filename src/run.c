/* run.c - see run.h. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "error.h"
#include "mem.h"
#include "output.h"
#include "parallel.h"
#include "platform.h"
#include "report_ranks.h"
#include "run.h"
#include "semilag.h"
#include "timers.h"

typedef struct {
    nm_vtk_series vtk;
    FILE *history;      /* = history_file.fp: history.csv.tmp until the run ends */
    nm_outfile history_file;
    double *x;          /* [3n] current coordinates X + u^h */
    double *eps_p, *dmg_s, *dmg_t;   /* [n] history fields for output, NULL if none */
    int *body_id, *mat_id;
} nm_outstate;

/* history.csv: one row per step; the "hourglass" column only in runs with the
 * particle-mode control (hourglass.h), so that the other runs keep their bytes. */
static int with_hourglass(const nm_solver *s)
{
    return s->sl && s->sl->hg_coef > 0.0;
}

static int open_history(nm_outstate *o, const char *dir, const nm_solver *s)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/history.csv", dir);
    if (nm_out_open(&o->history_file, path) != NM_OK) return NM_ERR;
    o->history = o->history_file.fp;
    fprintf(o->history, "step,time,dt,kinetic,internal,external,damping,energy_error,stabilization%s\n",
            with_hourglass(s) ? ",hourglass" : "");
    return NM_OK;
}

static void write_history_row(FILE *f, const nm_solver *s)
{
    fprintf(f, "%d,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e,%.3e,%.9e", s->step, s->t, s->dt,
            s->en.kinetic, s->en.internal, s->en.external, s->en.damping, s->en.error, s->en.stabilization);
    if (with_hourglass(s)) fprintf(f, ",%.9e", s->en.hourglass);
    fputc('\n', f);
}

/* Copy one history variable of every point into out (0 where a model lacks it). */
static void gather_history_field(const nm_solver *s, int which, double *out)
{
    int L;
    for (L = 0; L < s->n; L++) {
        const nm_material_class *cls = s->mats[s->mdl->mat[L]].cls;
        int idx = which == 0 ? cls->hist_eps_p : which == 1 ? cls->hist_damage_shear : cls->hist_damage_tension;
        out[L] = (idx >= 0 && s->hist) ? s->hist[s->hist_off[L] + idx] : 0.0;
    }
}

static int write_outputs(nm_case *cs, nm_solver *s, nm_outstate *o, const nm_run_options *opt)
{
    const nm_control *c = &cs->ctl;
    nm_fields f;
    int i, rc = NM_OK;
    nm_force_share_points(s);   /* MPI: rank 0 writes, and needs every point's state */
    if (nm_par_rank() != 0) return nm_par_agree(NM_OK);
    nm_timer_start(NM_T_OUTPUT);
    nm_solver_nodal_fields(s);
    for (i = 0; i < 3 * s->n; i++) o->x[i] = cs->mdl.X[i] + s->u_node[i];
    memset(&f, 0, sizeof f);
    f.n = s->n;
    f.step = s->step;
    f.time = s->t;
    f.x = o->x;
    f.u = s->u_node;
    f.v = s->v_node;
    f.sig = s->sig;
    f.eps = s->eps;
    if (o->eps_p) {
        gather_history_field(s, 0, o->eps_p);
        gather_history_field(s, 1, o->dmg_s);
        gather_history_field(s, 2, o->dmg_t);
        f.eps_p = o->eps_p;
        f.dmg_s = o->dmg_s;
        f.dmg_t = o->dmg_t;
    }
    f.body = o->body_id;
    f.mat = o->mat_id;
    f.idid = 3;
    if (c->idisp && rc == NM_OK) rc = nm_write_disp(opt->outdir, &f, c->lbinary);
    if (c->isigep && rc == NM_OK) rc = nm_write_sigep(opt->outdir, &f, c->lbinary);
    if (opt->vtk && rc == NM_OK) rc = nm_vtk_write_step(&o->vtk, &f);
    write_history_row(o->history, s);
    nm_timer_stop(NM_T_OUTPUT);
    return nm_par_agree(rc);
}

static int write_start_files(nm_case *cs, const nm_run_options *opt)
{
    const nm_control *c = &cs->ctl;
    const nm_model *m = &cs->mdl;
    int rc = NM_OK;
    nm_timer_start(NM_T_OUTPUT);
    if (c->imass) rc = nm_write_nodal_mass(opt->outdir, m->n, m->mass);
    if (c->isupp && rc == NM_OK) {
        /* SupportSize.OUT: the scaled sizes (dila times the body factor), manual ch. 2 */
        double *sz = nm_alloc(3 * (size_t)m->n, sizeof(double), "support sizes");
        int i, d;
        for (i = 0; i < m->n; i++)
            for (d = 0; d < 3; d++)
                sz[3 * i + d] = m->dila[3 * i + d] * c->body[m->body[i]].scale;
        rc = nm_write_support_size(opt->outdir, m->n, sz);
        nm_free(sz);
    }
    if (c->iecho && rc == NM_OK) rc = nm_write_model_echo(opt->outdir, c, m);
    nm_timer_stop(NM_T_OUTPUT);
    return rc;
}

static void init_outstate(nm_outstate *o, const nm_case *cs, const nm_solver *s, const nm_run_options *opt)
{
    int i, n = cs->mdl.n;
    memset(o, 0, sizeof *o);
    nm_vtk_series_init(&o->vtk, opt->outdir, "nmap");
    o->x = nm_alloc(3 * (size_t)n, sizeof(double), "output coordinates");
    if (s->hist) {
        o->eps_p = nm_alloc(3 * (size_t)n, sizeof(double), "output history fields");
        o->dmg_s = o->eps_p + n;
        o->dmg_t = o->dmg_s + n;
    }
    o->body_id = nm_alloc(2 * (size_t)n, sizeof(int), "output ids");
    o->mat_id = o->body_id + n;
    for (i = 0; i < n; i++) {
        o->body_id[i] = cs->ctl.body[cs->mdl.body[i]].id;
        o->mat_id[i] = cs->ctl.mat[cs->mdl.mat[i]].id;
    }
}

/* history.csv: every write and the close checked, renamed into place (complete or absent). */
static int close_history(nm_outstate *o)
{
    int rc = NM_OK;
    if (o->history) rc = nm_out_commit(&o->history_file);
    o->history = NULL;
    return rc;
}

static void free_outstate(nm_outstate *o)
{
    nm_vtk_series_free(&o->vtk);
    if (o->history) nm_out_abort(&o->history_file);
    nm_free(o->x);
    nm_free(o->eps_p);
    nm_free(o->body_id);
}

static void print_progress(const nm_solver *s, double elapsed)
{
    double left = s->step > 0 ? elapsed * (double)(s->nstep - s->step) / (double)s->step : 0.0;
    fprintf(stderr, "\rstep %d/%d  t = %.4e  dt = %.3e  KE = %.4e  IE = %.4e  energy error = %.2e  ETA %.0f s   ",
            s->step, s->nstep, s->t, s->dt, s->en.kinetic, s->en.internal, s->en.error, left);
    fflush(stderr);
}

/* Contact statistics of the step just taken, summed over the run. */
static void accumulate_contact(const nm_contact *ct, nm_run_report *rep)
{
    nm_contact_stats st;
    nm_contact_get_stats(ct, &st);
    rep->contact = 1;
    rep->contact_points += (double)st.points;
    rep->contact_slips += (double)st.slip;
    if (st.ratio_max > rep->contact_ratio_max) rep->contact_ratio_max = st.ratio_max;
}

int nm_run_fastest_node(const nm_solver *s, double *speed)
{
    int i, best = 0;
    double b = -1.0;
    for (i = 0; i < s->n; i++) {
        const double *v = s->v + 3 * i;
        double q = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        if (q > b || q != q) {
            b = q;
            best = i;
            if (q != q) break;   /* a non-finite velocity is the one to name */
        }
    }
    *speed = sqrt(b);
    return best;
}

int nm_run(nm_case *cs, const nm_run_options *opt, nm_run_report *rep)
{
    nm_solver s;
    nm_outstate o;
    nm_semilag_options slo;
    double t0, last_progress;
    int rc;
    memset(rep, 0, sizeof *rep);
    if (nm_make_dir(opt->outdir) != NM_OK) return NM_ERR;
    memset(&slo, 0, sizeof slo);
    slo.integration = opt->integration;
    slo.stabilize = opt->stabilize;
    slo.tangent = opt->tangent;
    slo.vci = opt->vci;
    slo.stab_coef = opt->stab_coef;
    slo.hourglass = opt->hourglass;
    slo.dt_safety = nm_dt_safety(opt->dt_safety, cs->ctl.lsemi);
    slo.dt_crit0 = cs->dt.dt_crit;
    if (nm_solver_init_ex(&s, &cs->ctl, &cs->mdl, cs->mats, &cs->sm, opt->dt, opt->bc_mode, &slo) != NM_OK)
        return NM_ERR;
    if (s.sl && cs->have_smooth && !opt->bar) {
        /* the semi-Lagrangian path builds its rows every step; the case's operator of the
         * initial configuration served the first stable-step estimate only (case.c).  The
         * wave-bar check keeps it: it samples u^h with the initial functions. */
        nm_smooth_free(&cs->sm);
        cs->have_smooth = 0;
        s.sm = NULL;
    }
    init_outstate(&o, cs, &s, opt);
    rc = nm_par_rank() == 0 ? open_history(&o, opt->outdir, &s) : NM_OK;   /* MPI: rank 0 writes */
    if (rc == NM_OK && nm_par_rank() == 0) rc = write_start_files(cs, opt);
    rc = nm_par_agree(rc);
    if (rc == NM_OK) rc = write_outputs(cs, &s, &o, opt);
    if (rc == NM_OK) rep->outputs++;
    if (opt->bar) nm_barcheck_sample(opt->bar, &s);
    t0 = last_progress = nm_wall_seconds();
    while (rc == NM_OK && !nm_solver_done(&s) && !(opt->max_steps > 0 && s.step >= opt->max_steps)) {
        double now;
        int last;
        if (nm_solver_step(&s) != NM_OK) { rc = NM_ERR; break; }
        if (opt->bar) nm_barcheck_sample(opt->bar, &s);
        if (s.sl && s.sl->ct) accumulate_contact(s.sl->ct, rep);
        if (s.en.error > rep->max_energy_error && s.step > 10) rep->max_energy_error = s.en.error;
        if (s.step > 10 && s.en.error > opt->blowup_error) {
            double vmax;
            int node = nm_run_fastest_node(&s, &vmax);
            rc = nm_fail(NULL, 0, "energy blow-up at step %d (t = %.6g): energy-balance error %.3g exceeds %.3g "
                                  "(KE %.6g, internal work %.6g, external work %.6g); fastest node %d, |v| = %.6g",
                         s.step, s.t, s.en.error, opt->blowup_error, s.en.kinetic, s.en.internal, s.en.external,
                         node + 1, vmax);
            break;
        }
        last = nm_solver_done(&s) || (opt->max_steps > 0 && s.step >= opt->max_steps);
        if (s.step % cs->ctl.ioutfreq == 0 || last) {
            rc = write_outputs(cs, &s, &o, opt);
            rep->outputs++;
        }
        now = nm_wall_seconds();
        if (opt->progress && now - last_progress >= 1.0) {
            print_progress(&s, now - t0);
            last_progress = now;
        }
    }
    if (opt->progress) {
        print_progress(&s, nm_wall_seconds() - t0);
        fputc('\n', stderr);
    }
    if (rc != NM_OK && s.step > 0) {
        /* leave the last state for inspection: restart files come with the restart
         * issue; until then the failure state is written as an ordinary output step */
        const char *msg = nm_errmsg();
        char saved[2048];
        snprintf(saved, sizeof saved, "%s", msg);
        nm_clear_error();
        if (write_outputs(cs, &s, &o, opt) == NM_OK)
            nm_fail(NULL, 0, "%s\n  the state at step %d was written to %s", saved, s.step, opt->outdir);
        else
            nm_fail(NULL, 0, "%s", saved);
    }
    rep->steps = s.step;
    rep->wall = nm_wall_seconds() - t0;
    rep->final_time = s.t;
    rep->energy = s.en;
    rep->variable_from = s.variable_from;
    if (!s.sl) {
        rep->dt_min = s.dt_min < 1e300 ? s.dt_min : s.dt;
        rep->dt_max = s.dt_max > 0.0 ? s.dt_max : s.dt;
    } else {
        rep->restimates = s.sl->st.restimates;
    }
    if (s.sl) {
        rep->semilag = 1;
        rep->searches = s.sl->st.cand.searches;
        rep->early_searches = s.sl->stats.early;
        rep->dt_min = s.sl->stats.dt_min < 1e300 ? s.sl->stats.dt_min : s.dt;
        rep->dt_max = s.sl->stats.dt_max > 0.0 ? s.sl->stats.dt_max : s.dt;
        rep->integration = s.sl->integ;
        rep->stabilize = s.sl->stab ? s.sl->stab : NM_STAB_NONE;
        rep->tangent = s.sl->tangent;
        rep->hourglass = s.sl->hg_coef;
        if (s.sl->stats.points > 0.0) {
            double built = s.sl->stats.points - s.sl->stats.skipped;
            rep->mean_row = built > 0.0 ? s.sl->stats.rows / built : 0.0;
            rep->skipped_fraction = s.sl->stats.skipped / s.sl->stats.points;
            rep->mean_candidates = s.sl->stats.cands / s.sl->stats.points;
        }
    }
    if (s.step > 0) {   /* particle order at the end (order.h), on the nodal positions */
        int i;
        nm_solver_nodal_fields(&s);
        for (i = 0; i < 3 * s.n; i++) o.x[i] = cs->mdl.X[i] + s.u_node[i];
        if (nm_order_measure(&cs->mdl, o.x, &rep->order) == NM_OK) rep->have_order = 1;
        else if (rc == NM_OK) rc = NM_ERR;
    }
    if (close_history(&o) != NM_OK) rc = NM_ERR;   /* also after a failed run: the rows so far */
    free_outstate(&o);
    nm_ranks_note(&s);   /* MPI: this rank's share for the summary */
    nm_solver_free(&s);
    return rc;
}
