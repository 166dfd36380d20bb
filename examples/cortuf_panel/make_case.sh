#!/bin/sh
# Write the manual's CorTuf thin-panel perforation case (chapter 6, Tables 6 and 7, Fig. 42)
# at a chosen resolution:
#   sh examples/cortuf_panel/make_case.sh N OUTDIR [NMAP [RATIO [WIDTH [TEND]]]]
# N      lattice intervals across the projectile's diameter (12.7 mm): the sphere is the
#        cubic lattice of spacing h = D/N inside it (even N: a node at the centre), and the
#        panel, 12.7 mm thick too, has N intervals through its thickness at the same h.
# RATIO  in-plane spacing of the panel over h (default 3.4, the manual's in-plane support
#        sizes are about 4 times its through-thickness ones).
# WIDTH  side of the square panel in m (default 0.3048, the manual's; smaller for tests).
# TEND   end time in s (default 4.0E-04; the manual's deck runs to 1.001E-03).
# N 14, RATIO 3.4 gives 1,419 + 150,000 = 151,419 particles, the manual's 150,355 to 0.7 %.
# Environment: NORDER (1), SCALE body support factor (2.0), ICONTACT (2), IOUTFREQ (100),
# FCPSI the MIDM tensile strength in psi (1200, the deck's; Table 7 prints 1000).
# The panel occupies x in [0, T], y and z in [-W/2, W/2], fixed (xyz) on its four edge
# faces y = +-W/2 and z = +-W/2; the sphere's centre is at x = -(R + h), y = z = 0, moving
# at +114.91 m/s along x.  See README.
set -e
N=${1:?intervals across the sphere}; OUT=${2:?output directory}; NMAP=${3:-./nmap}
RATIO=${4:-3.4}; W=${5:-0.3048}; TEND=${6:-4.0E-04}
NORDER=${NORDER:-1}; SCALE=${SCALE:-2.0}; ICONTACT=${ICONTACT:-2}; IOUTFREQ=${IOUTFREQ:-100}
FCPSI=${FCPSI:-0.12000E+04}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$OUT"
awk -v N="$N" -v RATIO="$RATIO" -v W="$W" 'BEGIN {
    D = 0.0127; R = D / 2; T = 0.0127; h = D / N
    NP = int(W / (RATIO * h) + 0.5); if (NP < 2) NP = 2
    printf "# CorTuf panel: sphere D = %.9g (spacing %.9g), panel %.9g x %.9g x %.9g\n", D, h, T, W, W
    printf "sphere %.9g 0 0 %.9g %d\n", -(R + h), R, N
    printf "box 0 %.9g %.9g %.9g %.9g %.9g %d %d %d\n", -W / 2, -W / 2, T, W / 2, W / 2, N + 1, NP + 1, NP + 1
    printf "fix y=%.9g xyz\nfix y=%.9g xyz\nfix z=%.9g xyz\nfix z=%.9g xyz\n", -W / 2, W / 2, -W / 2, W / 2
}' > "$OUT/cortuf.shape"
fill() {
    sed -e "s/NSPH/$1/; s/NALL/$2/; s/NPANEL1/$(($1 + 1))/; s/NORDER/$NORDER/; s/ICONTACT/$ICONTACT/" \
        -e "s/IOUTFREQ/$IOUTFREQ/; s/SCALE/$SCALE/; s/FCPSI/$FCPSI/; s/TEND/$TEND/" "$here/NMAP_Input.template"
}
# a first pass only to learn the node ranges of the two shapes
fill 1 2 > "$OUT/probe_input.dat"
"$NMAP" prepro "$OUT/cortuf.shape" "$OUT/probe_input.dat" -o "$OUT/probe" > "$OUT/probe.log" 2>&1 || true
nsph=$(sed -n 's/^  nodes 1-\([0-9]*\): shape 1 .*/\1/p' "$OUT/probe.log")
nall=$(sed -n 's/^  nodes [0-9]*-\([0-9]*\): shape 2 .*/\1/p' "$OUT/probe.log")
[ -n "$nsph" ] && [ -n "$nall" ] || { echo "make_case: could not read the node ranges (see $OUT/probe.log)" >&2; exit 1; }
fill "$nsph" "$nall" > "$OUT/NMAP_Input.dat"
rm -rf "$OUT/probe" "$OUT/probe_input.dat" "$OUT/probe.log"
"$NMAP" prepro "$OUT/cortuf.shape" "$OUT/NMAP_Input.dat" -o "$OUT/case" > "$OUT/prepro.log"
echo "CorTuf panel: $nsph projectile particles, $((nall - nsph)) panel particles, $nall in all -> $OUT/case"
