#!/usr/bin/env bash
# DDS Security with real processes on loopback: a keystore made by `zenith security`, a
# secured map server and robot, and participants that must not get in (no credentials,
# another CA) or must not be obeyed (a monitor's commands, a robot serving a map).
ZENITH_BIN=$1 ZENITH_ROOT=$2
. "$(dirname "$0")/lib.sh"
launch="$ZENITH_ROOT/config/launch"
cp "$ZENITH_ROOT/config/maps/demo_warehouse.yaml" "$work/map.yaml"
ks="$work/keystore"
pose_type=zenith_msgs::msg::dds_::Pose_

"$zenith" security create-keystore "$ks" >/dev/null &&
  "$zenith" security create-enclave "$ks" /fleet/map_server --role map_server --namespace fleet >/dev/null &&
  "$zenith" security create-enclave "$ks" /fleet/robot1 --role robot >/dev/null &&
  "$zenith" security create-enclave "$ks" /fleet/robot2 --role robot >/dev/null &&
  "$zenith" security create-enclave "$ks" /site/monitor --role monitor >/dev/null &&
  "$zenith" security create-enclave "$ks" /site/operator --role operator >/dev/null &&
  pass "keystore with five enclaves" || failed "keystore"
"$zenith" security create-keystore "$work/other" >/dev/null &&
  "$zenith" security create-enclave "$work/other" /site/monitor --role monitor >/dev/null
"$zenith" security list "$ks" >"$work/list" && [ "$(grep -c '"problems": \[\]' "$work/list")" -eq 5 ] &&
  pass "zenith security list: five enclaves, no problem" || { failed "security list"; cat "$work/list"; }

secure() {  # secure KEYSTORE ENCLAVE COMMAND...: runs COMMAND in that enclave, Enforce
  local keystore=$1 enclave=$2; shift 2
  ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE=$keystore \
    ROS_SECURITY_ENCLAVE=$enclave "$@"
}
sec_env() { echo ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE=$ks ROS_SECURITY_ENCLAVE=$1; }

# 1. A secured fleet: the robot localizes with the map server's map (both secured).
start_container server "$launch/map_server.yaml" ZENITH_MAP_FILE="$work/map.yaml" $(sec_env /fleet/map_server)
start_container robot "$launch/robot.yaml" ZENITH_ROBOT=robot1 $(sec_env /fleet/robot1)
wait_for 30 "secured: the monitor reads robot1's poses (the robot has the secured map)" \
  secure "$ks" /site/monitor "$zenith" echo /robot1/zenith/pose --type $pose_type --count 3 --timeout-s 2

# 2. Who must not get in.
"$zenith" echo /robot1/zenith/pose --type $pose_type --count 1 --timeout-s 5 >"$work/open.out" 2>&1 &&
  failed "a participant without credentials received a pose" ||
  pass "no credentials: no pose received"
secure "$work/other" /site/monitor "$zenith" echo /robot1/zenith/pose --type $pose_type --count 1 \
  --timeout-s 5 >"$work/other.out" 2>&1 &&
  failed "a participant of another CA received a pose" ||
  pass "another CA's certificate: no pose received"

# 3. Who must not be obeyed: a monitor's lifecycle command cannot even be written; the
#    operator's is obeyed.
secure "$ks" /site/monitor "$zenith" lifecycle localizer inactive --namespace robot1 --wait-s 3 \
  >"$work/monitor_cmd.out" 2>&1 && failed "the monitor's command was accepted" ||
  { grep -qi "not allowed by security" "$work/monitor_cmd.out" && pass "a monitor cannot send commands: $(head -c 160 "$work/monitor_cmd.out")" ||
      { failed "the monitor's refusal does not say why"; cat "$work/monitor_cmd.out"; }; }
secure "$ks" /fleet/robot2 "$zenith" lifecycle localizer inactive --namespace robot1 --wait-s 3 \
  >"$work/robot2_cmd.out" 2>&1 && failed "robot2's enclave commanded robot1" ||
  { grep -qi "rt/robot1/zenith/lifecycle.*not allowed by security" "$work/robot2_cmd.out" &&
      pass "another robot's enclave cannot command robot1" ||
      { failed "robot2's refusal"; cat "$work/robot2_cmd.out"; }; }
