#!/usr/bin/env bash
# Makes an aarch64 (arm64) Debian 12 sysroot for cross-building Zenith's core and running
# its tests under qemu-user (make test-arm64): debootstrap downloads the arm64 packages the
# core links (OpenCV's modules, Ceres, yaml-cpp, cairo, GoogleTest) and their dependencies
# from Debian's archive (libopencv-dev: OpenCV's CMake files name every module), and each
# is unpacked into DIR. Nothing arm64 runs here: no maintainer scripts, no chroot.
# Idempotent: a complete sysroot of the same packages (DIR/.complete lists them) is kept.
# Usage: tools/arm64-sysroot.sh DIR [MIRROR]
set -euo pipefail

dir=${1:?usage: tools/arm64-sysroot.sh DIR [MIRROR]}
mirror=${2:-http://deb.debian.org/debian}
packages=(
  libc6-dev libstdc++-12-dev
  libopencv-dev
  libceres-dev libeigen3-dev libyaml-cpp-dev libcairo2-dev libgtest-dev libgmock-dev
)
if [ -f "$dir/.complete" ] && [ "$(cat "$dir/.complete")" = "${packages[*]}" ]; then
  echo "arm64-sysroot: $dir is complete"
  exit 0
fi
command -v debootstrap >/dev/null || { echo "arm64-sysroot: needs debootstrap (tools/setup-debian.sh --arm64)" >&2; exit 1; }
rm -rf "$dir"
mkdir -p "$dir"
include=$(IFS=,; echo "${packages[*]}")
echo "arm64-sysroot: downloading arm64 packages into $dir (first stage only)"
debootstrap --arch=arm64 --variant=minbase --foreign --include="$include" bookworm "$dir" "$mirror" \
  >"$dir.log" 2>&1 || { echo "arm64-sysroot: debootstrap failed, see $dir.log" >&2; tail -5 "$dir.log" >&2; exit 1; }
# The first stage unpacked only the essential packages; unpack the rest the same way.
count=0
for deb in "$dir"/var/cache/apt/archives/*.deb; do
  dpkg-deb -x "$deb" "$dir"
  count=$((count + 1))
done
# The links Debian's alternatives make when BLAS and LAPACK are installed (postinst, which
# does not run here): the reference implementations, as on a fresh arm64 machine.
lib="$dir/usr/lib/aarch64-linux-gnu"
for name in libblas.so libblas.so.3 liblapack.so liblapack.so.3; do
  sub=${name%%.so*}
  sub=${sub#lib}
  [ -e "$lib/$name" ] || [ ! -e "$lib/$sub/$name" ] || ln -s "$sub/$name" "$lib/$name"
done
echo "${packages[*]}" >"$dir/.complete"
echo "arm64-sysroot: $count packages unpacked into $dir ($(du -sh "$dir" | cut -f1))"
