/* order.h - particle order: has the body kept its continuum order, or have particles
 * passed through each other?  Two measures that need no lattice columns, for any run:
 *
 *  - inverted neighbour pairs: I and J of one body that were nearest neighbours at the
 *    start, |X_J - X_I| < 1.25 min(h_I, h_J) (h = V^(1/3), the particle spacing), form an
 *    inverted pair when their separation has turned against its initial direction,
 *        (x_J - x_I) . (X_J - X_I) <= 0.
 *    For the pairs along a lattice axis this is exactly "the order along the axis has
 *    inverted" (the Taylor bar's column measure); they are counted per initial axis
 *    (the axis the initial separation is closest to) and in all.  The depth of the worst
 *    inversion is -min (x_J - x_I) . e0 / h, in spacings (0 when none).
 *  - the local deformation gradient F_I fitted by least squares from I's initial
 *    neighbours within 1.5 h (x_J - x_I ~ F (X_J - X_I)): a particle with det F_I <= 0
 *    has a turned-over neighbourhood.  Particles with fewer than 4 neighbours or a
 *    degenerate neighbour spread are not fitted (counted apart).
 *
 * The run summary prints both at the end of every run; O(N) with a grid search.
 */
#ifndef NM_ORDER_H
#define NM_ORDER_H

#include "model.h"

typedef struct {
    long pairs;            /* initial nearest-neighbour pairs */
    long pairs_axis[3];    /* of which along x, y, z */
    long inverted;         /* inverted pairs */
    long inverted_axis[3];
    double depth_max;      /* deepest inversion, in spacings */
    int fitted;            /* particles with a fitted F */
    int det_nonpositive;   /* of which det F <= 0 */
    double det_min;        /* smallest det F */
    int det_min_node;      /* 0-based node of det_min (-1: none) */
} nm_order_stats;

/* Order figures of positions x [3n] against the model's initial positions X + u0. */
int nm_order_measure(const nm_model *m, const double *x, nm_order_stats *st);

#endif
