#!/bin/sh
# parallel.sh - the runner of `make test`: every test of TESTS runs as its own process,
# JOBS at a time, each worker with its own scratch directory TMP/wK; ends with the line
# "N passed, N failed" and exits 1 when a test failed.  A test passes when its process
# printed "ok   NAME" and exited 0 (so a sanitizer report at exit, or a crash, fails it).
#   sh tests/parallel.sh TESTS NMAP TMP [JOBS [FILTER]]
# The tests listed in tests/heavy.txt start first, in that order (the longest first),
# so the workers finish close together; the others follow in registry order.  Workers
# take the next test by mkdir TMP/claim/NAME, which exactly one of them wins.
# Needs only a POSIX shell.
set -u
tests=$1; nmap=$2; tmp=$3; jobs=${4:-2}; filter=${5:-}
names=$("$tests" --list $filter) || { echo "parallel.sh: $tests --list failed"; exit 2; }
rm -rf "$tmp/claim" "$tmp/results"
mkdir -p "$tmp/claim" "$tmp/results" || exit 2
all=" $(echo $names) "
order=""
for h in $(sed 's/#.*//' tests/heavy.txt 2>/dev/null); do
    case "$all" in *" $h "*) order="$order $h" ;; esac
done
for n in $names; do
    case "$order " in *" $n "*) ;; *) order="$order $n" ;; esac
done

worker() {
    w="$tmp/w$1"
    mkdir -p "$w"
    for n in $order; do
        mkdir "$tmp/claim/$n" 2>/dev/null || continue
        log="$tmp/results/$n.log"
        "$tests" --nmap "$nmap" --tmp "$w" --only "$n" > "$log" 2>&1
        rc=$?
        if [ $rc -eq 0 ] && grep -q "^ok   $n " "$log"; then
            echo ok > "$tmp/results/$n.status"
        else
            echo FAIL > "$tmp/results/$n.status"
            grep -q "^FAIL $n " "$log" || echo "FAIL $n (exit status $rc)" >> "$log"
        fi
        grep -v '^[0-9]* passed, [0-9]* failed$' "$log"
    done
}

k=1
while [ $k -le "$jobs" ]; do
    worker $k &
    k=$((k + 1))
done
wait
passed=0; failed=0
for n in $order; do
    s=$(cat "$tmp/results/$n.status" 2>/dev/null || echo FAIL)
    if [ "$s" = ok ]; then passed=$((passed + 1)); else failed=$((failed + 1)); fi
done
if [ $failed -gt 0 ]; then
    echo "failed:"
    for n in $order; do
        [ "$(cat "$tmp/results/$n.status" 2>/dev/null)" = ok ] || echo "  $n (log: $tmp/results/$n.log)"
    done
fi
echo "$passed passed, $failed failed"
[ $failed -eq 0 ]
