#!/bin/sh
# make bench: a Lagrangian SCNI elastic block (linear basis, quartic B-spline, 1.01 x the
# lattice-spacing support, the wave bar's settings) at growing node counts.  Prints, per
# size: nodes, steps timed, node-steps per second, seconds per step, bytes per node (peak
# counted memory / nodes), and the one-off build time (Voronoi cells + shape functions).
# The step is timed from nmap's own per-phase clock (the time loop only).
set -e
NMAP=${1:-./nmap}
dir=build/bench
mkdir -p $dir
printf '%9s %7s %16s %14s %15s %12s\n' nodes steps node-steps/s s/step bytes/node build_s
for spec in "10:2000" "22:300" "47:60"; do
    n=${spec%%:*}; steps=${spec##*:}
    nn=$((n * n * n))
    x1=$(awk "BEGIN{print ($n-1)*0.01}")
    echo "box 0 0 0 $x1 $x1 $x1 $n $n $n" > $dir/block$n.shape
    sed "s/NNODES/$nn/" bench/block_input.dat > $dir/block$n.dat
    $NMAP prepro $dir/block$n.shape $dir/block$n.dat -o $dir/case$n > $dir/prepro$n.log 2>&1
    $NMAP --quiet --no-vtk --max-steps $steps -o $dir/out$n $dir/case$n > $dir/run$n.log 2>&1
    awk -v nn=$nn -v steps=$steps '
        /time loop/        { gsub(/[()s]/, "", $0); for (i = 1; i <= NF; i++) if ($i == "loop") loop = $(i+1) }
        /node-steps per second/ { rate = $4 }
        /counted/          { for (i = 1; i <= NF; i++) if ($i == "bytes") bpn = $(i-1); gsub(/\(/, "", bpn) }
        /^  Voronoi cells/   { vor = $3 }
        /^  shape functions/ { shp = $3 }
        END { printf "%9d %7d %16s %14.3e %15s %12.2f\n", nn, steps, rate, loop / steps, bpn, vor + shp }' $dir/run$n.log
done

# The Taylor bar's configuration (semi-Lagrangian RKPM, SNNI, J2, kernel contact with a
# plate of fixed particles: examples/taylor_bar), timed over the first steps of the
# impact at growing particle counts (the bar meets the plate after about 30 steps).
# Shape functions are rebuilt every step.  Columns: all particles and bar particles, the
# rate over all particles and over the bar's, the share of point evaluations skipped
# (plate points whose rows hold only fixed plate particles, zero stress: exact), the
# mean row (nodes whose functions are built per point and step).  Body scale 2.0 gives
# supports of 2.5 spacings, as the manual's own Taylor input has (VALIDATION.md 4b); the
# manual's factor 1.6501 with this preprocessor's sizes gives 2.07 spacings and about
# 100 row nodes, the neighbour count of the SPH comparison.
printf '\n%9s %7s %6s %6s %14s %14s %12s %11s %8s %6s  (Taylor bar, semi-Lagrangian SNNI + contact)\n' \
    particles bar scale steps node-steps/s bar-steps/s s/step bytes/part skipped row
for spec in "4:150:2.0" "6:100:2.0" "8:60:2.0" "10:40:2.0" "6:100:1.6501" "10:40:1.6501"; do
    nr=${spec%%:*}; rest=${spec#*:}; steps=${rest%%:*}; scale=${rest#*:}
    sh examples/taylor_bar/make_case.sh $nr $dir/taylor$nr $NMAP $scale > $dir/tmake$nr.log
    $NMAP --quiet --no-vtk --max-steps $steps -o $dir/tout$nr $dir/taylor$nr/case > $dir/trun$nr.log 2>&1 || true
    nn=$(head -1 $dir/taylor$nr/case/input_coor.dat)
    nbar=$(sed -n 's/^Taylor bar: \([0-9]*\) bar particles.*/\1/p' $dir/tmake$nr.log)
    awk -v steps=$steps -v nn=$nn -v nbar=$nbar -v scale=$scale '
        /time loop/        { gsub(/[()s]/, "", $0); for (i = 1; i <= NF; i++) if ($i == "loop") loop = $(i+1) }
        /node-steps per second/ { rate = $4 }
        /counted/          { for (i = 1; i <= NF; i++) if ($i == "bytes") bpn = $(i-1); gsub(/\(/, "", bpn) }
        /evaluations skipped/ { for (i = 1; i <= NF; i++) if ($i == "%") skip = $(i-1) }
        /row nodes of/     { for (i = 1; i <= NF; i++) if ($i == "row") row = $(i-1) }
        END { printf "%9d %7d %6s %6d %14s %14.3e %12.3e %11s %7s%% %6s\n", nn, nbar, scale, steps, rate,
                     nbar * steps / loop, loop / steps, bpn, skip, row }' $dir/trun$nr.log
done
