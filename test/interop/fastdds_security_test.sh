#!/usr/bin/env bash
# DDS Security across vendors and keystore makers, on loopback:
#   1. a keystore made by `zenith security`: secured Zenith containers (Cyclone DDS) and a
#      Fast DDS participant configured as rmw_fastrtps configures a secured ROS 2 node, in
#      enclaves made with --dds fastdds. The Fast DDS monitor reads the robot's poses and
#      may not write the map; a Fast DDS robot's poses reach Zenith's tools; no credentials
#      or another CA get nothing.
#   2. a keystore made the way `ros2 security` makes it (sros2_keystore.sh): Zenith
#      containers run in its enclaves, and Fast DDS nodes in four of its enclaves read the
#      robot exactly when the robot's GUID prefix is the lower (Cyclone DDS cannot answer a
#      handshake Fast DDS 2.9 begins, cyclonedds#701), as `zenith security list` predicts;
#      then the robot in an enclave `zenith security` adds to that keystore (it begins
#      every handshake): all four read it.
# usage: fastdds_security_test.sh BUILD_DIR SOURCE_DIR
ZENITH_BIN=$1 ZENITH_ROOT=$2
. "$ZENITH_ROOT/test/integration/lib.sh"
peer="$ZENITH_BIN/test/interop/fastdds_peer"
sros2="$ZENITH_ROOT/test/interop/sros2_keystore.sh"
launch="$ZENITH_ROOT/config/launch"
cp "$ZENITH_ROOT/config/maps/demo_warehouse.yaml" "$work/map.yaml"
pose_type=zenith_msgs::msg::dds_::Pose_
in_enclave() {  # in_enclave KEYSTORE ENCLAVE COMMAND...: COMMAND secured (Enforce) in that enclave
  local keystore=$1 enclave=$2; shift 2
  ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE=$keystore \
    ROS_SECURITY_ENCLAVE=$enclave "$@"
}
sec_env() { echo ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE=$1 ROS_SECURITY_ENCLAVE=$2; }
received() { grep -o "poses received on rt/$1/zenith/pose: [0-9]*" "$2" | grep -o '[0-9]*$'; }

# --- 1. Zenith's keystore, Fast DDS as a secured ROS 2 node --------------------------------
ks="$work/keystore"
"$zenith" security create-keystore "$ks" >/dev/null &&
  "$zenith" security create-enclave "$ks" /fleet/map_server --role map_server --namespace fleet >/dev/null &&
  "$zenith" security create-enclave "$ks" /fleet/robot1 --role robot >/dev/null &&
  "$zenith" security create-enclave "$ks" /fleet/fastbot --role robot --dds fastdds >/dev/null &&
  "$zenith" security create-enclave "$ks" /site/monitor --role monitor >/dev/null &&
  "$zenith" security create-enclave "$ks" /site/fastdds_monitor --role monitor --dds fastdds >/dev/null &&
  "$zenith" security create-keystore "$work/other" >/dev/null &&
  "$zenith" security create-enclave "$work/other" /site/monitor --role monitor --dds fastdds >/dev/null ||
  failed "keystores"

start_container server "$launch/map_server.yaml" ZENITH_MAP_FILE="$work/map.yaml" $(sec_env "$ks" /fleet/map_server)
start_container robot "$launch/robot.yaml" ZENITH_ROBOT=robot1 $(sec_env "$ks" /fleet/robot1)
wait_for 30 "secured Zenith robot localizing" \
  in_enclave "$ks" /site/monitor "$zenith" echo /robot1/zenith/pose --type $pose_type --count 1 --timeout-s 2

in_enclave "$ks" /site/fastdds_monitor "$peer" secure "$ZENITH_DOMAIN_ID" robot1 - 6 >"$work/monitor.out" 2>&1
n=$(received robot1 "$work/monitor.out")
[ "${n:-0}" -ge 20 ] && pass "Fast DDS in a Zenith-made monitor enclave reads robot1's poses ($n in 6 s)" ||
  { failed "Fast DDS monitor: ${n:-no} poses"; cat "$work/monitor.out"; }
grep -q "map writer on rt/zenith/landmark_map: refused" "$work/monitor.out" &&
  pass "Fast DDS refuses the monitor enclave a writer of the map" || failed "Fast DDS monitor could write the map"

in_enclave "$ks" /site/monitor "$zenith" echo /fastbot/zenith/pose --type $pose_type --count 3 --timeout-s 30 \
  >"$work/fastbot_poses.json" 2>&1 &
echo_pid=$!
pids+=("$echo_pid")
in_enclave "$ks" /fleet/fastbot "$peer" secure "$ZENITH_DOMAIN_ID" robot1 fastbot 8 >"$work/fastbot.out" 2>&1
wait "$echo_pid"
[ "$(grep -c '"child_frame_id": "fastdds_secure_base_link"' "$work/fastbot_poses.json")" -eq 3 ] &&
  pass "zenith echo (Cyclone, monitor enclave) reads the poses of a Fast DDS robot enclave" ||
  { failed "the Fast DDS robot's poses"; cat "$work/fastbot_poses.json" "$work/fastbot.out"; }
[ "$(received robot1 "$work/fastbot.out")" = 0 ] &&
  grep -q "pose writer on rt/fastbot/zenith/pose: created" "$work/fastbot.out" &&
  pass "the Fast DDS robot enclave writes its own namespace and reads nothing of robot1's" ||
  { failed "the Fast DDS robot enclave's permissions"; cat "$work/fastbot.out"; }

