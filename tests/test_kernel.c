/* test_kernel.c - the B-spline windows of src/kernel.c (manual eq. 3): the defining
 * properties of the cardinal B-splines (partition of unity, unit integral, symmetry,
 * compact support, C^(k-1) continuity, known knot values), the derivative, and the 3-D
 * rectangular and spherical windows.  Uses its own LCG, not rand(). */
#include <math.h>
#include "harness.h"
#include "kernel.h"

static unsigned long long lcg_state = 12345u;
static double urand(void)            /* uniform in [0, 1) */
{
    lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(lcg_state >> 11) * (1.0 / 9007199254740992.0);
}

/* B_k at s in knot units (support [-(k+1)/2, (k+1)/2]) through nm_bspline. */
static double bk(int k, double s, double *ds)
{
    double h = nm_support_factor(k), dw, w;
    w = nm_bspline(k, s / h, &dw);
    if (ds) *ds = dw / h;
    return w;
}

NM_TEST(kernel_ispline_codes) {
    nm_kernel k;
    int i;
    for (i = 1; i <= 10; i++) {
        CHECK(nm_kernel_from_ispline(i, &k) == 0, "ISPLINE %d rejected", i);
        CHECK(k.degree == (i > 5 ? i - 5 : i), "ISPLINE %d degree %d", i, k.degree);
        CHECK(k.spherical == (i > 5), "ISPLINE %d spherical %d", i, k.spherical);
    }
    CHECK(nm_kernel_from_ispline(0, &k) == -1, "ISPLINE 0 accepted");
    CHECK(nm_kernel_from_ispline(11, &k) == -1, "ISPLINE 11 accepted");
    for (i = 1; i <= 5; i++) CHECK_NEAR(nm_support_factor(i), 0.5 * (i + 1), 0);
}

NM_TEST(kernel_partition_of_unity) {
    int k, n, j;
    for (k = 1; k <= 5; k++) {
        for (n = 0; n < 200; n++) {
            double s = -3.0 + 6.0 * urand(), sum = 0.0, dsum = 0.0, d;
            for (j = -8; j <= 8; j++) { sum += bk(k, s - j, &d); dsum += d; }
            CHECK(fabs(sum - 1.0) < 1e-14, "degree %d s=%g: sum %.17g", k, s, sum);
            CHECK(fabs(dsum) < 1e-13, "degree %d s=%g: sum of slopes %.3g", k, s, dsum);
        }
        /* also exactly at the knots and half-way */
        for (n = -6; n <= 6; n++) {
            double s = 0.5 * n, sum = 0.0;
            for (j = -8; j <= 8; j++) sum += bk(k, s - j, NULL);
            CHECK(fabs(sum - 1.0) < 1e-14, "degree %d s=%g: sum %.17g", k, s, sum);
        }
    }
}

NM_TEST(kernel_unit_integral) {
    /* 3-point Gauss-Legendre on each knot interval: exact for degree <= 5 */
    static const double gx[3] = { -0.7745966692414834, 0.0, 0.7745966692414834 };
    static const double gw[3] = { 5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0 };
    int k, j, q;
    for (k = 1; k <= 5; k++) {
        double h = nm_support_factor(k), sum = 0.0, sumt = 0.0, m2 = 0.0;
        for (j = 0; j <= k; j++) {
            double lo = -h + j, mid = lo + 0.5;
            for (q = 0; q < 3; q++) {
                double s = mid + 0.5 * gx[q], w = bk(k, s, NULL);
                sum += 0.5 * gw[q] * w;
                m2 += 0.5 * gw[q] * w * s * s;
                sumt += 0.5 * gw[q] * nm_bspline(k, s / h, NULL) / h;
            }
        }
        CHECK(fabs(sum - 1.0) < 1e-14, "degree %d: integral %.17g", k, sum);
        CHECK(fabs(sumt * h - 1.0) < 1e-14, "degree %d: integral in t %.17g", k, sumt);
        /* variance of the (k+1)-fold convolution of the unit box: (k+1)/12 */
        CHECK(fabs(m2 - (k + 1) / 12.0) < 1e-14, "degree %d: second moment %.17g", k, m2);
    }
}

