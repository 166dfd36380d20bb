#!/bin/sh
# Build and run a subset of the tests against a subset of src/, in build/subset-NAME,
# without touching the rest of the tree (useful while other files are being written).
#   sh tests/subset.sh NAME "src/a.c src/b.c" "tests/test_a.c" [SAN]
# SAN=1 adds AddressSanitizer + UBSan.  error.c, mem.c and textio.c are always linked.
set -e
name=$1; srcs=$2; tests=$3; san=${4:-0}
dir=build/subset-$name
mkdir -p "$dir"
sed -n 's/^NM_TEST(\([A-Za-z0-9_]*\)).*/NM_TEST_ENTRY(\1)/p' $tests > "$dir/tests.inc"
flags="-std=c99 -pedantic -Wall -Wextra -O2 -ffp-contract=off"
[ "$san" = 1 ] && flags="-std=c99 -pedantic -Wall -Wextra -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=undefined"
cc $flags -Isrc -Itests -I"$dir" tests/main.c $tests src/error.c src/mem.c src/textio.c $srcs -lm -o "$dir/t"
"$dir/t" --tmp "$dir/tmp"
