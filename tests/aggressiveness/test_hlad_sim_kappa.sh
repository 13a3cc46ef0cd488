#!/bin/sh
# `hlad-sim kappa`: one value, the stdin mode, the malformed-line error path, the map.
#   test_hlad_sim_kappa.sh HLAD_SIM WORKDIR
# Expected values: 1 = the override at the universe maxima; 0.166667 / 0.5 / 0.833333 = the centroids of C, N, A
# where exactly one rule fires (v = 5a, |r| = 0.06b), worked out by hand from the triangles.
set -u
sim=$1
work=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
near() {  # near ACTUAL EXPECTED TOL
  awk -v a="$1" -v e="$2" -v t="$3" 'BEGIN { d = a - e; if (d < 0) d = -d; exit !(d <= t) }'
}

out=$("$sim" kappa 25 0) || fail "kappa 25 0 exited $?"
[ "$out" = "1.000000" ] || fail "override: got '$out'"
out=$("$sim" kappa 10 -0.06) || fail "kappa 10 -0.06 exited $?"
near "$out" 0.5 1e-4 || fail "kappa 10 -0.06 (M, S -> N): got '$out'"
out=$("$sim" kappa 0 0) || fail "kappa 0 0 exited $?"
near "$out" 0.166667 1e-4 || fail "kappa 0 0 (VS, VS -> C): got '$out'"

out=$(printf '0 0\n  15 0.12 \n-3 0.2999\n19.5 0.1\n' | "$sim" kappa -) || fail "stdin mode exited $?"
[ "$(echo "$out" | wc -l)" -eq 4 ] || fail "stdin mode: expected 4 lines, got '$out'"
near "$(echo "$out" | sed -n 2p)" 0.833333 1e-4 || fail "stdin line 2 (L, M -> A): '$out'"
[ "$(echo "$out" | sed -n 3p)" = "1.000000" ] || fail "stdin line 3 (|r| >= 0.24): '$out'"

printf '1 0.01\n2 x\n3 0.02\n' | "$sim" kappa - >"$work/kappa_ok.txt" 2>"$work/kappa_err.txt"
rc=$?
[ $rc -ne 0 ] || fail "malformed line: exit 0"
grep -q "line 2" "$work/kappa_err.txt" || fail "malformed line: stderr does not name line 2: $(cat "$work/kappa_err.txt")"
[ "$(wc -l <"$work/kappa_ok.txt")" -eq 1 ] || fail "malformed line: lines before it must still be printed"
printf '1 2 3\n' | "$sim" kappa - >/dev/null 2>&1 && fail "three numbers on a line accepted"
"$sim" kappa 1 >/dev/null 2>&1 && fail "one argument accepted"
"$sim" kappa abc 0.1 >/dev/null 2>&1 && fail "non-numeric argument accepted"

rm -f "$work/kappa_map.png"
"$sim" kappa --map "$work/kappa_map.png" >/dev/null || fail "--map exited non-zero"
[ -s "$work/kappa_map.png" ] || fail "--map wrote no PNG"
head -c 4 "$work/kappa_map.png" | od -An -c | grep -q "P   N   G" || fail "--map output is not a PNG"
echo "hlad-sim kappa: all checks passed"
