#!/usr/bin/env bash
# The demo: a simulated robot drives a loop under a simulated ceiling; camera, localizer,
# mapper and calibration run in one zenith_container over real DDS (loopback), and
# `zenith monitor` follows the robot from another process like any client. Writes the
# trajectory figure, the summary and the logs to BUILD_DIR/demo/.
#   usage: tools/demo.sh [BUILD_DIR]      (default build/release)
#          zenith-demo PREFIX             (installed, as in the container image; output
#                                         in ./demo)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-$root/build/release}" && pwd)"
if [[ -x $build/bin/zenith ]]; then  # an installed prefix
  zenith="$build/bin/zenith"
  zenith_container="$build/bin/zenith_container"
  config="$build/share/zenith/config"
  out="$PWD/demo"
else
  zenith="$build/tools/zenith"
  zenith_container="$build/components/container/zenith_container"
  config="$root/config"
  out="$build/demo"
fi
mkdir -p "$out"
cp "$config/maps/demo_warehouse.yaml" "$out/map.yaml"
export ZENITH_DEMO_DIR="$out"
export ZENITH_DOMAIN_ID="${ZENITH_DOMAIN_ID:-0}"

"$zenith_container" "$config/launch/demo.yaml" >"$out/container.log" 2>&1 &
container=$!
trap 'kill -INT $container 2>/dev/null || true' EXIT
start_ticks=$(awk '{print $14 + $15}' "/proc/$container/stat")

echo "demo: one loop under config/maps/demo_warehouse.yaml (about 40 s); output in $out"
status=0
"$zenith" monitor --namespace robot1 --dds-config "$config/cyclonedds-loopback.xml" \
  --plot "$out/trajectory" --json "$out/summary.json" --max-error-mm 10 --min-poses 100 ||
  status=$?

# The container's cost over the run, read before it stops.
if [[ -r /proc/$container/status ]]; then
  ticks=$(awk '{print $14 + $15}' "/proc/$container/stat")
  hz=$(getconf CLK_TCK)
  rss_kb=$(awk '/^VmHWM/ {print $2}' "/proc/$container/status")
  poses=$(sed -E 's/.*"poses": ([0-9]+).*/\1/' "$out/summary.json")
  awk -v t="$((ticks - start_ticks))" -v hz="$hz" -v rss="$rss_kb" -v n="$poses" 'BEGIN {
    printf "container: peak resident memory %.1f MB, CPU %.2f s for %d poses (%.2f ms per frame, all components)\n",
      rss / 1024, t / hz, n, (n > 0 ? 1000 * t / hz / n : 0) }' | tee -a "$out/summary.txt"
fi
kill -INT "$container"
wait "$container" || status=$?
trap - EXIT
echo "demo: container log in $out/container.log"
exit $status
