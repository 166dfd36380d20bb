#!/bin/sh
# The projectile's velocity against time as an SVG line plot, one line per run:
#   sh examples/cortuf_panel/plot_velocity.sh OUT.svg TMAX LABEL1 VEL1.csv [LABEL2 VEL2.csv ...]
# VELk.csv is velocity.sh's output (columns time, v_projectile); TMAX the time axis' end in s.
set -e
OUT=${1:?output svg}; TMAX=${2:?time axis end}; shift 2
{
awk -v TMAX="$TMAX" 'BEGIN {
    W = 560; H = 340; L = 70; T = 40; vmin = -60; vmax = 120
    printf "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\" font-size=\"12\">\n", W + L + 30, H + T + 60
    printf "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
    printf "<text x=\"%d\" y=\"24\">CorTuf panel: projectile velocity (mass-weighted mean, x)</text>\n", L
    for (k = 0; k <= 6; k++) { v = vmin + k * 30; y = T + H * (vmax - v) / (vmax - vmin)
        printf "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#ddd\"/><text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%d</text>\n", L, y, L + W, y, L - 6, y + 4, v }
    for (k = 0; k <= 5; k++) { x = L + W * k / 5
        printf "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"#ddd\"/><text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%g</text>\n", x, T, x, T + H, x, T + H + 16, 1e6 * TMAX * k / 5 }
    printf "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"black\"/>\n", L, T, W, H
    printf "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">time (us)</text>\n", L + W / 2, T + H + 34
    printf "<text x=\"16\" y=\"%d\" transform=\"rotate(-90 16 %d)\" text-anchor=\"middle\">velocity (m/s)</text>\n", T + H / 2, T + H / 2
}'
k=0
while [ $# -ge 2 ]; do
    awk -F, -v LAB="$1" -v K=$k -v TMAX="$TMAX" 'BEGIN { split("#1f77b4 #d62728 #2ca02c #9467bd #ff7f0e", col, " ")
        W = 560; H = 340; L = 70; T = 40; vmin = -60; vmax = 120; pts = "" }
        NR > 1 && $2 != "" && $2 <= TMAX * 1.0000001 { pts = pts sprintf("%.1f,%.1f ", L + W * $2 / TMAX, T + H * (vmax - $3) / (vmax - vmin)) }
        END { printf "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"2\" points=\"%s\"/>\n", col[K + 1], pts
              printf "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"%s\" stroke-width=\"2\"/><text x=\"%d\" y=\"%d\">%s</text>\n", L + W - 200, T + 20 + 18 * K, L + W - 175, T + 20 + 18 * K, col[K + 1], L + W - 168, T + 24 + 18 * K, LAB }' "$2"
    k=$((k + 1)); shift 2
done
echo "</svg>"
} > "$OUT"
