#!/bin/sh
# Final geometry of a Taylor bar run of make_case.sh:
#   sh examples/taylor_bar/measure.sh CASE_DIR [DISP_FILE]
# CASE_DIR is the case make_case.sh wrote (DIR/case); DISP_FILE defaults to the last
# DISP_*.OUT in CASE_DIR/out.  Prints, in cm: the bar's height (extent of its particles
# along z), its top above the plate's top particles, its lowest particle above the plate
# (negative: inside it), and the impact-face radius (largest radius of the particles that
# started in the bar's lowest layer).  Bar = node group 1 of NMAP_Input.dat.
set -e
CASE=${1:?case directory}
last=$(ls "$CASE"/out | sed -n 's/^DISP_\([0-9]*\)\.OUT$/\1/p' | sort -n | tail -1)
DISP=${2:-$CASE/out/DISP_$last.OUT}
nbar=$(awk '/^\* *Node Group Definition/ {g = 1; next} g && $1 == 1 && NF == 5 {print $4; exit}' "$CASE/NMAP_Input.dat")
[ -n "$nbar" ] || { echo "measure: no node group 1 in $CASE/NMAP_Input.dat" >&2; exit 1; }
awk -v nbar="$nbar" -v disp="$DISP" '
    FNR == 1 { file++ ; next }
    file == 1 { z0[$1] = $4 + 0; next }            # input_coor.dat: id X Y Z
    file == 2 { x[$1] = $2; y[$1] = $3; z[$1] = $4; n++ }
    END {
        zlow = 1e300
        for (i = 1; i <= nbar; i++) if (z0[i] < zlow) zlow = z0[i]
        zmin = 1e300; zmax = -1e300; zp = -1e300; r = 0
        for (i = 1; i in z; i++) {
            if (i > nbar) { if (z[i] > zp) zp = z[i]; continue }
            if (z[i] < zmin) zmin = z[i]
            if (z[i] > zmax) zmax = z[i]
            if (z0[i] - zlow < 1e-9 && z0[i] - zlow > -1e-9) {
                ri = sqrt(x[i] * x[i] + y[i] * y[i]); if (ri > r) r = ri
            }
        }
        printf "%s: height %.4f cm, top above plate %.4f cm, lowest bar particle %+.3f mm, face radius %.4f cm\n",
               disp, 100 * (zmax - zmin), 100 * (zmax - zp), 1000 * (zmin - zp), 100 * r
    }' "$CASE/input_coor.dat" "$DISP"