"$peer" secure "$ZENITH_DOMAIN_ID" robot1 - 5 >"$work/open.out" 2>&1
[ "$(received robot1 "$work/open.out")" = 0 ] && pass "Fast DDS without credentials: no pose" ||
  failed "an unsecured Fast DDS participant received poses"
in_enclave "$work/other" /site/monitor "$peer" secure "$ZENITH_DOMAIN_ID" robot1 - 5 >"$work/other.out" 2>&1
[ "$(received robot1 "$work/other.out")" = 0 ] && pass "Fast DDS with another CA's certificate: no pose" ||
  failed "a Fast DDS participant of another CA received poses"

stop_container "$robot_pid" TERM robot
stop_container "$server_pid" TERM server

# --- 2. A keystore as ROS 2 makes it ----------------------------------------------------------
rk="$work/ros2_keystore"
# (The names fix the GUID prefixes: robot_a's, 9929..., lies between fastdds4's and the
# other three's, so both outcomes are seen.)
fastdds_enclaves="/talker_listener/fastdds1 /talker_listener/fastdds2 /talker_listener/fastdds3 /talker_listener/fastdds4"
"$sros2" create_keystore "$rk" "$ZENITH_DOMAIN_ID" &&
  for enclave in /talker_listener/map_server /talker_listener/robot_a $fastdds_enclaves; do
    "$sros2" create_enclave "$rk" "$enclave" "$ZENITH_DOMAIN_ID" || exit 1
  done && "$zenith" security create-enclave "$rk" /site/monitor --role monitor >/dev/null &&
  pass "ROS 2-made keystore; zenith security adds a monitor enclave to it" || failed "the ROS 2-made keystore"
"$zenith" security list "$rk" >"$work/ros2_list" &&
  [ "$(grep -c '"problems": \[\]' "$work/ros2_list")" -eq 7 ] &&
  pass "zenith security list: the ROS 2-made keystore's seven enclaves check out" ||
  { failed "zenith security list on the ROS 2-made keystore"; cat "$work/ros2_list"; }
prefix() { grep "\"enclave\": \"$1\"" "$2" | grep -o '"guid_prefix": "[0-9a-f]*"' | grep -o '[0-9a-f]\{12\}'; }

# robot_reads ROBOT_ENCLAVE: the robot in that enclave, each Fast DDS enclave reading it;
# prints "expected/observed" per Fast DDS enclave, 1 = poses received.
robot_reads() {
  start_container robot2 "$launch/robot.yaml" ZENITH_ROBOT=robot1 $(sec_env "$rk" "$1")
  wait_for 30 "the robot in $1 localizes (read in a Zenith-made enclave)" \
    in_enclave "$rk" /site/monitor "$zenith" echo /robot1/zenith/pose --type $pose_type --count 1 --timeout-s 2
  local robot_prefix
  robot_prefix=$(prefix "$1" "$work/ros2_list")
  for fe in $fastdds_enclaves; do  # 8 s: on a loaded machine a handshake has taken over 4 s
    in_enclave "$rk" "$fe" "$peer" secure "$ZENITH_DOMAIN_ID" robot1 - 8 >"$work/ros2_fastdds.out" 2>&1
    local n expected=0 fe_prefix
    n=$(received robot1 "$work/ros2_fastdds.out")
    fe_prefix=$(prefix "$fe" "$work/ros2_list")
    [[ "$robot_prefix" < "$fe_prefix" ]] && expected=1
    echo "$fe $robot_prefix $fe_prefix expected $expected received ${n:-none}"
    grep -q "map writer on rt/zenith/landmark_map: created" "$work/ros2_fastdds.out" ||
      failed "$fe: sros2's default policy allows every rt/ topic, but the map writer was refused"
  done
  stop_container "$robot2_pid" TERM robot2
}
start_container server2 "$launch/map_server.yaml" ZENITH_MAP_FILE="$work/map.yaml" $(sec_env "$rk" /talker_listener/map_server)
robot_reads /talker_listener/robot_a >"$work/reads_ros2_made"
cat "$work/reads_ros2_made"
agree=$(awk '$1 ~ "^/" && (($5 == 1) == ($7 > 0)) {n++} END {print n + 0}' "$work/reads_ros2_made")
works=$(awk '$1 ~ "^/" && $7 > 0 {n++} END {print n + 0}' "$work/reads_ros2_made")
echo "figure: robot in a ROS 2-made enclave: $works of 4 Fast DDS enclaves authenticate"
[ "$agree" -eq 4 ] &&
  pass "ROS 2-made enclaves on both sides: Fast DDS reads the robot exactly when the robot's GUID prefix is the lower ($works of 4)" ||
  failed "which pairs authenticate does not follow the GUID prefixes"
"$zenith" security create-enclave "$rk" /fleet/robot1 --role robot >/dev/null
"$zenith" security list "$rk" >"$work/ros2_list"
robot_reads /fleet/robot1 >"$work/reads_zenith_made"
cat "$work/reads_zenith_made"
works=$(awk '$1 ~ "^/" && $7 >= 10 {n++} END {print n + 0}' "$work/reads_zenith_made")
[ "$works" -eq 4 ] &&
  pass "the robot in a Zenith-made enclave of the ROS 2-made keystore: all 4 Fast DDS enclaves read it" ||
  failed "robot in a Zenith-made enclave: $works of 4 Fast DDS enclaves read it"

stop_container "$server2_pid" TERM server2
finish