secure "$ks" /site/monitor "$zenith" echo /robot1/zenith/component_state --count 4 --timeout-s 5 |
  grep '"component_name": "localizer"' | grep -q '"state": "active"' &&
  pass "robot1's localizer still active after the refused commands" ||
  failed "robot1's localizer is not active"
secure "$ks" /site/operator "$zenith" lifecycle localizer inactive --namespace robot1 --wait-s 5 \
  | grep -qx "localizer: inactive" && pass "the operator deactivates robot1's localizer" ||
  failed "the operator's command"
secure "$ks" /site/operator "$zenith" lifecycle localizer active --namespace robot1 --wait-s 5 \
  | grep -qx "localizer: active" && pass "and activates it again" || failed "reactivation"

# 3b. The web monitor, secured. In the monitor's enclave it finds robot1 by discovery and
#     shows its poses; its buttons (even with --allow-commands) cannot command, and say why.
#     In the operator's enclave they do.
web_port() {  # web_port LOG: the port a monitor started with --port 0 listens on
  sed -nE 's|.*web monitor on http://127.0.0.1:([0-9]+)/.*|\1|p' "$1" | head -1
}
serving() { test -n "$(web_port "$1")"; }
web_lifecycle() {  # web_lifecycle PORT TRANSITION: POST to the page's lifecycle endpoint
  curl -s -w ' %{http_code}' -X POST -H 'Content-Type: application/json' \
    -d "{\"ns\": \"robot1\", \"component\": \"localizer\", \"transition\": \"$2\"}" \
    "http://127.0.0.1:$1/api/lifecycle"
}
env $(sec_env /site/monitor) "$zenith" monitor --web --port 0 --allow-commands >"$work/web_monitor.log" 2>&1 &
web_monitor_pid=$!
pids+=($web_monitor_pid)
wait_for 20 "secured web monitor (monitor enclave) is serving" serving "$work/web_monitor.log"
port=$(web_port "$work/web_monitor.log")
wait_for 30 "the secured web monitor shows robot1's poses" \
  sh -c "curl -sf http://127.0.0.1:$port/api/state | grep -q '\"ns\":\"robot1\",\"stamp_ns\"'"
web_lifecycle "$port" deactivate >"$work/web_cmd.out" 2>&1
grep -qi "not allowed by security.* 504$" "$work/web_cmd.out" &&
  pass "the monitor enclave's page cannot command: $(head -c 160 "$work/web_cmd.out")" ||
  { failed "the monitor enclave's page command"; cat "$work/web_cmd.out"; }
env $(sec_env /site/operator) "$zenith" monitor --web --port 0 --allow-commands >"$work/web_operator.log" 2>&1 &
web_operator_pid=$!
pids+=($web_operator_pid)
wait_for 20 "secured web monitor (operator enclave) is serving" serving "$work/web_operator.log"
port=$(web_port "$work/web_operator.log")
web_lifecycle "$port" deactivate | grep -q '"success":true,"state":"inactive".* 200$' &&
  web_lifecycle "$port" activate | grep -q '"success":true,"state":"active".* 200$' &&
  pass "the operator enclave's page deactivates and activates robot1's localizer" ||
  failed "the operator enclave's page commands"
kill -INT "$web_monitor_pid" "$web_operator_pid"
wait "$web_monitor_pid" "$web_operator_pid" && pass "both web monitors stop cleanly on SIGINT" ||
  failed "a web monitor did not stop cleanly"

# 4. A robot's enclave serving a map: its mapper cannot publish rt/zenith/landmark_map.
start_container rogue "$launch/map_server.yaml" ZENITH_MAP_FILE="$work/map.yaml" $(sec_env /fleet/robot2)
wait_for 20 "a map server in a robot's enclave fails to start, saying why" \
  grep -qi "landmark_map.*not allowed by security\|not allowed by security" "$work/rogue.log"
kill -TERM "$rogue_pid" 2>/dev/null
wait "$rogue_pid" && failed "the rogue map server exited 0" || pass "the rogue map server exited non-zero"

