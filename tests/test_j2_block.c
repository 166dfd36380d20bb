/* test_j2_block.c - J2 plasticity (material type 3) through the whole pipeline, the
 * Lagrangian SCNI path (LSEMI = 0) against the semi-Lagrangian SNNI path (LSEMI = 1) and
 * against the closed-form uniaxial answer.
 *
 * A 4 x 4 x 7 lattice (spacing 0.1, block 0.3 x 0.3 x 0.6) stands on a frictionless base
 * (z = 0 fixed in z only) and its top (z = 0.6) is pushed down 3 % in equal increments
 * over T = 4 (about 150 wave transits: nearly quasi-static; a light mass damping, DAMP 10,
 * removes the ringing of the start).  E = 1e6, nu = 0.3, yield 1e3, bilinear isotropic
 * hardening H = 1e5 (CE1 = 1, BETA = 1), rho = 1000.  The lateral faces are free, so the
 * exact state is homogeneous uniaxial stress.  With the log strain e = ln(0.97) (the
 * Hughes-Winget update integrates the rate of deformation; the stress is Cauchy):
 *     |sigma_zz| = Y + Et (|e| - Y/E),  Et = E H / (E + H),   ep = |e| - |sigma_zz| / E.
 * Both paths reproduce linear fields (SCNI and SNNI patch tests), so both must land on
 * this state; the tolerances below are a little above the measured errors (printed:
 * mean sigma_zz 5.6e-4 and 7.8e-4, mean ep 2.9e-4 and 9.1e-5 relative).  The case is
 * built by nm_verify_build_block (src/verify_cases.c), the one nmap verify runs. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "error.h"
#include "harness.h"
#include "semilag.h"
#include "solver.h"
#include "support.h"
#include "verify.h"

#define BLOCK_N 112   /* 4 x 4 x 7 */

typedef struct {
    double szz, sxx, ep;      /* means over the points at the end */
    double szz_spread;        /* (max - min) / |mean| of sigma_zz */
    int steps;
} block_result;

static int compress_block(int lsemi, block_result *r)
{
    char dir[1400];
    nm_verify_ctx ctx;
    nm_case cs;
    nm_solver s;
    nm_semilag_options so;
    double smin = 1e300, smax = -1e300, dt;
    int i, k;
    memset(r, 0, sizeof *r);
    memset(&ctx, 0, sizeof ctx);   /* the case of nmap verify's j2_block_* rows */
    snprintf(ctx.dir, sizeof ctx.dir, "%s", nm_test_tmpdir);
    snprintf(ctx.nmap, sizeof ctx.nmap, "%s", nm_test_nmap);
    if (nm_verify_build_block(&ctx, lsemi ? "j2block1" : "j2block0", lsemi, 0.0, dir, sizeof dir) != NM_OK ||
        nm_test_load_case(dir, &cs) != NM_OK) {
        CHECK(0, "case: %s", nm_errmsg());
        return -1;
    }
    CHECK(cs.mdl.n == BLOCK_N, "nodes %d", cs.mdl.n);
    memset(&so, 0, sizeof so);
    so.dt_safety = lsemi ? 0.5 : 0.9;
    so.dt_crit0 = cs.dt.dt_crit;
    dt = cs.ctl.tims[2] < 0.9 * cs.dt.dt_crit ? cs.ctl.tims[2] : 0.9 * cs.dt.dt_crit;
    if (nm_solver_init_ex(&s, &cs.ctl, &cs.mdl, cs.mats, &cs.sm, dt, NM_BC_COEFFICIENT, &so) != NM_OK) {
        CHECK(0, "init: %s", nm_errmsg());
        nm_case_free(&cs);
        return -1;
    }
    for (k = 0; !nm_solver_done(&s) && k < 200000; k++)
        if (nm_solver_step(&s) != NM_OK) {
            CHECK(0, "LSEMI %d, step %d: %s", lsemi, k, nm_errmsg());
            break;
        }
    r->steps = k;
    for (i = 0; i < s.n; i++) {
        const double *sg = s.sig + 6 * i;
        r->szz += sg[2] / s.n;
        r->sxx += 0.5 * (sg[0] + sg[1]) / s.n;
        r->ep += s.hist[s.hist_off[i]] / s.n;
        if (sg[2] < smin) smin = sg[2];
        if (sg[2] > smax) smax = sg[2];
    }
    r->szz_spread = (smax - smin) / fabs(r->szz);
    nm_solver_free(&s);
    nm_case_free(&cs);
    return 0;
}

NM_TEST(j2_block_uniaxial_lagrangian_and_semilagrangian_agree_with_closed_form)
{
    const double E = 1.0e6, H = 1.0e5, Y = 1.0e3;
    double e = fabs(log(0.97)), Et = E * H / (E + H);
    double s_exact = Y + Et * (e - Y / E), ep_exact = e - s_exact / E;
    block_result lag, sl;
    if (compress_block(0, &lag) != 0 || compress_block(1, &sl) != 0) return;
    printf("  J2 block, 3 %% uniaxial compression: closed form sigma_zz %.2f, ep %.5f\n", -s_exact, ep_exact);
    printf("    Lagrangian SCNI    (%5d steps): sigma_zz %.2f (error %.2e), ep %.5f (error %.2e), "
           "lateral %.2f, spread %.2e\n", lag.steps, lag.szz, fabs(-lag.szz / s_exact - 1.0), lag.ep,
           fabs(lag.ep / ep_exact - 1.0), lag.sxx, lag.szz_spread);
    printf("    semi-Lagrangian SNNI (%5d steps): sigma_zz %.2f (error %.2e), ep %.5f (error %.2e), "
           "lateral %.2f, spread %.2e\n", sl.steps, sl.szz, fabs(-sl.szz / s_exact - 1.0), sl.ep,
           fabs(sl.ep / ep_exact - 1.0), sl.sxx, sl.szz_spread);
    CHECK(fabs(-lag.szz / s_exact - 1.0) < 5e-3, "Lagrangian sigma_zz %.3f vs %.3f", lag.szz, -s_exact);
    CHECK(fabs(-sl.szz / s_exact - 1.0) < 5e-3, "semi-Lagrangian sigma_zz %.3f vs %.3f", sl.szz, -s_exact);
    CHECK(fabs(lag.ep / ep_exact - 1.0) < 1e-2, "Lagrangian ep %.6f vs %.6f", lag.ep, ep_exact);
    CHECK(fabs(sl.ep / ep_exact - 1.0) < 1e-2, "semi-Lagrangian ep %.6f vs %.6f", sl.ep, ep_exact);
    CHECK(fabs(lag.sxx) < 1e-2 * s_exact && fabs(sl.sxx) < 1e-2 * s_exact, "lateral stress %.3f / %.3f",
          lag.sxx, sl.sxx);
    /* point-to-point spread of sigma_zz (measured 2.2e-2 and 9.4e-2: the unstabilized
     * nodal integration of the semi-Lagrangian path carries more odd-even noise) */
    CHECK(lag.szz_spread < 3e-2 && sl.szz_spread < 0.12, "sigma_zz not homogeneous: spread %.3g / %.3g",
          lag.szz_spread, sl.szz_spread);
}
