#!/bin/sh
# Parallel efficiency of the MPI build on 2 ranks against the serial build, back to back,
# REPEAT times (the machine is shared: the spread matters):
#   sh tests/mpi/efficiency.sh CASE_DIR STEPS [REPEAT [NP]]
# With SETSID=1 each run (the serial one and every rank) starts in its own session: Linux's
# scheduler autogroups (kernel.sched_autogroup_enabled) give a session one share of the
# CPUs however many processes it runs, so on a loaded machine 2 ranks in one session get
# the CPU time of 1 process (docs/notes/mpi.md).
# efficiency = serial time loop / (NP x the slowest rank's time loop), from the runs' own
# summaries ("time loop"); the outputs are compared byte for byte as well.
set -eu
CASE=$1; STEPS=$2; REPEAT=${3:-3}; NP=${4:-2}
dir=build/effic/$(basename "$(dirname "$CASE")")_$(basename "$CASE")
mkdir -p "$dir"
root=""
[ "$(id -u)" = 0 ] && root="--allow-run-as-root"
S=""
[ "${SETSID:-0}" = 1 ] && S="setsid -w"
loop() { sed -n 's/.*(time loop \([0-9.]*\) s).*/\1/p' "$1"; }
i=1
while [ $i -le "$REPEAT" ]; do
    $S ./nmap --quiet --no-vtk --max-steps "$STEPS" -o "$dir/serial" "$CASE" > "$dir/serial$i.log" 2>&1
    ts=$(loop "$dir/serial$i.log")
    NMAP_SERIAL_LOOP_SECONDS=$ts mpirun $root --oversubscribe --bind-to none --mca mpi_yield_when_idle 1 \
        -x NMAP_SERIAL_LOOP_SECONDS -np "$NP" $S build-mpi/nmap --quiet --no-vtk --max-steps "$STEPS" \
        -o "$dir/np$NP" "$CASE" > "$dir/np$NP.$i.log" 2>&1
    same=identical; diff -r "$dir/serial" "$dir/np$NP" > /dev/null || same=DIFFERENT
    echo "run $i: serial loop $ts s; $(grep '^parallel efficiency' "$dir/np$NP.$i.log"); outputs $same"
    grep -E '^  rank |^load imbalance' "$dir/np$NP.$i.log"
    i=$((i + 1))
done
