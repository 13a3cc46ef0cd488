#!/usr/bin/env bash
# run-in-vcan.sh: run a command where SocketCAN interfaces vcan0 and vcan1 exist, and return its
# output and exit status.
#
#   tools/vcan/run-in-vcan.sh [options] -- CMD [ARGS...]
#
#   --timeout S     wall-clock bound for the whole run (default 300); 124 when exceeded
#   --mode M        auto (default) | direct | qemu
#   --rw DIR        a host folder the command may write (repeatable; default: the repo's build/)
#   --env K=V       an environment variable for the command (repeatable; qemu mode starts from a
#                   clean environment, direct mode inherits the caller's)
#   --ifaces LIST   comma-separated vcan interfaces to create (default vcan0,vcan1)
#
# direct: the host kernel has vcan. The interfaces are used when they exist, created (as root)
#   when they do not, and CMD runs right here.
# qemu:   the host kernel has no CAN (socket(AF_CAN) fails with EAFNOSUPPORT). Debian's kernel
#   (the linux-image package linux-image-amd64 depends on, fetched with `apt-get download`,
#   never installed) boots under qemu-system-x86_64 with a busybox initramfs that loads
#   vcan/can-raw and the 9p modules. The host's / is shared read-only (9p, multidevs=remap) and
#   CMD runs in a chroot of it, so host-built dynamic binaries run unchanged; CMD must name host
#   absolute paths. The --rw folders and /tmp are shared writable at the same paths. CMD's stdout and
#   stderr stream back through a 9p control folder; its exit status is ours.
# auto:   direct when the interfaces exist or can be created, qemu otherwise.
#
# Cache (kernel, modules, initramfs): build/vcan/ (HLAD_VCAN_CACHE). Knobs: HLAD_VCAN_ACCEL
# (tcg; kvm where /dev/kvm works), HLAD_VCAN_MEM (MiB, 512), HLAD_VCAN_SMP (1),
# HLAD_VCAN_VERBOSE=1 (show the serial console), HLAD_VCAN_BZIMAGE=1 (boot the compressed image).
# Measurements go to stderr and to build/vcan/last-run.txt: boot time, command time, qemu wall
# time and peak RSS. Exit status: CMD's; 124 timeout; 125 harness failure.
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
CACHE=${HLAD_VCAN_CACHE:-$ROOT/build/vcan}
ACCEL=${HLAD_VCAN_ACCEL:-tcg}
MEM=${HLAD_VCAN_MEM:-512}
SMP=${HLAD_VCAN_SMP:-1}

log() { printf 'vcan-harness: %s\n' "$*" >&2; }
die() { log "error: $*"; exit 125; }

timeout_s=300 mode=auto ifaces=vcan0,vcan1
rw=() envs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --timeout) timeout_s=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --rw) rw+=("$(cd "$2" && pwd)") || die "--rw $2: no such folder"; shift 2 ;;
    --env) envs+=("$2"); shift 2 ;;
    --ifaces) ifaces=$2; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option $1 (the command goes after --)" ;;
  esac
done
[ $# -gt 0 ] || die "no command (usage: run-in-vcan.sh [--timeout S] -- CMD ARGS...)"
case "$timeout_s" in ''|*[!0-9]*) die "--timeout wants whole seconds" ;; esac
case "$mode" in auto|direct|qemu) ;; *) die "--mode auto|direct|qemu" ;; esac
IFS=, read -r -a iface_list <<< "$ifaces"
mkdir -p "$CACHE"
SUMMARY=$CACHE/last-run.txt

now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.2f", b - a}'; }

# ------------------------------------------------------------------------------------ direct
iface_is_can() { [ "$(cat "/sys/class/net/$1/type" 2>/dev/null)" = 280 ]; }  # ARPHRD_CAN
direct_ready() {
  local i
  for i in "${iface_list[@]}"; do iface_is_can "$i" || return 1; done
}
try_create_ifaces() {
  [ "$(id -u)" -eq 0 ] || return 1
  command -v ip >/dev/null || return 1
  modprobe vcan 2>/dev/null || true
  local i
  for i in "${iface_list[@]}"; do
    iface_is_can "$i" || ip link add dev "$i" type vcan 2>/dev/null || return 1
    ip link set up "$i" || return 1
  done
}
run_direct() {
  local t0 rc=0
  t0=$(now)
  env "${envs[@]}" timeout --kill-after=5 "$timeout_s" "$@" || rc=$?
  local msg="direct (host kernel $(uname -r)): command ${*:1:1} took $(secs "$t0" "$(now)") s, exit $rc"
  log "$msg"; echo "$msg" > "$SUMMARY"
  [ $rc -ne 124 ] || log "timed out after ${timeout_s} s"
  exit $rc
}

