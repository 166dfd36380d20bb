#!/bin/sh
# Where the impact energy of a CorTuf run goes, per output step, on stdout (one row a step):
#   sh examples/cortuf_panel/ledger.sh OUTDIR NSPH [E [NU [RHO]]]
# OUTDIR holds DISP_xxx.OUT and SIGEP_xxx.OUT (ASCII), NodalMass.OUT and history.csv; nodes
# 1..NSPH are the projectile, E, NU, RHO its elastic constants and density (default the S2
# sphere's 200 GPa, 0.26, 7805.73).  Columns: step; t (us); the projectile's mean x-velocity
# (momentum over mass, m/s); its kinetic energy and the panel's (J, from DISP's velocities and
# NodalMass); the projectile's elastic energy, sum V (p^2/2K + s:s/4G) from SIGEP's stresses with
# V = m/RHO (J); its largest von Mises stress (GPa); history.csv's kinetic, internal work (the
# stabilization's included), stabilization work (J) and balance error; and the mean contact force
# on the projectile since the previous output, M dv/dt (kN, negative: decelerating).
OUT=${1:?output directory}; NS=${2:?projectile node count}
E=${3:-2.0e11}; NU=${4:-0.26}; RHO=${5:-7805.73}
hist="$OUT/history.csv"
echo "step t_us v_proj KE_proj KE_panel Eel_proj vm_proj_GPa kinetic internal stab error F_kN"
for f in $(ls "$OUT" | sed -n 's/^DISP_\([0-9]*\)\.OUT$/\1/p' | sort -n); do
    awk -v NS="$NS" -v E="$E" -v NU="$NU" -v RHO="$RHO" -v STEP="$f" -F, -v H="$hist" '
        FILENAME == H { if (FNR > 1 && $1 + 0 == STEP + 0) { t = $2; kin = $4; wi = $5; err = $8; st = $9 } next }
        FILENAME ~ /NodalMass.OUT$/ { m[FNR] = $1; next }
        FNR == 1 { next }
        FILENAME ~ /DISP_/ { split($0, c, " "); id = c[1] + 0; v2 = c[7]^2 + c[8]^2 + c[9]^2
            if (id <= NS) { ks += 0.5 * m[id] * v2; mv += m[id] * c[7]; ms += m[id] } else kp += 0.5 * m[id] * v2
            next }
        { split($0, c, " "); id = c[1] + 0; if (id > NS) next
          K = E / (3 * (1 - 2 * NU)); G = E / (2 * (1 + NU)); p = (c[2] + c[3] + c[4]) / 3
          ss = (c[2] - p)^2 + (c[3] - p)^2 + (c[4] - p)^2 + 2 * (c[5]^2 + c[6]^2 + c[7]^2)
          el += m[id] / RHO * (p * p / (2 * K) + ss / (4 * G)); if (c[14] > vm) vm = c[14] }
        END { printf "%d %.2f %.4g %.4g %.4g %.4g %.4g %.4g %.4g %.4g %.2g %.9g\n", STEP + 0, t * 1e6,
                     mv / ms, ks, kp, el, vm / 1e9, kin, wi, st, err, ms }' \
        "$hist" "$OUT/NodalMass.OUT" "$OUT/DISP_$f.OUT" "$OUT/SIGEP_$f.OUT"
done | awk '{ F = "-"; if (NR > 1 && $2 > pt) F = sprintf("%.1f", $12 * ($3 - pv) / (($2 - pt) * 1e-6) / 1e3)
              pv = $3; pt = $2; $12 = F; print }'
