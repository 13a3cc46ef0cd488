#!/usr/bin/env bash
# make deps: check the Debian packages hlad needs (dpkg-query) and install the missing ones.
# As root: apt-get update once, then apt-get install. Otherwise: print the exact command.
set -euo pipefail
packages=(
  build-essential cmake g++ clang clang-tidy clang-format cppcheck python3  # toolchain, lint
  libcmocka-dev libeigen3-dev libfuzzylite-dev libbenchmark-dev libnlopt-dev  # tests, bench, fit
  libclang-rt-14-dev                                                          # libFuzzer runtime
  libssl-dev                                                                  # OpenSSL: the CMAC cross-check (host tests)
  python3-canmatrix                                                           # the DBC in a standard tool (host test)
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib   # ECU cross build
  qemu-system-arm                                                             # ECU image under emulation
  qemu-system-x86 busybox-static can-utils kmod cpio iproute2 xz-utils zstd time  # vcan harness
  gnuplot-nox                                                                 # plots
  sumo sumo-tools parallel                                                    # mixed traffic (hlad-sim traffic)
  valgrind                                                                    # tools/decision_callgrind.sh
  gcovr universal-ctags                                                       # make coverage, function lengths
  libsdl2-dev libsdl2-ttf-dev fonts-dejavu-core xvfb xauth                  # person in the loop
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "deps: all ${#packages[@]} packages present"
  exit 0
fi
cmd="apt-get install -y --no-install-recommends ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "deps: missing packages; run as root:" >&2
  echo "  apt-get update && $cmd" >&2
  exit 1
fi
echo "deps: installing ${missing[*]}"
apt-get update -qq
DEBIAN_FRONTEND=noninteractive $cmd -qq