if [ "$mode" != qemu ]; then
  if direct_ready || try_create_ifaces; then run_direct "$@"; fi
  [ "$mode" = auto ] || die "direct mode: ${ifaces} missing and cannot be created (kernel without vcan, or not root)"
fi

# ------------------------------------------------------------------------------------ qemu
for tool in qemu-system-x86_64 cpio depmod modprobe apt-get dpkg-deb; do
  command -v "$tool" >/dev/null || die "$tool not found: run tools/deps.sh (make deps)"
done
BUSYBOX=/bin/busybox  # busybox-static's; the initramfs has no libraries
[ -x "$BUSYBOX" ] || die "$BUSYBOX not found: install busybox-static (make deps)"

t_start=$(now)
exec 9> "$CACHE/.lock"
flock 9  # one builder of the cache at a time; the runs themselves are independent

# Kernel: the package linux-image-amd64 depends on; fall back to the newest cached one.
# apt-cache costs 1..3 s: its answer is kept until the package lists change.
kernel_pkg() {
  local key line
  key=$(stat -c %Y /var/lib/apt/lists /var/cache/apt/pkgcache.bin 2>/dev/null | tr '\n' .)
  line=$(cat "$CACHE/kernel-pkg" 2>/dev/null || true)
  if [ -n "$line" ] && [ "${line% *}" = "$key" ]; then echo "${line##* }"; return; fi
  line=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
  [ -z "$line" ] || echo "$key $line" > "$CACHE/kernel-pkg"
  echo "$line"
}
KPKG=$(kernel_pkg)
if [ -z "$KPKG" ] && [ -z "$(ls -A "$CACHE/kernel" 2>/dev/null)" ] && [ "$(id -u)" -eq 0 ]; then
  log "apt-cache knows no linux-image-amd64 yet: apt-get update"
  apt-get update -qq >/dev/null 2>&1 || true
  KPKG=$(kernel_pkg)
