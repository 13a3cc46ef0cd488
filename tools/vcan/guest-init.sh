#!/bin/busybox sh
# /init of the vcan guest (PID 1), put into the initramfs by tools/vcan/run-in-vcan.sh.
# Loads the CAN and 9p modules, creates the vcan interfaces, mounts the host's / read-only at
# /hostroot (plus the writable shares and the run's control folder at their host paths) and runs
# the command script in a chroot there. Results go to the control folder (9p), never to the
# serial console: stdout, stderr, rc, timing. Then it powers off. The host's /tmp is shared
# writable too (a command run directly could write there as well).
# Kernel command-line variables (they reach /init as environment variables):
#   HLAD_CTL=<host path of the control folder>  HLAD_RW=<host paths, ':'-separated>
#   HLAD_IFACES=<interfaces, ','-separated>
/bin/busybox --install -s /bin
export PATH=/bin:/sbin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev 2>/dev/null
t_init=$(cut -d' ' -f1 /proc/uptime)
say() { echo "guest: $*"; }
die() { say "FATAL: $*"; [ -d /ctl/. ] && echo "guest: $*" >> /ctl/guest-error; sync; poweroff -f; }

for m in $(cat /mod/order); do
  insmod "/mod/$m" || say "insmod $m failed"
done

P9="trans=virtio,version=9p2000.L,msize=262144,cache=none"
mkdir -p /ctl
mount -t 9p -o "$P9" ctl /ctl || die "9p mount of the control folder failed"
mkdir -p /hostroot
mount -t 9p -o "$P9,ro" hostroot /hostroot || die "9p mount of the host root failed"
mount -t proc proc /hostroot/proc || die "proc in /hostroot"
mount -t sysfs sysfs /hostroot/sys || die "sysfs in /hostroot"
mount -o bind /dev /hostroot/dev || die "dev in /hostroot"
mount -t tmpfs tmpfs /hostroot/dev/shm 2>/dev/null
# The host's /tmp, writable (as for a command run directly; it may hold the repo or the build).
mount -t 9p -o "$P9" hosttmp /hostroot/tmp || die "9p mount of the host's /tmp failed"
mount -t tmpfs tmpfs /hostroot/run 2>/dev/null

# Writable shares (tags rw0, rw1, ...) at their host paths inside the chroot.
i=0
for dir in $(echo "$HLAD_RW" | tr ':' ' '); do
  mkdir -p "/rw$i"
  mount -t 9p -o "$P9" "rw$i" "/rw$i" || die "9p mount of $dir failed"
  mount -o bind "/rw$i" "/hostroot$dir" || die "bind of $dir failed"
  i=$((i + 1))
done
mount -o bind /ctl "/hostroot$HLAD_CTL" || die "bind of the control folder failed"

for ifc in $(echo "$HLAD_IFACES" | tr ',' ' '); do
  ip link add dev "$ifc" type vcan || die "ip link add dev $ifc type vcan failed"
  ip link set up "$ifc" || die "ip link set up $ifc failed"
done
ip link set up lo

t_cmd=$(cut -d' ' -f1 /proc/uptime)
: > /ctl/started  # the host notes when this appears: its view of the boot time
chroot /hostroot /usr/bin/env -i PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
  HOME=/tmp TMPDIR=/tmp LANG=C.UTF-8 TERM=dumb HLAD_IN_VCAN_GUEST=1 \
  /bin/bash "$HLAD_CTL/cmd.sh" > /ctl/stdout 2> /ctl/stderr < /dev/null
rc=$?
t_end=$(cut -d' ' -f1 /proc/uptime)
mem=$(free -k | awk 'NR==2{print int($3/1024)}')
{
  echo "kernel=$(uname -r)"
  echo "init_uptime_s=$t_init"
  echo "cmd_start_uptime_s=$t_cmd"
  echo "cmd_end_uptime_s=$t_end"
  echo "guest_mem_used_mib=$mem"
} > /ctl/timing
echo "$rc" > /ctl/rc
sync
umount /hostroot$HLAD_CTL 2>/dev/null
poweroff -f
