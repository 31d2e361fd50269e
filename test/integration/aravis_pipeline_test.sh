#!/usr/bin/env bash
# The real acquisition path end to end: a GigE Vision camera on 127.0.0.1 (Aravis's fake
# camera rendering the simulated ceiling) -> GVSP -> CameraComponent (source aravis) ->
# LocalizerComponent -> poses in another process; the camera killed and restarted.
ZENITH_BIN=$1 ZENITH_ROOT=$2
. "$(dirname "$0")/lib.sh"
map="$ZENITH_ROOT/config/maps/demo_warehouse.yaml"
fake="$ZENITH_BIN/test/fake_ceiling_camera"
start_camera() {
  "$fake" ZEN03 "$map" 1.6 1.4 0.3 >"$work/fake.log" 2>&1 &
  camera_pid=$!
  pids+=("$camera_pid")
}
start_camera
cat >"$work/robot.yaml" <<YAML
container: {name: gige, domain_id: $ZENITH_DOMAIN_ID, namespace: gige, dds_config: $ZENITH_ROOT/config/cyclonedds-loopback.xml}
libraries: [zenith_components]
components:
  - type: zenith::CameraComponent
    name: camera
    parameters: {source: aravis, camera: ZEN03, camera_config: $work/camera.yaml}
  - type: zenith::LocalizerComponent
    name: localizer
    parameters: {calibration: $ZENITH_ROOT/test/data/calibration/fake_gv_512.yaml, map: $map,
                 robot: $ZENITH_ROOT/config/robots/default.yaml}
YAML
printf 'aravis: {pixel_format: Mono8, frame_rate_hz: 20, packet_size: 8192, frame_timeout_s: 0.5}\n' >"$work/camera.yaml"
wait_for 20 "fake camera up" grep -q "fake ceiling camera" "$work/fake.log"
start_container robot "$work/robot.yaml"
wait_for 30 "camera component streaming" is_state camera gige active
"$zenith" echo /gige/zenith/pose --count 10 --timeout-s 20 >"$work/poses" &&
  pass "poses from GVSP frames" || { failed "no poses"; cat "$work/robot.log"; }
awk -F'"x": ' 'NF > 1 { split($2, a, ","); x = a[1]; split($0, b, "\"y\": "); split(b[2], c, ",");
  if ((x - 1.6)^2 + (c[1] - 1.4)^2 > 0.005^2) bad++ } END { exit bad > 0 }' "$work/poses" &&
  pass "every pose within 5 mm of where the camera is" || { failed "poses off"; head -3 "$work/poses"; }

# Kill the camera mid-stream, start it again: acquisition resumes within 3 s.
kill -KILL "$camera_pid"; wait "$camera_pid" 2>/dev/null
wait_for 5 "poses stop while the camera is gone" \
  sh -c "! '$zenith' echo /gige/zenith/pose --count 1 --timeout-s 1"
start_camera
restarted=$(date +%s%N)
"$zenith" echo /gige/zenith/pose --count 1 --timeout-s 15 >/dev/null
resumed_ms=$(( ($(date +%s%N) - restarted) / 1000000 ))
[ "$resumed_ms" -lt 3000 ] && pass "localizing again ${resumed_ms} ms after the camera came back" ||
  failed "resumed only after ${resumed_ms} ms"
stop_container "$robot_pid" TERM robot
kill -TERM "$camera_pid"
finish
