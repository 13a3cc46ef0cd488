# Shared by the traffic command-line tests (sourced): say, bad (sets fail=1) and
# expect RC PATTERN -- CMD... (the command's exit status and a fixed string in its output).
fail=0
say() { echo "$*"; }
bad() { echo "FAIL: $*"; fail=1; }
expect() {
  local rc=$1 pat=$2
  shift 3
  out=$("$@" 2>&1)
  got=$?
  if [ "$got" != "$rc" ] || ! grep -qF -- "$pat" <<< "$out"; then
    bad "$* -> rc $got (want $rc), output: $out"
  else
    say "ok: rc $got, '$pat'"
  fi
}
