#!/usr/bin/env bash
# The pipeline end to end in separate processes on loopback: a map server process, a
# robot process (simulated camera -> localizer), and subscribers (zenith monitor, echo).
ZENITH_BIN=$1 ZENITH_ROOT=$2
. "$(dirname "$0")/lib.sh"
launch="$ZENITH_ROOT/config/launch"
cp "$ZENITH_ROOT/config/maps/demo_warehouse.yaml" "$work/map.yaml"

# 1. Map server first; the robot joins later and must get the map (transient-local).
start_container server "$launch/map_server.yaml" ZENITH_MAP_FILE="$work/map.yaml"
wait_for 20 "map server serving" is_state mapper fleet inactive
"$zenith" echo /zenith/landmark_map --count 1 --timeout-s 10 >"$work/map.json" &&
  grep -q '"id": 84' "$work/map.json" && pass "a late subscriber gets the map" ||
  failed "a late subscriber did not get the map"

# 2. Robot: simulated camera -> localizer (map from DDS); the monitor in a third process.
start_container robot "$launch/robot.yaml" ZENITH_ROBOT=bot1 ZENITH_FRAME_RATE_HZ=30
"$zenith" monitor --namespace bot1 --duration-s 8 --quiet --json "$work/summary.json" \
  --plot "$work/track" --min-poses 150 --max-error-mm 5 >"$work/monitor.out" 2>&1 &&
  pass "poses received in another process within the localization bounds" ||
  { failed "monitor"; cat "$work/monitor.out"; }
cat "$work/monitor.out" | sed 's/^/  /'
grep -q '"map_version": 1' "$work/summary.json" || failed "poses do not carry the served map version"
# The trajectory figure, one drawing as SVG and PNG: the 12 landmarks and the legend's
# square in their blue, the estimate's red path.
python3 - "$work/track" <<'PY' && pass "trajectory figure as SVG and PNG" || failed "trajectory figure"
import struct, sys
png = open(sys.argv[1] + ".png", "rb").read()
assert png[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", png[16:24]) == (900, 700), png[:24]
svg = open(sys.argv[1] + ".svg").read()
blue, red = "rgb(12.156863%,46.666667%,70.588235%)", "rgb(83.921569%,15.294118%,15.686275%)"
assert svg.count(blue) == 13 and red in svg, (svg.count(blue), red in svg)
PY
"$zenith" echo /bot1/pose --count 2 --timeout-s 5 | grep -q '"covariance"' &&
  pass "ROS 2 PoseWithCovarianceStamped on /bot1/pose" || failed "no ROS 2 pose"
"$zenith" echo /bot1/tf --count 1 --timeout-s 5 | grep -q '"child_frame_id": "base_link"' &&
  pass "tf map -> base_link on /bot1/tf" || failed "no tf"
"$zenith" echo /bot1/zenith/observations --count 1 --timeout-s 5 | grep -q '"dots"' &&
  pass "observations published" || failed "no observations"
"$zenith" topics --wait-s 1 >"$work/topics"
grep -q "^rt/bot1/zenith/pose  zenith_msgs::msg::dds_::Pose_" "$work/topics" &&
  grep -q "^rt/zenith/landmark_map  zenith_msgs::msg::dds_::LandmarkMap_" "$work/topics" &&
  pass "zenith topics lists topics and types" || { failed "zenith topics"; cat "$work/topics"; }

# 3. The map server killed with SIGKILL and restarted serves the same map; the robot
#    keeps localizing throughout.
stop_container "$server_pid" KILL server
start_container server "$launch/map_server.yaml" ZENITH_MAP_FILE="$work/map.yaml"
"$zenith" echo /zenith/landmark_map --count 1 --timeout-s 20 >"$work/map2.json" &&
  [ "$(grep -o '"id": [0-9]*' "$work/map2.json")" = "$(grep -o '"id": [0-9]*' "$work/map.json")" ] &&
  pass "restarted map server serves the same map" || failed "map after restart differs"
"$zenith" echo /bot1/zenith/pose --count 5 --timeout-s 5 >/dev/null &&
  pass "robot kept localizing" || failed "robot stopped localizing"

stop_container "$robot_pid" TERM robot
stop_container "$server_pid" TERM server
finish