NM_TEST(kernel_known_knot_values) {
    /* B_k(0), B_k(1), B_k(2) of the centred cardinal B-splines */
    static const double v[6][3] = {
        { 0, 0, 0 },
        { 1.0, 0.0, 0.0 },
        { 0.75, 0.125, 0.0 },
        { 2.0 / 3.0, 1.0 / 6.0, 0.0 },
        { 115.0 / 192.0, 19.0 / 96.0, 1.0 / 384.0 },
        { 11.0 / 20.0, 13.0 / 60.0, 1.0 / 120.0 },
    };
    int k, j;
    for (k = 1; k <= 5; k++)
        for (j = 0; j < 3; j++)
            CHECK(fabs(bk(k, (double)j, NULL) - v[k][j]) < 1e-15,
                  "degree %d: B(%d) = %.17g, expected %.17g", k, j, bk(k, j, NULL), v[k][j]);
}

NM_TEST(kernel_symmetry_and_support) {
    int k, n;
    for (k = 1; k <= 5; k++) {
        for (n = 0; n < 200; n++) {
            double t = urand(), dp, dm, wp = nm_bspline(k, t, &dp), wm = nm_bspline(k, -t, &dm);
            CHECK(wp == wm, "degree %d t=%g: %.17g vs %.17g", k, t, wp, wm);
            CHECK(dp == -dm, "degree %d t=%g: slopes %.17g vs %.17g", k, t, dp, dm);
            CHECK(wp > 0.0, "degree %d t=%g: w=%g not positive inside", k, t, wp);
        }
        for (n = 0; n < 100; n++) {
            double t = 1.0 + 3.0 * urand(), d = 1.0;
            CHECK(nm_bspline(k, t, &d) == 0.0 && d == 0.0, "degree %d t=%g: nonzero", k, t);
            CHECK(nm_bspline(k, -t, &d) == 0.0 && d == 0.0, "degree %d t=%g: nonzero", k, -t);
        }
        CHECK(nm_bspline(k, 1.0, NULL) == 0.0, "degree %d: w(1) != 0", k);
        CHECK(nm_bspline(k, -1.0, NULL) == 0.0, "degree %d: w(-1) != 0", k);
        CHECK(nm_bspline(k, 1.0 - 1e-6, NULL) < 1e-5, "degree %d: w(1-) not small", k);
    }
}

NM_TEST(kernel_continuity_at_knots) {
    const double e = 1e-10, hd = 1e-5;
    int k, j;
    for (k = 1; k <= 5; k++) {
        double h = nm_support_factor(k);
        for (j = 0; j <= k + 1; j++) {
            double s = -h + j, dl, dr, dll, drr;
            double wl = bk(k, s - e, &dl), wr = bk(k, s + e, &dr);
            CHECK(fabs(wl - wr) < 1e-8, "degree %d knot %g: value jump %.3g", k, s, wr - wl);
            if (k >= 2)
                CHECK(fabs(dl - dr) < 1e-8, "degree %d knot %g: slope jump %.3g", k, s, dr - dl);
            if (k >= 3) {
                /* one-sided second differences of the slope on either side */
                bk(k, s - hd, &dll);
                bk(k, s + hd, &drr);
                bk(k, s, &dl);
                CHECK(fabs((dl - dll) / hd - (drr - dl) / hd) < 1e-3,
                      "degree %d knot %g: curvature jump %.3g", k, s,
                      (drr - dl) / hd - (dl - dll) / hd);
            }
        }
    }
}

NM_TEST(kernel_derivative_vs_finite_difference) {
    const double hd = 1e-6;
    int k, n;
    for (k = 1; k <= 5; k++) {
        for (n = 0; n < 300; n++) {
            double t = -0.999 + 1.998 * urand(), d, fp, fm, fd;
            nm_bspline(k, t, &d);
            fp = nm_bspline(k, t + hd, NULL);
            fm = nm_bspline(k, t - hd, NULL);
            fd = (fp - fm) / (2.0 * hd);
            /* skip points within hd of a knot (slope of degree 1 jumps there) */
            {
                double s = t * nm_support_factor(k) + 0.5 * (k + 1);
                if (fabs(s - floor(s + 0.5)) < 2 * hd * nm_support_factor(k)) continue;
            }
            CHECK(fabs(d - fd) < 1e-7, "degree %d t=%g: dw %.12g fd %.12g", k, t, d, fd);
        }
    }
}

