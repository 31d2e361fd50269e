#!/usr/bin/env bash
# camera/image_raw at several rates: how many images Fast DDS readers lose (default socket
# buffers and 4 MB), and what publishing them costs the camera (its thread's CPU time per
# image_raw + camera_info, from the camera's status). Part of `make bench`.
# usage: image_rates.sh BUILD_DIR SOURCE_DIR [SECONDS]
ZENITH_BIN=$1 ZENITH_ROOT=$2 seconds=${3:-10}
. "$ZENITH_ROOT/test/integration/lib.sh"
config="$ZENITH_ROOT/config"
for rate in 2 5 10 30; do
  cat >"$work/camera.yaml" <<YAML
container:
  name: image_rates
  domain_id: $ZENITH_DOMAIN_ID
  dds_config: $config/cyclonedds-loopback.xml
  namespace: bench
libraries: [zenith_components]
components:
  - type: zenith::CameraComponent
    name: camera
    parameters:
      source: sim
      map: $config/maps/demo_warehouse.yaml
      calibration: $config/calibration/sim_640x480.yaml
      robot: $config/robots/default.yaml
      frame_rate_hz: 30
      repeat: true
      ros_image_rate_hz: $rate
YAML
  start_container camera "$work/camera.yaml"
  "$ZENITH_BIN/test/interop/fastdds_peer" images "$ZENITH_DOMAIN_ID" bench "$rate" "$seconds" ||
    failed "no images at $rate Hz"
  status=$("$zenith" echo /bench/zenith/component_state --count 1 --timeout-s 5)
  cpu_ms=$(grep -o '([0-9.]* ms CPU each)' <<<"$status" | grep -o '[0-9.]*' | head -1)
  [ -n "$cpu_ms" ] || { failed "no CPU figure in the camera's status"; echo "$status"; }
  awk -v c="${cpu_ms:-0}" -v r="$rate" 'BEGIN {
    printf "figure: %s Hz: publishing costs the camera %.2f ms CPU per image (%.1f %% of a core)\n",
      r, c, c * r / 10 }'
  stop_container "$camera_pid" TERM camera >/dev/null
done
finish
