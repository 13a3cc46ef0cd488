#!/bin/sh
# tools/stack_usage.py must be able to fail: a recursive call, a dynamic (alloca) frame and a
# frame beyond the limit each have to be reported, and a plain call chain must be summed.
set -u
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
here=$(dirname "$0")
build() {  # $1: name, $2: C source
  printf '%s\n' "$2" > "$tmp/$1.c"
  arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -O1 -fstack-usage -fcallgraph-info=su -nostdlib \
    -Wl,-e,Reset_Handler -Wl,--no-warn-rwx-segments -o "$tmp/$1.elf" "$tmp/$1.c" \
    -Wl,-Ttext=0 2>/dev/null || { echo "stack_usage selftest: cannot build $1"; exit 1; }
  mkdir -p "$tmp/obj-$1"  # gcc writes the .ci/.su beside the output: one folder per case
  find "$tmp" -maxdepth 1 -name '*.ci' -exec mv {} "$tmp/obj-$1/" \;
  find "$tmp" -maxdepth 1 -name '*.su' -exec mv {} "$tmp/obj-$1/" \;
}
expect() {  # $1: name, $2: 0 = must pass / 1 = must fail, $3: text the output must contain
  out=$(python3 "$here/stack_usage.py" --elf "$tmp/$1.elf" --objdir "$tmp/obj-$1" --limit 512)
  rc=$?
  if [ "$rc" -eq 0 ] && [ "$2" -eq 1 ] || [ "$rc" -ne 0 ] && [ "$2" -eq 0 ]; then
    echo "stack_usage selftest: FAIL $1 (exit $rc)"; echo "$out"; exit 1
  fi
  case "$out" in *"$3"*) ;; *) echo "stack_usage selftest: FAIL $1: no '$3'"; echo "$out"; exit 1 ;; esac
}
build chain '__attribute__((noipa)) int leaf(int x) { volatile int a[16]; a[0] = x; return a[0]; }
__attribute__((noipa)) int mid(int x) { volatile int b[8]; b[0] = leaf(x); return b[0]; }
void Reset_Handler(void) { volatile int r = mid(3); (void)r; for (;;) {} }'
expect chain 0 "Reset_Handler"
case "$out" in *"-> mid"*"-> leaf"*) ;; *) echo "stack_usage selftest: FAIL chain path"; echo "$out"; exit 1 ;; esac
build recursion '__attribute__((noipa)) int f(int n) { volatile int pad[4]; pad[0] = n; return n ? f(n - 1) + pad[0] : 0; }
void Reset_Handler(void) { volatile int r = f(3); (void)r; for (;;) {} }'
expect recursion 1 "recursion"
build dynamic '__attribute__((noipa)) int g(int n) { volatile char* p = __builtin_alloca(n); p[0] = 1; return p[0]; }
void Reset_Handler(void) { volatile int r = g(30); (void)r; for (;;) {} }'
expect dynamic 1 "dynamic stack frame"
build big '__attribute__((noipa)) int h(int n) { volatile int a[200]; a[n] = n; return a[1]; }
void Reset_Handler(void) { volatile int r = h(3); (void)r; for (;;) {} }'
expect big 1 "FAIL"
echo "stack_usage selftest: ok (chain summed; recursion, dynamic frame and overflow caught)"
