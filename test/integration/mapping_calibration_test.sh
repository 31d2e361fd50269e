#!/usr/bin/env bash
# Mapping from scratch and calibration on request, in separate processes on loopback.
ZENITH_BIN=$1 ZENITH_ROOT=$2
. "$(dirname "$0")/lib.sh"
launch="$ZENITH_ROOT/config/launch"
truth="$ZENITH_ROOT/config/maps/demo_warehouse.yaml"

# 1. Mapping mode from an empty map: two robots with different cameras and mounts drive
#    lanes under the ceiling; their localizers have no map and publish observations; the
#    mapper (active) builds one map, reference landmark 2, each robot's frames through its
#    own camera_info and tf_static. The mapper's own calibration file is neither robot's
#    camera: a mapper that used it would build a wrong map.
cat >"$work/wrong_calibration.yaml" <<YAML
image_width: 640
image_height: 480
camera_matrix: {rows: 3, cols: 3, data: [470, 0, 330, 0, 470, 230, 0, 0, 1]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0.05, 0, 0, 0, 0]}
YAML
cp "$launch/map_server.yaml" "$work/map_server.yaml"
sed -i "s|calibration: .*|calibration: $work/wrong_calibration.yaml|; s|robot: .*|robot: ''|" \
  "$work/map_server.yaml"
sed -i "s|\$(dirname)|$launch|g" "$work/map_server.yaml"
start_container server "$work/map_server.yaml" ZENITH_MAP_FILE="$work/built.yaml" \
  ZENITH_MAPPER_AUTOSTART=active ZENITH_REFERENCE_ID=2 ZENITH_ROBOTS="mapbot mapbot2"
wait_for 20 "mapper in mapping mode" is_state mapper fleet active
robot_launch() {  # robot_launch NAME CALIBRATION ROBOT_FILE
  cat <<YAML
container: {name: $1, domain_id: $ZENITH_DOMAIN_ID, namespace: $1, dds_config: $ZENITH_ROOT/config/cyclonedds-loopback.xml}
libraries: [zenith_components]
components:
  - type: zenith::CameraComponent
    name: camera
    parameters: {source: sim, map: $truth, trajectory: lawnmower, speed_mps: 1.5, frame_rate_hz: 30,
                 calibration: $2, robot: $3, ros_image_rate_hz: 0}
  - type: zenith::LocalizerComponent
    name: localizer
    parameters: {calibration: $2, robot: $3, follow_map_topic: false}
YAML
}
robot_launch mapbot "$ZENITH_ROOT/config/calibration/sim_640x480.yaml" \
  "$ZENITH_ROOT/config/robots/default.yaml" >"$work/robot.yaml"
robot_launch mapbot2 "$ZENITH_ROOT/config/calibration/sim_800x600_wide.yaml" \
  "$ZENITH_ROOT/config/robots/offset_mount.yaml" >"$work/robot2.yaml"
start_container robot "$work/robot.yaml"
start_container robot2 "$work/robot2.yaml"
wait_for 90 "every landmark mapped" \
  sh -c "[ -f '$work/built.yaml' ] && [ \$(grep -c '{id:' '$work/built.yaml') -eq 12 ]"
# Finish mapping: deactivate rebuilds with every frame and writes the file.
wait_for 90 "both robots' loops are done" \
  sh -c "! '$zenith' echo /mapbot/zenith/observations --count 1 --timeout-s 1 &&
         ! '$zenith' echo /mapbot2/zenith/observations --count 1 --timeout-s 1"
"$zenith" echo /fleet/zenith/component_state --count 1 --timeout-s 5 >"$work/mapper_status" 2>&1
grep -q 'robots=2, robots_with_camera_info=2, robots_with_tf_static=2' "$work/mapper_status" &&
  pass "the mapper has each robot's camera_info and tf_static" ||
  { failed "the mapper's robots"; cat "$work/mapper_status"; }
# Honest robots: nothing they see disagrees with the map being built.
grep -q "observations_gated=0" "$work/mapper_status" &&
  pass "no honest observation gated" || { failed "honest observations gated"; cat "$work/mapper_status"; }
"$zenith" lifecycle mapper inactive --namespace fleet >/dev/null && pass "mapping stopped" ||
  failed "mapping did not stop"
"$zenith" map diff "$truth" "$work/built.yaml" >"$work/diff" 2>&1
! grep -q only_in "$work/diff" && pass "the built map has exactly the true landmarks" ||
  { failed "landmarks missing or extra"; grep only_in "$work/diff"; }
largest=$(sed -nE 's/.*largest horizontal difference: ([0-9.]+) mm.*/\1/p' "$work/diff")
awk -v d="${largest:-1e9}" 'BEGIN { exit !(d < 20) }' &&
  pass "built map within 20 mm of the truth (largest ${largest} mm)" ||
  { failed "built map off by ${largest:-?} mm"; cat "$work/diff"; }
[ -f "$work/built.yaml.bak" ] && pass "the previous map file kept as .bak" || failed "no backup"
stop_container "$robot_pid" TERM robot
stop_container "$robot2_pid" TERM robot2
stop_container "$server_pid" TERM server

# 2. Calibration: OpenCV's chessboard samples replayed as a camera; the request collects
#    ten views by itself and finishes.
samples=/usr/share/doc/opencv-doc/examples/data
mkdir "$work/left" && cp "$samples"/left0[1-9].jpg "$samples"/left1[1-4].jpg "$work/left/"
cat >"$work/calibration.yaml" <<YAML
container: {name: cal, domain_id: $ZENITH_DOMAIN_ID, namespace: calbot, dds_config: $ZENITH_ROOT/config/cyclonedds-loopback.xml}
libraries: [zenith_components]
components:
  - type: zenith::CameraComponent
    name: camera
    parameters: {source: files, files: "$work/left/*.jpg", repeat: true, frame_rate_hz: 10}
  - type: zenith::CalibrationComponent
    name: calibration
    parameters: {output_file: $work/calibration_out.yaml, min_interval_s: 0.05}
YAML
start_container cal "$work/calibration.yaml"
wait_for 20 "calibration component active" is_state calibration calbot active
"$zenith" calibration start --namespace calbot --pattern hexagon >"$work/bad.json" 2>&1 &&
  failed "a bad pattern was accepted" ||
  { grep -q 'expected chessboard, circles or acircles' "$work/bad.json" &&
      pass "malformed request: an error result that says why" || { failed "bad request"; cat "$work/bad.json"; }; }
"$zenith" calibration finish --namespace calbot >"$work/bad2.json" 2>&1 &&
  failed "finish without a session was accepted" || pass "finish without a session: refused"
"$zenith" calibration start --namespace calbot --pattern chessboard --rows 6 --cols 9 \
  --square-m 0.025 --views 12 --fix-aspect --k3 --wait-result --timeout-s 60 >"$work/result.json" &&
  pass "calibration request -> result" || { failed "calibration"; cat "$work/result.json"; }
rms=$(tail -1 "$work/result.json" | sed -nE 's/.*"rms_px": ([0-9.]+).*/\1/p')
awk -v r="${rms:-9}" 'BEGIN { exit !(r > 0.2 && r < 0.6) }' &&
  pass "RMS ${rms} px on OpenCV's samples" || failed "RMS ${rms:-?} px"
grep -q "rms_reprojection_error_px" "$work/calibration_out.yaml" && pass "calibration file written" ||
  failed "no calibration file"
is_state calibration calbot active && pass "still running after the bad requests" ||
  failed "calibration component not active"
stop_container "$cal_pid" TERM cal
finish
