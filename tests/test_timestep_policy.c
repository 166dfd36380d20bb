/* test_timestep_policy.c - the stable-step policy of timestep.h (nm_dt_*): defaults,
 * the fixed step dividing the span, the calibration, the Lagrangian bound and the
 * variable step's cap and cut at the end time. */
#include <math.h>
#include <string.h>
#include "harness.h"
#include "timestep.h"

NM_TEST(timestep_policy_safety_and_fixed_step)
{
    int nstep, reduced;
    double dt;
    CHECK(nm_dt_default_safety(1, 0) == 0.5 && nm_dt_default_safety(1, 1) == 0.75 && nm_dt_default_safety(0, 0) == 0.9,
          "default safeties");
    CHECK(nm_dt_safety(0.0, 1, 0) == 0.5 && nm_dt_safety(0.0, 1, 1) == 0.75 && nm_dt_safety(0.7, 1, 1) == 0.7,
          "requested safety overrides");
    {   /* the full safety: one moving body (the other fixed in every dof), NSNI, no filter */
        int body[4] = {0, 0, 1, 1}, dof[12];
        nm_model m;
        int k;
        memset(&m, 0, sizeof m);
        m.n = 4;
        m.body = body;
        m.dof = dof;
        for (k = 0; k < 12; k++) dof[k] = k < 6 ? NM_DOF_FREE : NM_DOF_FIXED;
        dof[7] = NM_DOF_FIXED;
        CHECK(nm_dt_full_safety(&m, 0, 0) == 1, "a moving body on a fixed one");
        CHECK(nm_dt_full_safety(&m, 1, 0) == 0 && nm_dt_full_safety(&m, 0, 1) == 0, "snni7, the filter: 0.5");
        dof[10] = NM_DOF_FREE;   /* one free dof makes body 1 move */
        CHECK(nm_dt_full_safety(&m, 0, 0) == 0, "two moving bodies");
    }
    CHECK(nm_dt_first(1e-6, 0.9, 2e-6) == 1e-6 && nm_dt_first(1e-5, 0.5, 2e-6) == 1e-6, "first step");
    /* TIMS(3) below the stable step: kept, the span counts the steps */
    dt = nm_dt_fixed(1e-4, 1e-6, 0.9, 2e-6, &nstep, &reduced);
    CHECK(dt == 1e-6 && nstep == 100 && !reduced, "kept: dt %g nstep %d reduced %d", dt, nstep, reduced);
    /* above it: the span in equal steps no longer than safety x dt_crit0 */
    dt = nm_dt_fixed(1e-4, 1e-5, 0.5, 3e-6, &nstep, &reduced);
    CHECK(reduced && dt <= 1.5e-6 && nstep == 67, "reduced: dt %g nstep %d", dt, nstep);
    CHECK_NEAR(dt * nstep, 1e-4, 1e-18);
}

NM_TEST(timestep_policy_calibration_bounds_and_variable_step)
{
    double alpha = -1.0, dt;
    int last;
    CHECK(nm_dt_calibrate(2e-6, 4e-7, &alpha) == 1 && alpha == 2e-6 / 4e-7, "calibrated alpha %g", alpha);
    CHECK(nm_dt_calibrate(2e-6, HUGE_VAL, &alpha) == 0 && alpha == 2e-6 / 4e-7, "no h/c: alpha kept");
    CHECK(nm_dt_calibrate(2e-6, 0.0, &alpha) == 0, "zero h/c refused");
    CHECK(nm_dt_semilag(0.5, 5.0, 4e-7) == 0.5 * 5.0 * 4e-7, "semi-Lagrangian step");
    CHECK(nm_dt_lagrangian(0.9, 2e-6, 3.0) == 0.95 * 0.9 * 2e-6, "undeformed: the bound is capped at 1");
    CHECK(nm_dt_lagrangian(0.9, 2e-6, 0.5) < nm_dt_lagrangian(0.9, 2e-6, 1.0), "deformation lowers the bound");
    dt = nm_dt_variable(3e-6, 1e-6, 2e-6, 0.0, 1.0, &last);
    CHECK(dt == 2e-6 && !last, "capped at TIMS(3): %g", dt);
    dt = nm_dt_variable(NAN, 1e-6, 2e-6, 0.0, 1.0, &last);
    CHECK(dt == 1e-6 && !last, "non-finite estimate: the previous step (%g)", dt);
    dt = nm_dt_variable(1e-6, 1e-6, 2e-6, 1.0 - 1.0000001e-6, 1.0, &last);
    CHECK(last && dt == 1.0 - (1.0 - 1.0000001e-6), "a remainder below 1e-6 of the step is absorbed (%g)", dt);
}
