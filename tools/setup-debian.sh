#!/usr/bin/env bash
# Installs every Debian package Zenith needs to build, test and run.
# Idempotent: packages already installed are skipped; it says what it installs.
# Usage: tools/setup-debian.sh            (as root, or with sudo available)
#        tools/setup-debian.sh --without-browser   all but Chromium and the browser
#                                          test's Python modules (images that only build)
#        tools/setup-debian.sh --docker   also the container tools (make docker-test):
#                                          Docker engine, docker-compose, debootstrap
#        tools/setup-debian.sh --arm64    also the aarch64 cross tool chain and qemu-user
#                                          (make test-arm64; the arm64 libraries go into
#                                          a sysroot, tools/arm64-sysroot.sh, not the host)
set -euo pipefail

packages=(
  # tool chain
  build-essential cmake ninja-build pkg-config git clang-format python3
  # libraries the code links
  libeigen3-dev libopencv-dev libceres-dev libyaml-cpp-dev nlohmann-json3-dev libcairo2-dev
  cyclonedds-dev cyclonedds-tools
  libaravis-dev libusb-1.0-0-dev aravis-tools
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev libapriltag-dev
  opencv-doc   # OpenCV's sample chessboards (left01.jpg ... left14.jpg) for calibration tests
  # the second DDS vendor for the interop test: Fast DDS, and ROS 2's own IDL tools
  # (rosidl translate needs catkin_pkg and empy, which rosidl-tools does not pull in)
  libfastrtps-dev libfastcdr-dev fastddsgen rosidl-tools python3-catkin-pkg python3-empy
  # the web monitor (zenith monitor --web)
  libcpp-httplib-dev
  # DDS Security keystores (zenith security) and the tests that check them
  libssl-dev openssl iproute2 curl
  # the libFuzzer targets (make fuzz): clang and its fuzzer runtime
  clang libfuzzer-14-dev
)
# The web monitor's tests in a real browser: headless Chromium driven over the DevTools
# protocol by a Python WebSocket client, screenshots read with Pillow (350 MB; an image
# that builds without running the tests leaves them out: --without-browser).
browser=(chromium python3-websocket python3-pil)
if [ "${1:-}" = --without-browser ]; then
  shift
else
  packages+=("${browser[@]}")
fi
if [ "${1:-}" = --docker ]; then
  packages+=(docker.io docker-compose debootstrap)
elif [ "${1:-}" = --arm64 ]; then
  packages+=(crossbuild-essential-arm64 qemu-user-static debootstrap)
elif [ $# -gt 0 ]; then
  echo "setup: unknown option '$1' (expected --without-browser, --docker, --arm64 or nothing)" >&2
  exit 2
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "setup: installing ${#missing[@]} package(s): ${missing[*]}"
as_root=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install packages" >&2; exit 1; }
  as_root=(sudo)
fi
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