fi
KVER=${KPKG#linux-image-}
if [ -z "$KPKG" ]; then
  KVER=$(ls -1 "$CACHE/kernel" 2>/dev/null | sort -V | tail -n 1 || true)
  [ -n "$KVER" ] || die "apt-cache knows no linux-image-amd64: run apt-get update"
  log "apt-cache has no linux-image-amd64; using the cached kernel $KVER"
fi
KROOT=$CACHE/kernel/$KVER
VMLINUZ=$KROOT/boot/vmlinuz-$KVER
VMLINUX=$KROOT/vmlinux  # uncompressed, booted through its PVH entry when it has one
if [ ! -f "$KROOT/.complete" ]; then
  log "fetching $KPKG (apt-get download; only vmlinuz and the CAN/9p modules are kept)"
  rm -rf "$KROOT"; mkdir -p "$KROOT"
  ( cd "$CACHE/kernel" && apt-get download "$KPKG" > "$CACHE/kernel/download.log" 2>&1 ) ||
    { cat "$CACHE/kernel/download.log" >&2; die "apt-get download $KPKG failed"; }
  deb=$(ls -1 "$CACHE/kernel/${KPKG}"_*.deb | head -n 1)
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$KROOT" --wildcards \
    './boot/vmlinuz-*' './lib/modules/*/modules.builtin*' './lib/modules/*/modules.order' \
    './lib/modules/*/kernel/net/can/*' './lib/modules/*/kernel/drivers/net/can/*' \
    './lib/modules/*/kernel/drivers/virtio/*' './lib/modules/*/kernel/net/9p/*' \
    './lib/modules/*/kernel/fs/9p/*' './lib/modules/*/kernel/fs/netfs/*' \
    './lib/modules/*/kernel/fs/fscache/*' 2>/dev/null || true
  rm -f "$deb"
  [ -f "$VMLINUZ" ] || die "no vmlinuz in $KPKG"
  depmod -b "$KROOT" "$KVER" || die "depmod failed"
  touch "$KROOT/.complete"
fi
if [ ! -f "$VMLINUX" ] && [ ! -f "$KROOT/.no-pvh" ]; then
  # Decompressing the bzImage under TCG costs 3..12 s per boot: keep the uncompressed ELF (the xz
  # payload inside the bzImage) when it carries the PVH entry note (XEN_ELFNOTE_PHYS32_ENTRY =
  # 0x12), which qemu's -kernel boots directly. Otherwise the bzImage is booted.
  off=$(LC_ALL=C grep -abo -m 1 $'\xfd7zXZ' "$VMLINUZ" 2>/dev/null | head -n 1 | cut -d: -f1 || true)
  # (xz stops after the first stream, tail then dies of SIGPIPE: keep it out of pipefail)
  if [ -n "$off" ] && xz -dc --single-stream < <(tail -c +$((off + 1)) "$VMLINUZ") > "$VMLINUX.tmp" 2>/dev/null &&
     readelf -n "$VMLINUX.tmp" 2>/dev/null | grep -q 'Xen.*0x00000012'; then
    mv "$VMLINUX.tmp" "$VMLINUX"
  else
    rm -f "$VMLINUX.tmp"; touch "$KROOT/.no-pvh"
  fi
fi
KERNEL_IMAGE=$VMLINUZ
[ -f "$VMLINUX" ] && [ "${HLAD_VCAN_BZIMAGE:-0}" != 1 ] && KERNEL_IMAGE=$VMLINUX

# Initramfs: busybox, the modules in dependency order, /init. Rebuilt when any input changes.
key=$( { echo "$KVER"; cat "$HERE/guest-init.sh"; sha256sum "$BUSYBOX"; echo v1; } | sha256sum | cut -c1-16)
INITRD=$CACHE/initrd-$KVER-$key.img
if [ ! -f "$INITRD" ]; then
  log "building the initramfs ($KVER)"
  ST=$CACHE/initramfs.staging
  rm -rf "$ST"; mkdir -p "$ST"/{bin,sbin,dev,proc,sys,tmp,mod}
  cp "$BUSYBOX" "$ST/bin/busybox"
  # The kernel opens /dev/console before /init runs; without it the serial log stays empty
  # (the results still come back over 9p).
  mknod -m 600 "$ST/dev/console" c 5 1 2>/dev/null || log "mknod /dev/console not permitted: no serial log"
  mknod -m 666 "$ST/dev/null" c 1 3 2>/dev/null || true
  : > "$ST/mod/order"
  for m in vcan can-raw virtio_pci 9pnet_virtio 9p; do
    modprobe -d "$KROOT" -S "$KVER" --show-depends "$m" || die "module $m not found in $KVER"
  done | awk '$1=="insmod"{print $2}' | awk '!seen[$0]++' | while read -r ko; do
    b=$(basename "$ko")
    case "$b" in  # busybox insmod takes plain .ko only
      *.ko.xz)  xz -dc "$ko" > "$ST/mod/${b%.xz}"; b=${b%.xz} ;;
      *.ko.zst) zstd -qdc "$ko" > "$ST/mod/${b%.zst}"; b=${b%.zst} ;;
      *.ko.gz)  gzip -dc "$ko" > "$ST/mod/${b%.gz}"; b=${b%.gz} ;;
      *)        cp "$ko" "$ST/mod/$b" ;;
    esac
    echo "$b" >> "$ST/mod/order"
  done
  cp "$HERE/guest-init.sh" "$ST/init"; chmod 755 "$ST/init"
  rm -f "$CACHE"/initrd-*.img
  (cd "$ST" && find . -print0 | cpio --null -o -H newc --quiet | gzip -1) > "$INITRD.tmp"
  mv "$INITRD.tmp" "$INITRD"
  log "initramfs $(du -h "$INITRD" | cut -f1), modules: $(tr '\n' ' ' < "$ST/mod/order")"
  rm -rf "$ST"
fi
flock -u 9
t_ready=$(now)

# The run: a control folder with the command script; stdout/stderr/rc/timing come back there.
mkdir -p "$CACHE/runs"
CTL=$(mktemp -d "$CACHE/runs/run.XXXXXX")
qpid=
stop_qemu() {  # our own qemu only: /usr/bin/time's child is timeout, which passes TERM to qemu
  [ -n "$qpid" ] && kill $(pgrep -P "$qpid" 2>/dev/null) "$qpid" 2>/dev/null || true
}
trap 'stop_qemu; rm -rf "$CTL"' EXIT
trap 'exit 130' INT TERM
{
  echo "cd $(printf %q "$PWD") 2>/dev/null || cd /"
  for e in "${envs[@]}"; do echo "export $(printf %q "$e")"; done
  printf 'exec'; printf ' %q' "$@"; echo
} > "$CTL/cmd.sh"
: > "$CTL/stdout"; : > "$CTL/stderr"
[ ${#rw[@]} -gt 0 ] || { mkdir -p "$ROOT/build"; rw=("$ROOT/build"); }
VIRTFS=(-virtfs "local,path=$CTL,mount_tag=ctl,security_model=none,id=ctl"
        -virtfs "local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap,id=hostroot"
        -virtfs "local,path=/tmp,mount_tag=hosttmp,security_model=none,multidevs=remap,id=hosttmp")
rw_joined=
for k in "${!rw[@]}"; do
  case "${rw[$k]}" in *[[:space:]:,]*) die "--rw path with blanks, ':' or ',': ${rw[$k]}" ;; esac
  VIRTFS+=(-virtfs "local,path=${rw[$k]},mount_tag=rw$k,security_model=none,multidevs=remap,id=rw$k")
  rw_joined=${rw_joined:+$rw_joined:}${rw[$k]}
done
case "$CTL" in *[[:space:]]*) die "cache path with blanks: $CTL" ;; esac

