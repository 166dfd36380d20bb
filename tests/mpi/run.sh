#!/bin/sh
# make test-mpi: the MPI build (make MPI=1, build-mpi/nmap) against the serial build, byte
# for byte (every output file: DISP/SIGEP, VTK, history.csv, NodalMass ...), on 1, 2 and
# 3 ranks, for the wave bar (Lagrangian SCNI), a coarse Taylor bar (semi-Lagrangian,
# contact with the plate) and two elastic bars in contact (tests/mpi/two_bars.*; once the
# semi-Lagrangian points are distributed, 2 ranks put one bar on each rank, the contact
# pair split across ranks: checked below, SKIP while every rank computes every point).
# Also: the wave bar on 3 ranks with rank 1 owning no point (NMAP_EMPTY_RANK).
# Says "skipped" and succeeds when mpicc, mpirun or <mpi.h> is missing.
#   sh tests/mpi/run.sh [SERIAL_NMAP]
set -u
NMAP=${1:-./nmap}
if ! command -v mpicc > /dev/null 2>&1 || ! command -v mpirun > /dev/null 2>&1 \
   || ! printf '#include <mpi.h>\n' | mpicc -x c -E - > /dev/null 2>&1; then
    echo "test-mpi: skipped (mpicc, mpirun or mpi.h not found; install openmpi-bin and libopenmpi-dev)"
    exit 0
fi
make -s MPI=1 > build/test-mpi-build.log 2>&1 || { cat build/test-mpi-build.log; echo "test-mpi: FAILED to build with MPI=1"; exit 1; }
MNMAP=build-mpi/nmap
dir=build/test-mpi
rm -rf $dir
mkdir -p $dir
# As root mpirun needs --allow-run-as-root; 3 ranks on 2 cores need --oversubscribe; on a
# shared machine a waiting rank must yield its core (yield_when_idle), or exchanges take ms.
root=""
[ "$(id -u)" = 0 ] && root="--allow-run-as-root"
MPIRUN="mpirun $root --oversubscribe --bind-to none --mca mpi_yield_when_idle 1"
fails=0
runs=0

$NMAP prepro examples/wave_bar/bar.shape examples/wave_bar/NMAP_Input.dat -o $dir/wave_bar > $dir/prepro_wb.log 2>&1 || exit 1
sh examples/taylor_bar/make_case.sh 3 $dir/taylor $NMAP > $dir/prepro_taylor.log 2>&1 || exit 1
$NMAP prepro tests/mpi/two_bars.shape tests/mpi/two_bars_input.dat -o $dir/two_bars > $dir/prepro_tb.log 2>&1 || exit 1

# check NAME CASE STEPS [ENV=VALUE]: serial once, then 1, 2, 3 ranks (or the ranks in RANKS)
check() {
    name=$1; case_dir=$2; steps=$3; env=${4:-}
    $NMAP --quiet --max-steps $steps -o $dir/$name.serial $case_dir > $dir/$name.serial.log 2>&1 \
        || { echo "FAIL $name: the serial run failed (see $dir/$name.serial.log)"; fails=$((fails + 1)); return; }
    for np in ${RANKS:-1 2 3}; do
        out=$dir/$name.np$np
        runs=$((runs + 1))
        if [ -n "$env" ]; then
            $MPIRUN -x "$env" -np $np $MNMAP --quiet --max-steps $steps -o $out $case_dir > $out.log 2>&1
        else
            $MPIRUN -np $np $MNMAP --quiet --max-steps $steps -o $out $case_dir > $out.log 2>&1
        fi
        rc=$?
        if [ $rc -ne 0 ]; then
            echo "FAIL $name on $np ranks: exit status $rc (see $out.log)"; fails=$((fails + 1))
        elif ! diff -r $dir/$name.serial $out > $out.diff 2>&1; then
            echo "FAIL $name on $np ranks: output differs from the serial build ($out.diff)"; fails=$((fails + 1))
        elif ! grep -q "^ranks: $np (MPI)" $out.log; then
            echo "FAIL $name on $np ranks: no rank table in the summary ($out.log)"; fails=$((fails + 1))
        else
            echo "ok   $name on $np ranks: $(ls $out | wc -l) files byte-identical to the serial build"
        fi
    done
}

check wave_bar $dir/wave_bar 2000
check taylor_bar $dir/taylor/case 120
check two_bars $dir/two_bars 200
RANKS=3 check wave_bar_rank1_empty $dir/wave_bar 500 NMAP_EMPTY_RANK=1
if [ -f $dir/wave_bar_rank1_empty.np3.log ] && ! grep -q "^  rank   1         0 " $dir/wave_bar_rank1_empty.np3.log; then
    echo "FAIL wave_bar_rank1_empty: rank 1 owns points"; fails=$((fails + 1))
fi
# the contact pair split: on 2 ranks each rank would own one bar (525 points each).  The
# semi-Lagrangian point loop is not distributed yet: every rank computes every point (the
# rank table says so), which the byte comparison above covers, but no pair is split.
if [ -f $dir/two_bars.np2.log ]; then
    if [ "$(grep -c '^  rank   [01]       525 ' $dir/two_bars.np2.log)" = 2 ]; then
        echo "ok   two_bars: on 2 ranks one bar per rank (the contact pair split across ranks)"
    elif [ "$(grep -c '^  rank   [01]      1050 ' $dir/two_bars.np2.log)" = 2 ]; then
        echo "SKIP two_bars split: the semi-Lagrangian points are computed on every rank (not distributed yet)"
    else
        echo "FAIL two_bars: unexpected shares on 2 ranks"; fails=$((fails + 1))
    fi
fi
echo "test-mpi: $runs MPI runs, $fails failed"
[ $fails -eq 0 ]
