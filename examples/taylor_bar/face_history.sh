#!/bin/sh
# The impact-face layer of a Taylor bar run of make_case.sh over time:
#   sh examples/taylor_bar/face_history.sh CASE_DIR
# For every DISP_*.OUT in CASE_DIR/out (step order), the particles that started in the
# bar's lowest layer: the lowest of them, the mean height of its outer ring (initial radius
# within 0.3 spacings of the largest) and that ring's mean radius, and the mean height of
# its axis particles (initial radius under 0.6 spacings), in mm, heights above the plate's
# top particles.  Run with a small IOUTFREQ to see the first microseconds.
set -e
CASE=${1:?case directory}
nbar=$(awk '/^\* *Node Group Definition/ {g = 1; next} g && $1 == 1 && NF == 5 {print $4; exit}' "$CASE/NMAP_Input.dat")
[ -n "$nbar" ] || { echo "face_history: no node group 1 in $CASE/NMAP_Input.dat" >&2; exit 1; }
files=$(ls "$CASE"/out | sed -n 's/^DISP_\([0-9]*\)\.OUT$/\1/p' | sort -n | sed "s|^\(.*\)$|$CASE/out/DISP_\1.OUT|")
[ -n "$files" ] || { echo "face_history: no DISP_*.OUT in $CASE/out" >&2; exit 1; }
echo "step lowest_mm outer_ring_z_mm outer_ring_r_mm axis_z_mm"
for f in $files; do
    awk -v nbar="$nbar" -v disp="$f" '
        FNR == 1 { file++; next }
        file == 1 { X[$1] = $2 + 0; Y[$1] = $3 + 0; Z[$1] = $4 + 0; next }
        file == 2 { x[$1] = $2 + 0; y[$1] = $3 + 0; z[$1] = $4 + 0 }
        END {
            zlow = 1e300; ztop = -1e300
            for (i = 1; i in Z; i++) {
                if (i <= nbar && Z[i] < zlow) zlow = Z[i]
                if (i > nbar && Z[i] > ztop) ztop = Z[i]
            }
            h = 1e300
            for (i = 1; i <= nbar; i++) { d = Z[i] - zlow; if (d > 1e-9 && d < h) h = d }
            r0 = 0
            for (i = 1; i <= nbar; i++) if (Z[i] - zlow < 1e-9) { r = sqrt(X[i] ^ 2 + Y[i] ^ 2); if (r > r0) r0 = r }
            pz = -1e300
            for (i = nbar + 1; i in z; i++) if (Z[i] > ztop - 1e-9 && z[i] > pz) pz = z[i]
            lo = 1e300; no = 0; oz = 0; orad = 0; na = 0; az = 0
            for (i = 1; i <= nbar; i++) {
                if (Z[i] - zlow > 1e-9) continue
                if (z[i] < lo) lo = z[i]
                r = sqrt(X[i] ^ 2 + Y[i] ^ 2)
                if (r > r0 - 0.3 * h) { no++; oz += z[i]; orad += sqrt(x[i] ^ 2 + y[i] ^ 2) }
                if (r < 0.6 * h) { na++; az += z[i] }
            }
            step = disp; sub(/.*DISP_/, "", step); sub(/\.OUT$/, "", step)
            printf "%s %.3f %.3f %.3f %.3f\n", step + 0, 1000 * (lo - pz), 1000 * (oz / no - pz),
                   1000 * orad / no, 1000 * (az / na - pz)
        }' "$CASE/input_coor.dat" "$f"
done