static void check_window_gradient(const nm_kernel *kern, const double a[3])
{
    const double hd = 1e-6;
    int n, d;
    for (n = 0; n < 200; n++) {
        double z[3], g[3], zp[3], zm[3], w, r;
        for (d = 0; d < 3; d++) z[d] = (2.0 * urand() - 1.0) * a[kern->spherical ? 0 : d];
        r = sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2]);
        if (kern->spherical && (r > 0.999 * a[0] || r < 1e-3)) continue;
        w = nm_window(kern, z, a, g);
        CHECK(w >= 0.0, "negative window");
        if (kern->degree == 1) {
            /* the hat's slope jumps at t = 0: keep away from it */
            if (kern->spherical) { if (r < 1e-3 * a[0]) continue; }
            else if (fabs(z[0]) < 1e-4 || fabs(z[1]) < 1e-4 || fabs(z[2]) < 1e-4) continue;
        }
        for (d = 0; d < 3; d++) {
            double fd;
            zp[0] = zm[0] = z[0]; zp[1] = zm[1] = z[1]; zp[2] = zm[2] = z[2];
            zp[d] += hd; zm[d] -= hd;
            fd = (nm_window(kern, zp, a, NULL) - nm_window(kern, zm, a, NULL)) / (2 * hd);
            CHECK(fabs(g[d] - fd) < 1e-6 * (1.0 + fabs(fd)),
                  "degree %d spherical %d z=(%g,%g,%g) d=%d: grad %.12g fd %.12g",
                  kern->degree, kern->spherical, z[0], z[1], z[2], d, g[d], fd);
        }
    }
}

NM_TEST(kernel_window_gradient) {
    const double a[3] = { 0.7, 1.3, 0.45 };
    int i;
    for (i = 1; i <= 10; i++) {
        nm_kernel k;
        double g[3] = { 9, 9, 9 }, z0[3] = { 0, 0, 0 }, w;
        nm_kernel_from_ispline(i, &k);
        check_window_gradient(&k, a);
        /* at z = 0: peak value, zero gradient */
        w = nm_window(&k, z0, a, g);
        CHECK(g[0] == 0.0 && g[1] == 0.0 && g[2] == 0.0, "ISPLINE %d: gradient at 0", i);
        {
            double b0 = nm_bspline(k.degree, 0.0, NULL);
            CHECK_NEAR(w, k.spherical ? b0 : b0 * b0 * b0, 1e-15);
        }
    }
}

NM_TEST(kernel_window_tensor_and_radial) {
    const double a[3] = { 0.7, 1.3, 0.45 };
    int deg, n;
    for (deg = 1; deg <= 5; deg++) {
        nm_kernel rect = { 0, 0 }, sph = { 0, 1 };
        rect.degree = sph.degree = deg;
        for (n = 0; n < 50; n++) {
            double z[3], r, w;
            z[0] = (2 * urand() - 1) * a[0]; z[1] = (2 * urand() - 1) * a[1];
            z[2] = (2 * urand() - 1) * a[2];
            w = nm_window(&rect, z, a, NULL);
            CHECK_NEAR(w, nm_bspline(deg, z[0] / a[0], NULL) * nm_bspline(deg, z[1] / a[1], NULL)
                       * nm_bspline(deg, z[2] / a[2], NULL), 1e-15);
            r = sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2]);
            w = nm_window(&sph, z, a, NULL);
            CHECK_NEAR(w, nm_bspline(deg, r / a[0], NULL), 1e-15);
        }
    }
}

NM_TEST(kernel_in_support_matches_window) {
    const double a[3] = { 0.7, 1.3, 0.45 };
    int i, n, d, inside = 0, outside = 0;
    for (i = 1; i <= 10; i++) {
        nm_kernel k;
        nm_kernel_from_ispline(i, &k);
        for (n = 0; n < 2000; n++) {
            double z[3], w;
            int in;
            for (d = 0; d < 3; d++) z[d] = (2.4 * urand() - 1.2) * a[d];
            if (n % 10 == 0) z[n % 3] = (n % 20 == 0 ? 1.0 : -1.0) * a[k.spherical ? 0 : n % 3];
            w = nm_window(&k, z, a, NULL);
            in = nm_in_support(&k, z, a);
            CHECK(in == (w > 0.0), "ISPLINE %d z=(%g,%g,%g): in %d window %g",
                  i, z[0], z[1], z[2], in, w);
            if (in) inside++; else outside++;
        }
        {   /* exactly on the boundary: outside */
            double zb[3] = { 0, 0, 0 };
            zb[0] = a[0];
            CHECK(!nm_in_support(&k, zb, a), "ISPLINE %d: boundary counted inside", i);
            CHECK(nm_window(&k, zb, a, NULL) == 0.0, "ISPLINE %d: window on boundary", i);
        }
    }
    CHECK(inside > 1000 && outside > 1000, "sampling: %d inside, %d outside", inside, outside);
}