SERIAL=$CTL/serial.log
log "booting $KVER ($(basename "$KERNEL_IMAGE")) under qemu-system-x86_64 ($ACCEL, ${MEM} MiB, ${SMP} cpu), timeout ${timeout_s} s"
# Stream the command's output while it runs: copy what the guest appended since the last look
# (byte offsets, so nothing is lost or doubled), and once more after qemu has exited.
out_off=0 err_off=0
pump() {  # pump FILE OFFSET-VARIABLE FD
  local size off=${!2}
  size=$(stat -c %s "$1" 2>/dev/null || echo 0)
  if [ "$size" -gt "$off" ]; then
    tail -c +$((off + 1)) "$1" | head -c $((size - off)) >&"$3"
    printf -v "$2" %s "$size"
  fi
}
/usr/bin/time -f '%e %M' -o "$CTL/qemu-time" \
  timeout --kill-after=5 "$timeout_s" qemu-system-x86_64 -accel "$ACCEL" -smp "$SMP" -m "$MEM" \
    -nographic -no-reboot -nodefaults -serial stdio -display none \
    -kernel "$KERNEL_IMAGE" -initrd "$INITRD" \
    -append "console=ttyS0 quiet panic=-1 HLAD_CTL=$CTL HLAD_RW=$rw_joined HLAD_IFACES=$ifaces" \
    "${VIRTFS[@]}" < /dev/null > "$SERIAL" 2>&1 &
qpid=$!
t_qemu=$(now) t_started= t_rc=
while kill -0 "$qpid" 2>/dev/null; do
  pump "$CTL/stdout" out_off 1; pump "$CTL/stderr" err_off 2
  [ -n "$t_started" ] || [ ! -e "$CTL/started" ] || t_started=$(now)
  [ -n "$t_rc" ] || [ ! -e "$CTL/rc" ] || t_rc=$(now)
  sleep 0.1
done
qrc=0
wait "$qpid" || qrc=$?
qpid=
pump "$CTL/stdout" out_off 1; pump "$CTL/stderr" err_off 2
t_end=$(now)

[ "${HLAD_VCAN_VERBOSE:-0}" = 1 ] && { log "serial console:"; tr -d '\r' < "$SERIAL" >&2; }
read -r qwall qrss < "$CTL/qemu-time" 2>/dev/null || { qwall="?"; qrss=0; }
timing() { sed -n "s/^$1=//p" "$CTL/timing" 2>/dev/null; }
if [ -f "$CTL/rc" ]; then
  rc=$(cat "$CTL/rc")
  boot=$(timing cmd_start_uptime_s); cmd=$(secs "$boot" "$(timing cmd_end_uptime_s)")
  host_boot=$([ -n "$t_started" ] && secs "$t_qemu" "$t_started" || echo "?")
  host_down=$([ -n "$t_rc" ] && secs "$t_rc" "$t_end" || echo "<0.1")  # missed between polls
  msg="qemu/$ACCEL, kernel $(timing kernel): cache check $(secs "$t_start" "$t_ready") s, boot ${host_boot} s (qemu start to command; guest uptime ${boot} s, kernel to /init $(timing init_uptime_s) s), command ${cmd} s, power-off ${host_down} s, qemu wall ${qwall} s, qemu peak RSS $((qrss / 1024)) MiB, guest memory used $(timing guest_mem_used_mib) MiB, exit ${rc}"
else
  if [ "$qrc" -eq 124 ] || [ "$qrc" -eq 137 ]; then rc=124; else rc=125; fi
  msg="qemu/$ACCEL: no result from the guest (qemu exit $qrc$([ $rc -eq 124 ] && echo ", timed out after ${timeout_s} s")), wall $(secs "$t_start" "$t_end") s"
  [ -s "$CTL/guest-error" ] && log "$(cat "$CTL/guest-error")"
  log "serial console (last 30 lines):"; tr -d '\r' < "$SERIAL" | tail -n 30 >&2
fi
log "$msg"
echo "$msg" > "$SUMMARY"
exit "$rc"
