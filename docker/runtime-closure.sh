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

owner() {  # the package that holds a file (paths differ by the /usr merge)
  local p=$1
  dpkg -S "$p" 2>/dev/null || dpkg -S "/usr$p" 2>/dev/null || dpkg -S "$(readlink -f "$p")" 2>/dev/null ||
    echo "?: $p"
}

mapfile -t objects < <(find "$prefix/bin" "$prefix/lib" -type f \( -perm -u+x -o -name '*.so*' \) \
  -exec sh -c 'head -c 4 "$1" | grep -q ELF' _ {} \; -print)
# Cyclone loads its security plug-ins by name at run time (ldd cannot see them).
for plugin in "$libdir"/libdds_security_*.so; do
  [[ -e $plugin ]] && objects+=("$plugin")
done

declare -A done_paths=()
copied=0 bytes=0
copy() {  # copies a library (the real file and the name it was found by)
  local path=$1 real name
  real=$(readlink -f "$path")
  name=$(basename "$path")
  [[ -n ${done_paths[$name]:-} ]] && return
  done_paths[$name]=1
  if [[ ! -e "$dest$libdir/$(basename "$real")" ]]; then
    cp "$real" "$dest$libdir/"
    copied=$((copied + 1))
    bytes=$((bytes + $(stat -c %s "$real")))
  fi
  [[ $name != "$(basename "$real")" ]] && ln -sf "$(basename "$real")" "$dest$libdir/$name"
  return 0
}

for object in "${objects[@]}"; do
  [[ $object == "$libdir"/* ]] && copy "$object"
  while read -r name _ path _; do
    [[ $path == /* ]] || continue
    [[ $path == "$prefix"/* ]] && continue
    package=$(owner "$path" | cut -d: -f1)
    if [[ $package == "?" ]]; then
      echo "runtime-closure: $path ($name, needed by $object) belongs to no package" >&2
      exit 1
    fi
    grep -qx "$package" "$base_packages" && continue
    copy "$path"
  done < <(ldd "$object" | grep '=>')
done
if ldd "${objects[@]}" 2>/dev/null | grep -q 'not found'; then
  ldd "${objects[@]}" | grep 'not found' >&2
  exit 1
fi
echo "runtime-closure: $copied libraries, $((bytes / 1048576)) MB, for ${#objects[@]} objects"
