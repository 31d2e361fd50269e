#!/usr/bin/env bash
# Copies into DEST the shared libraries that the programs and libraries under PREFIX need
# (and the Cyclone DDS plug-ins it loads by name), except those of packages the base
# image already has: the runtime stage of docker/Dockerfile is the base image plus DEST.
# Installing the -dev packages' runtime packages instead would pull what they depend on
# but Zenith never loads (GDAL, HDF5, Poppler ... through OpenCV's image codecs): 417 MB.
#   usage: docker/runtime-closure.sh PREFIX DEST BASE_PACKAGES_FILE
set -euo pipefail
prefix=$1 dest=$2 base_packages=$3
libdir=/usr/lib/x86_64-linux-gnu
mkdir -p "$dest$libdir"

mapfile -t objects < <(find "$prefix/bin" "$prefix/lib" -type f \( -perm -u+x -o -name '*.so*' \) \
  -exec sh -c 'head -c 4 "$1" | grep -q ELF' _ {} \; -print)
# Cyclone loads its security plug-ins from its own folder at run time (ldd cannot see
# them); they keep that folder, the one Zenith was built against.
plugins=("$libdir"/libddsc0debian/libdds_security_*.so)
[[ -e ${plugins[0]} ]] || { echo "runtime-closure: no DDS Security plug-ins in $libdir/libddsc0debian" >&2; exit 1; }
mkdir -p "$dest$libdir/libddsc0debian"
cp "${plugins[@]}" "$dest$libdir/libddsc0debian/"
objects+=("${plugins[@]}")

# Every library the objects load, as ldd resolves it (name => path), outside PREFIX.
declare -A path_of=()
while read -r name _ path _; do
  [[ $path == /* && $path != "$prefix"/* ]] && path_of[$name]=$path
done < <(ldd "${objects[@]}" 2>/dev/null | grep '=>')
for object in "${objects[@]}"; do
  [[ $object == "$libdir"/* && $object != "$libdir"/libddsc0debian/* ]] &&
    path_of[$(basename "$object")]=$object
done

# Their packages, in one dpkg query (a path may be known to dpkg as /lib/..., /usr/lib/...
# or by its real name, after the /usr merge).
declare -A package_of=()
candidates=()
for path in "${path_of[@]}"; do candidates+=("$path" "/usr$path" "$(readlink -f "$path")"); done
while IFS= read -r line; do
  package_of[${line#*: }]=${line%%: *}
done < <(dpkg -S "${candidates[@]}" 2>/dev/null)

copied=0 bytes=0
for name in "${!path_of[@]}"; do
  path=${path_of[$name]}
  real=$(readlink -f "$path")
  package=${package_of[$path]:-${package_of[/usr$path]:-${package_of[$real]:-}}}
  if [[ -z $package ]]; then
    echo "runtime-closure: $path ($name) belongs to no package" >&2
    exit 1
  fi
  package=${package%%:*}  # libfoo:amd64
  grep -qx "$package" "$base_packages" && continue
  if [[ ! -e "$dest$libdir/$(basename "$real")" ]]; then
    cp "$real" "$dest$libdir/"
    copied=$((copied + 1))
    bytes=$((bytes + $(stat -c %s "$real")))
  fi
  [[ $name != "$(basename "$real")" ]] && ln -sf "$(basename "$real")" "$dest$libdir/$name"
done
if ldd "${objects[@]}" 2>/dev/null | grep -q 'not found'; then
  ldd "${objects[@]}" | grep 'not found' >&2
  exit 1
fi
echo "runtime-closure: $copied libraries, $((bytes / 1048576)) MB, for ${#objects[@]} objects"
