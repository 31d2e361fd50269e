# The soak's pipeline in one container (sourced after test/integration/lib.sh): the
# camera simulating the demo warehouse at 100 frames a second (images at 2 Hz), the
# localizer, the calibration component and an inactive mapper, in namespace "soak".
#   start_pipeline DDS_CONFIG: starts it (pid in $soak_pid) and waits for a pose.
start_pipeline() {
  local config="$ZENITH_ROOT/config"
  cp "$config/maps/demo_warehouse.yaml" "$work/map.yaml"
  cat >"$work/soak.yaml" <<YAML
container: {name: soak, domain_id: $ZENITH_DOMAIN_ID, dds_config: $1, namespace: soak}
libraries: [zenith_components]
components:
  - type: zenith::MapperComponent
    name: mapper
    autostart: inactive
    parameters: {map_file: $work/map.yaml, calibration: $config/calibration/sim_640x480.yaml, robot: $config/robots/default.yaml}
  - type: zenith::CameraComponent
    name: camera
    parameters: {source: sim, map: $config/maps/demo_warehouse.yaml, calibration: $config/calibration/sim_640x480.yaml,
                 robot: $config/robots/default.yaml, trajectory: loop, speed_mps: 0.5, frame_rate_hz: 100,
                 repeat: true, publish_images: true, image_rate_hz: 2}
  - type: zenith::LocalizerComponent
    name: localizer
    parameters: {calibration: $config/calibration/sim_640x480.yaml, robot: $config/robots/default.yaml}
  - type: zenith::CalibrationComponent
    name: calibration
    parameters: {output_file: $work/calibration.yaml}
YAML
  start_container soak "$work/soak.yaml"
  wait_for 30 "pipeline localizing" "$zenith" echo /soak/zenith/pose --count 1 --timeout-s 1
}

rss_kb() { awk '/^VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null; }
anon_kb() { awk '/^RssAnon/ {print $2}' "/proc/$1/status" 2>/dev/null; }

# A calibration session started and cancelled from the command line (two participants).
calibration_session() {
  "$zenith" calibration start --namespace soak --pattern chessboard --rows 6 --cols 9 \
    --square-m 0.025 --views 0 >/dev/null 2>&1
  "$zenith" calibration cancel --namespace soak >/dev/null 2>&1
}
