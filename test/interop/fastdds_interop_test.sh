#!/usr/bin/env bash
# Zenith next to a second DDS vendor as ROS 2 users run it: Fast DDS with types made by
# ROS 2's own tools (test/interop/CMakeLists.txt), on loopback, no shared memory.
#   1. a map server and a robot (simulated camera, localizer, calibration) in Zenith's
#      containers; the Fast DDS peer joins late and checks every topic's values, the ROS 2
#      graph, calibration and lifecycle requests, and writes a pose that `zenith echo`
#      reads back;
#   2. a second robot fed by the Fast DDS peer as a ROS 2 camera driver (source: ros2),
#      in five encodings and with bad samples: its poses against the first robot's truth.
# usage: fastdds_interop_test.sh BUILD_DIR SOURCE_DIR
ZENITH_BIN=$1 ZENITH_ROOT=$2
. "$ZENITH_ROOT/test/integration/lib.sh"
peer="$ZENITH_BIN/test/interop/fastdds_peer"
started=$(date +%s%N)
config="$ZENITH_ROOT/config"
cp "$config/maps/demo_warehouse.yaml" "$work/map.yaml"
ids=$(grep -o '{id: [0-9]*' "$work/map.yaml" | grep -o '[0-9]*' | paste -sd, -)
fx=$(grep -o 'data: \[[0-9.]*' "$config/calibration/sim_640x480.yaml" | head -1 | grep -o '[0-9.]*$')

cat >"$work/robot.yaml" <<YAML
container:
  name: interop_robot
  domain_id: $ZENITH_DOMAIN_ID
  dds_config: $config/cyclonedds-loopback.xml
  namespace: bot1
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
      publish_images: true
      image_rate_hz: 2
  - type: zenith::LocalizerComponent
    name: localizer
    parameters:
      calibration: $config/calibration/sim_640x480.yaml
      robot: $config/robots/default.yaml
  - type: zenith::CalibrationComponent
    name: calibration
    parameters:
      output_file: $work/calibration.yaml
YAML
cat >"$work/driven_robot.yaml" <<YAML
container:
  name: interop_driven_robot
  domain_id: $ZENITH_DOMAIN_ID
  dds_config: $config/cyclonedds-loopback.xml
  namespace: bot2
libraries: [zenith_components]
components:
  - type: zenith::CameraComponent
    name: camera
    parameters:
      source: ros2
      ros_input_topic: driver/image_raw
      ros_input_reliable: true
      ros_image_rate_hz: 0
  - type: zenith::LocalizerComponent
    name: localizer
    parameters:
      calibration: $config/calibration/sim_640x480.yaml
      robot: $config/robots/default.yaml
YAML

# 1. The map server and the robot first: the peer joins late.
start_container server "$config/launch/map_server.yaml" ZENITH_MAP_FILE="$work/map.yaml"
start_container robot "$work/robot.yaml"
wait_for 30 "robot localizing" "$zenith" echo /bot1/zenith/pose --count 1 --timeout-s 1
"$zenith" echo /fastdds/zenith/pose --count 3 --timeout-s 90 >"$work/readback.json" 2>&1 &
echo_pid=$!
pids+=("$echo_pid")
"$peer" check "$ZENITH_DOMAIN_ID" bot1 "$ids" "$fx" 5 || fail=1
wait "$echo_pid"
if [ "$(grep -c '"x": 1.25' "$work/readback.json")" -eq 3 ] &&
  grep -q '"child_frame_id": "fastdds_base_link"' "$work/readback.json" &&
  grep -q '"map_version": 42' "$work/readback.json" &&
  grep -q '"landmarks_used": \[530, 1094\]' "$work/readback.json"; then
  pass "zenith echo reads the pose the Fast DDS peer wrote (x, child frame, landmarks, map version)"
else
  failed "zenith echo of the Fast DDS pose"; cat "$work/readback.json"
fi

# 2. A robot fed by a ROS 2 camera driver on Fast DDS.
start_container driven "$work/driven_robot.yaml"
"$peer" driver "$ZENITH_DOMAIN_ID" bot1 bot2 12 || fail=1

stop_container "$driven_pid" TERM driven
stop_container "$robot_pid" TERM robot
stop_container "$server_pid" TERM server
echo "figure: interop test took $(( ($(date +%s%N) - started) / 1000000000 )) s"
finish