# 5. Bad keystores: each a clear error, never an open start (Enforce).
expect_error() {  # expect_error WHAT PATTERN ENV...
  local what=$1 pattern=$2; shift 2
  env "$@" "$zenith" echo /robot1/zenith/pose --type $pose_type --count 1 --timeout-s 2 \
    >"$work/bad.out" 2>&1 && { failed "$what: started"; return; }
  grep -q -- "$pattern" "$work/bad.out" && pass "$what: $(grep -o -- "$pattern.*" "$work/bad.out" | head -c 140)" ||
    { failed "$what: no clear error"; cat "$work/bad.out"; }
}
on="ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce"
expect_error "no keystore" "ROS_SECURITY_KEYSTORE: not set" $on
expect_error "no such enclave" "/site/nobody.*missing" $on ROS_SECURITY_KEYSTORE="$ks" ROS_SECURITY_ENCLAVE=/site/nobody
cp -r "$ks" "$work/broken"
cp "$ks/enclaves/fleet/robot2/key.pem" "$work/broken/enclaves/site/monitor/key.pem"
expect_error "another enclave's key" "key.pem: not the key of" $on ROS_SECURITY_KEYSTORE="$work/broken" ROS_SECURITY_ENCLAVE=/site/monitor
sed -i 's/DENY/ALLOW/' "$work/broken/enclaves/fleet/robot1/permissions.p7s"
expect_error "tampered permissions" "permissions.p7s: signature not valid" $on ROS_SECURITY_KEYSTORE="$work/broken" ROS_SECURITY_ENCLAVE=/fleet/robot1
expect_error "a strategy that is none" "expected Enforce or Permissive" ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Lenient

# 6. On the wire: a map server and a robot in a network namespace of this test's own
#    (nothing else on its loopback), captured with a raw socket. Unsecured, pose samples
#    and topic names are there in clear; secured, neither is.
wire() {  # wire SECURE(0|1): the capture's counts, from discovery on, with a pose reader
  unshare -rn bash -c '
    ip link set lo up
    sec=""
    [ "$1" = 1 ] && sec="ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE=$2"
    python3 "$6" 8 base_link rt/robot1/zenith/pose >"$7" &
    capture=$!
    sleep 0.5
    env $sec ROS_SECURITY_ENCLAVE=/fleet/map_server ZENITH_MAP_FILE="$3" "$4" "$5/map_server.yaml" >/dev/null 2>&1 &
    env $sec ROS_SECURITY_ENCLAVE=/fleet/robot1 ZENITH_ROBOT=robot1 "$4" "$5/robot.yaml" >/dev/null 2>&1 &
    env $sec ROS_SECURITY_ENCLAVE=/site/monitor "$8" echo /robot1/zenith/pose --count 60 --timeout-s 7 >"$7.poses" 2>&1
    wait $capture
    kill $(jobs -p) 2>/dev/null; wait' _ "$1" "$ks" "$work/map.yaml" "$container_bin" "$launch" \
    "$ZENITH_ROOT/test/integration/capture_loopback.py" "$2" "$zenith"
}
if unshare -rn true 2>/dev/null; then
  wire 0 "$work/wire_open"
  wire 1 "$work/wire_secure"
  count() { awk -v k="$1" '$1 == k {print $2}' "$2"; }
  echo "figure: unsecured: $(tr '\n' ' ' <"$work/wire_open"); secured: $(tr '\n' ' ' <"$work/wire_secure")"
  [ "$(count base_link "$work/wire_open")" -gt 10 ] && [ "$(count rt/robot1/zenith/pose "$work/wire_open")" -gt 0 ] &&
    pass "unsecured: pose samples and topic names in clear on the wire" ||
    failed "unsecured capture does not show the poses (the capture does not work)"
  [ "$(grep -c '"x":' "$work/wire_secure.poses")" -ge 30 ] && [ "$(count base_link "$work/wire_secure")" -eq 0 ] &&
    [ "$(count rt/robot1/zenith/pose "$work/wire_secure")" -eq 0 ] &&
    pass "secured: the monitor received $(grep -c '"x":' "$work/wire_secure.poses") poses, none of them (nor a topic name) in clear on the wire" ||
    failed "secured capture shows plaintext"

else  # inside a container build, say: user namespaces are not allowed there
  echo "skipped: the wire capture needs user namespaces (unshare -rn), not available here"
fi

stop_container "$robot_pid" TERM robot
stop_container "$server_pid" TERM server
finish
