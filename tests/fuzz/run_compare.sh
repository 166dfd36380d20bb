#!/bin/sh
# Fuzz nmap compare's reader with afl++ (apt-get install afl++): one instance, one core.
#   sh tests/fuzz/run_compare.sh [SECONDS]     (default 600)
# Builds build-fuzz/fuzz_compare with afl-cc and ASan+UBSan, seeds from tests/fuzz/seeds,
# findings in build-fuzz/out/default/crashes (each becomes a regression test in
# tests/test_compare.c).
set -e
T=${1:-600}
mkdir -p build-fuzz
AFL_USE_ASAN=1 AFL_USE_UBSAN=1 afl-cc -std=c99 -O1 -g -Isrc -o build-fuzz/fuzz_compare \
    tests/fuzz/fuzz_compare.c src/compare.c src/error.c src/mem.c src/platform.c -lm
AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 AFL_NO_UI=1 \
    timeout $((T + 30)) afl-fuzz -V "$T" -i tests/fuzz/seeds -o build-fuzz/out -- build-fuzz/fuzz_compare \
    > build-fuzz/afl.log 2>&1 || true
ls build-fuzz/out/default/crashes build-fuzz/out/default/hangs 2>/dev/null
tail -30 build-fuzz/afl.log | grep -E 'crashes|hangs|execs|corpus' | tail -5
