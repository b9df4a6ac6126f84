#!/bin/sh
# Command-line behaviour of build/rrr-kin (and build/rrr-sim once it exists).
# Prints "N passed, N failed" at the end; exits non-zero on any failure.
B=${BUILD:-build}
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
expect_rc() { # expected_rc description command...
    want=$1; what=$2; shift 2
    out=$("$@" 2>/tmp/rrr-cli-err.$$); rc=$?
    if [ "$rc" = "$want" ]; then ok; else bad "$what: exit $rc, wanted $want ($(cat /tmp/rrr-cli-err.$$))"; fi
}

# ik prints six numbers and fk inverts it
out=$($B/rrr-kin ik 0.36 0.38 0.2); rc=$?
[ $rc = 0 ] && [ $(echo "$out" | wc -w) = 6 ] && ok || bad "ik x0: '$out' rc=$rc"
set -- $out
fk=$($B/rrr-kin fk $1 $2 $3); rc=$?
echo "$fk" | awk '{ e = 0; if ((($4-0.36)^2 + ($5-0.38)^2 + ($6-0.2)^2) > 1e-20) e = 1; exit e }' && [ $rc = 0 ] && ok || bad "fk(ik(x0)) = '$fk'"
fk2=$($B/rrr-kin fk $1 $2 $3 0.35 0.4 0.1); [ "$fk2" = "$fk" ] && ok || bad "fk with a guess: '$fk2' vs '$fk'"

expect_rc 2 "unreachable ik" $B/rrr-kin ik 2 2 0
expect_rc 2 "non-number" $B/rrr-kin ik 0.3 abc 0
expect_rc 2 "nan" $B/rrr-kin ik nan 0.4 0
expect_rc 2 "too few args" $B/rrr-kin ik 0.3 0.4
expect_rc 2 "no command" $B/rrr-kin
expect_rc 2 "unknown command" $B/rrr-kin frob 1 2 3
expect_rc 2 "fk trailing junk" $B/rrr-kin fk 1 2 3x
expect_rc 2 "fk impossible joints" $B/rrr-kin fk -1.5 0.5 2.5
$B/rrr-kin ik 2 2 0 2>&1 | grep -q unreachable && ok || bad "unreachable message"

rm -f /tmp/rrr-cli-err.$$
echo "cli: $pass passed, $fail failed"
[ $fail = 0 ]
