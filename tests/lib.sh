# lib.sh - sourced by the shell tests: a scratch folder $T removed on exit,
# pass/fail counters, and the closing line "NAME: N passed, N failed".
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAILED: $*" >&2; }
# check 'CONDITION' "MESSAGE": counts CONDITION (evaluated) as a pass or a failure.
check() { if eval "$1"; then ok; else bad "$2"; fi; }
finish() { echo "$1: $pass passed, $fail failed"; [ "$fail" -eq 0 ]; }
