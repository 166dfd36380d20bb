#!/bin/sh
# A slice through a Taylor bar run of make_case.sh, as SVG:
#   sh examples/taylor_bar/slice.sh CASE_DIR DISP_FILE OUT.svg [TITLE]
# The bar particles (node group 1) that started within half a spacing of the y = 0 plane,
# drawn at their final x, z and coloured by their initial layer (6 colours in turn), so that
# layers that passed through each other show as mixed colours.  Plate particles in grey.
set -e
CASE=${1:?case directory}; DISP=${2:?DISP file}; OUT=${3:?output svg}; TITLE=${4:-$DISP}
nbar=$(awk '/^\* *Node Group Definition/ {g = 1; next} g && $1 == 1 && NF == 5 {print $4; exit}' "$CASE/NMAP_Input.dat")
awk -v nbar="$nbar" -v title="$TITLE" '
    FNR == 1 { file++; next }
    file == 1 { X0[$1] = $2; Y0[$1] = $3; Z0[$1] = $4; next }
    file == 2 { x[$1] = $2; y[$1] = $3; z[$1] = $4; n = $1 }
    END {
        h = 1e300
        for (i = 2; i <= nbar; i++) { d = Z0[i] - Z0[1]; if (d > 1e-9 && d < h) h = d }
        zlow = 1e300; for (i = 1; i <= nbar; i++) if (Z0[i] < zlow) zlow = Z0[i]
        split("#d7263d #1b998b #3f51b5 #f46036 #2e294e #c5d86d", col, " ")
        W = 900; Hh = 700; s = W / 0.022; cx = W / 2; cz = Hh - 60
        printf "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\">\n", W, Hh
        printf "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
        printf "<text x=\"10\" y=\"24\" font-family=\"sans-serif\" font-size=\"16\">%s</text>\n", title
        for (i = 1; i <= n; i++) {
            if (Y0[i] > 0.5 * h || Y0[i] < -0.5 * h) continue
            if (i > nbar) { if (x[i] < -0.011 || x[i] > 0.011) continue
                printf "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2\" fill=\"#bbbbbb\"/>\n", cx + s * x[i], cz - s * z[i]; continue }
            layer = int((Z0[i] - zlow) / h + 0.5)
            printf "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"%s\"/>\n", cx + s * x[i], cz - s * z[i], col[layer % 6 + 1]
        }
        printf "</svg>\n"
    }' "$CASE/input_coor.dat" "$DISP" > "$OUT"
