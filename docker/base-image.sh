#!/usr/bin/env bash
# Makes the `debian:12` base image that docker/Dockerfile builds FROM, where it cannot be
# pulled: with debootstrap (minbase) from this machine's configured Debian mirror,
# imported into the running Docker engine. Users with a registry just pull it.
#   docker/base-image.sh            # nothing to do if debian:12 is already there
#   ZENITH_DEBIAN_MIRROR=http://... docker/base-image.sh
set -euo pipefail

image=debian:12
# Images this script made carry its revision; one made by an older revision is made again.
revision=2
if made=$(docker image inspect -f '{{index .Config.Labels "zenith.base-image"}}' "$image" 2>/dev/null); then
  if [ -z "$made" ] || [ "$made" = "<no value>" ] || [ "$made" = "$revision" ]; then
    echo "base-image: $image already present"
    exit 0
  fi
  echo "base-image: $image was made by an older revision of this script ($made): making it again"
fi
if timeout 60 docker pull -q "$image" >/dev/null 2>&1; then
  echo "base-image: pulled $image"
  exit 0
fi

# The mirror apt uses here (deb822 sources or a one-line sources.list), unless given.
mirror=${ZENITH_DEBIAN_MIRROR:-}
if [ -z "$mirror" ]; then
  mirror=$(sed -n 's/^URIs: *\([^ ]*debian\/*\)$/\1/p' /etc/apt/sources.list.d/*.sources 2>/dev/null |
    head -n 1)
fi
if [ -z "$mirror" ] && [ -f /etc/apt/sources.list ]; then
  mirror=$(awk '$1 == "deb" && $3 == "bookworm" { print $2; exit }' /etc/apt/sources.list)
fi
mirror=${mirror:-http://deb.debian.org/debian}
command -v debootstrap >/dev/null || {
  echo "base-image: cannot pull $image and debootstrap is missing (apt-get install debootstrap)" >&2
  exit 1
}

root=$(mktemp -d /var/tmp/zenith-debian12.XXXXXX)
trap 'rm -rf "$root"' EXIT
echo "base-image: debootstrap bookworm from $mirror"
start=$(date +%s)
debootstrap --variant=minbase bookworm "$root" "$mirror" >"$root.log" 2>&1 || {
  echo "base-image: debootstrap failed; its log:" >&2
  tail -n 20 "$root.log" >&2
  rm -f "$root.log"
  exit 1
}
rm -f "$root.log"
# The same suites inside as a pulled debian:12 has (security updates included), and no
# package caches.
security=$(sed -n 's/^URIs: *\([^ ]*debian-security\/*\)$/\1/p' /etc/apt/sources.list.d/*.sources \
  2>/dev/null | head -n 1)
security=${security:-http://deb.debian.org/debian-security}
printf 'deb %s bookworm main\ndeb %s bookworm-updates main\ndeb %s bookworm-security main\n' \
  "$mirror" "$mirror" "$security" >"$root/etc/apt/sources.list"
# Up to date, as a pulled image is: the security and point-release updates.
chroot "$root" sh -c 'apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get upgrade -y -qq' \
  >"$root.log" 2>&1 || {
  echo "base-image: updating the packages failed; the log:" >&2
  tail -n 20 "$root.log" >&2
  rm -f "$root.log"
  exit 1
}
rm -f "$root.log"
rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/cache/apt/*.bin "$root"/var/lib/apt/lists/*
chmod 755 "$root"  # mktemp made it 0700: the image's / would be closed to other users
tar -C "$root" -c . | docker import \
  --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
  --change 'CMD ["bash"]' --change "LABEL zenith.base-image=$revision" - "$image" >/dev/null
echo "base-image: imported $image ($(($(date +%s) - start)) s)"
