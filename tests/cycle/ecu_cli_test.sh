#!/bin/sh
# hlad-ecu command-line error paths. $1: the hlad-ecu binary.
ecu="$1"
fail=0
expect() {  # expect CODE PATTERN ARGS...: exit code CODE and PATTERN in stderr
  code="$1"; pattern="$2"; shift 2
  err=$("$ecu" "$@" 2>&1 >/dev/null); got=$?
  if [ "$got" -ne "$code" ]; then
    echo "FAIL: hlad-ecu $*: exit $got, expected $code"; fail=1
  elif ! printf '%s' "$err" | grep -q -- "$pattern"; then
    echo "FAIL: hlad-ecu $*: stderr lacks '$pattern': $err"; fail=1
  else
    echo "ok: hlad-ecu $* -> exit $got: $(printf '%s' "$err" | head -n 1)"
  fi
}
expect 2 "usage:" --bogus
expect 2 "usage:"                         # no --can
expect 2 "usage:" --can                   # --can without a value
expect 2 "usage:" --can vcan0 --model     # --model without a value
expect 2 "unknown model" --can vcan0 --model HLM-Z
expect 2 "usage:" --can vcan0 --sync extra
expect 1 "hlad-no-such0" --can hlad-no-such0   # missing interface (or no CAN in this kernel)
for h in --help -h; do
  out=$("$ecu" "$h" 2>/dev/null) || { echo "FAIL: $h: exit $?"; fail=1; }
  printf '%s' "$out" | grep -q "usage: hlad-ecu" || { echo "FAIL: $h: no usage on stdout"; fail=1; }
done
exit $fail
