#!/bin/sh
# The projectile's velocity history of a CorTuf run, as CSV on stdout:
#   sh examples/cortuf_panel/velocity.sh OUTDIR NSPH
# OUTDIR holds the run's DISP_xxx.OUT (ASCII), NodalMass.OUT and history.csv; nodes 1..NSPH
# are the projectile.  Per output step: step, time, the projectile's mass-weighted mean
# velocity along x (its momentum over its mass) and mean x, the panel's largest x-velocity,
# and the range of the shear damage (DISP column 5) and the tension damage (column 10)
# over every node.
set -e
OUT=${1:?output directory}; NSPH=${2:?projectile node count}
echo "step,time,v_projectile,x_projectile,v_panel_max,shear_min,shear_max,tension_min,tension_max"
hist="$OUT/history.csv"; [ -f "$hist" ] || hist=/dev/null   # a run still going: no times yet
for f in $(ls "$OUT" | sed -n 's/^DISP_\([0-9]*\)\.OUT$/\1/p' | sort -n); do
    awk -v NS="$NSPH" -v STEP="$f" -F, -v H="$hist" 'FILENAME == H { if (FNR > 1 && $1 + 0 == STEP + 0) t = $2; next }
        FILENAME ~ /NodalMass.OUT$/ { m[FNR] = $1; next }
        FNR == 1 { next }
        { id = $1 + 0; split($0, c, " ")
          if (id <= NS) { mv += m[id] * c[7]; mx += m[id] * c[2]; ms += m[id] }
          else if (vp == "" || c[7] > vp) vp = c[7]
          if (s0 == "" || c[5] < s0) s0 = c[5]; if (s1 == "" || c[5] > s1) s1 = c[5]
          if (t0 == "" || c[10] < t0) t0 = c[10]; if (t1 == "" || c[10] > t1) t1 = c[10] }
        END { printf "%d,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", STEP + 0, t, mv / ms, mx / ms, vp, s0, s1, t0, t1 }' \
        "$hist" "$OUT/NodalMass.OUT" "$OUT/DISP_$f.OUT"
done
