#!/usr/bin/env bash
# zenith_container: starts the components of a launch file, serves lifecycle commands,
# stops cleanly on SIGINT and SIGTERM; bad launch files are one-line errors.
ZENITH_BIN=$1 ZENITH_ROOT=$2
. "$(dirname "$0")/lib.sh"

cat >"$work/launch.yaml" <<YAML
container: {name: test, domain_id: $ZENITH_DOMAIN_ID, namespace: bot, dds_config: $ZENITH_ROOT/config/cyclonedds-loopback.xml}
libraries: [zenith_components]
components:
  - type: zenith::CameraComponent
    name: camera
    parameters: {source: sim, map: $ZENITH_ROOT/config/maps/demo_warehouse.yaml, frame_rate_hz: 10, repeat: true}
  - type: zenith::LocalizerComponent
    name: localizer
    parameters: {calibration: $ZENITH_ROOT/config/calibration/sim_640x480.yaml, map: $ZENITH_ROOT/config/maps/demo_warehouse.yaml}
YAML
for signal in INT TERM; do
  start_container c "$work/launch.yaml"
  wait_for 20 "SIG$signal run: localizer active" is_state localizer bot active
  "$zenith" echo /bot/zenith/pose --count 3 --timeout-s 10 >"$work/poses" &&
    pass "poses flow" || failed "no poses"
  stop_container "$c_pid" "$signal" container
  grep -q "stopped" "$work/c.log" || failed "no 'stopped' line in the log"
done

start_container c "$work/launch.yaml"
wait_for 20 "lifecycle: localizer active" is_state localizer bot active
"$zenith" lifecycle localizer deactivate --namespace bot | grep -qx "localizer: inactive" &&
  pass "deactivate over DDS" || failed "deactivate over DDS"
"$zenith" lifecycle localizer deactivate --namespace bot >/dev/null 2>&1 &&
  failed "a second deactivate was accepted" || pass "a second deactivate is refused"
"$zenith" lifecycle localizer active --namespace bot | grep -qx "localizer: active" &&
  pass "back to active" || failed "back to active"
"$zenith" lifecycle nobody activate --namespace bot --wait-s 1 >/dev/null 2>&1 &&
  failed "an unknown component answered" || pass "unknown component: no answer, an error"
stop_container "$c_pid" TERM container

# Health: ZENITH_HEALTH_FILE gets a report with every status; --check-health reads it.
health=$work/health
"$container_bin" --check-health "$health" >/dev/null 2>&1 &&
  failed "health: a missing report passed" || pass "health: no report, not healthy"
start_container c "$work/launch.yaml" ZENITH_HEALTH_FILE="$health"
wait_for 20 "health: healthy once started" "$container_bin" --check-health "$health"
"$container_bin" --check-health "$health" | grep -q "^localizer active (launched active): .*poses=[0-9]" &&
  pass "health: the report has each component's state and status" ||
  { failed "health: report lines"; cat "$health"; }
kill -STOP "$c_pid"
sleep 1.2
"$container_bin" --check-health "$health" 1 >/dev/null 2>&1 &&
  failed "health: a stopped process's report passed" || pass "health: a stale report fails"
kill -CONT "$c_pid"
"$zenith" lifecycle localizer deactivate --namespace bot >/dev/null
wait_for 10 "health: unhealthy below the launched state" \
  sh -c "! '$container_bin' --check-health '$health' && grep -q 'localizer inactive' '$health'"
stop_container "$c_pid" TERM container
grep -q "^healthy: false" "$health" && grep -q "camera finalized" "$health" &&
  pass "health: the last report says finalized" || failed "health: last report"
"$container_bin" --check-health "$health" 0 >/dev/null 2>&1; [ $? -eq 2 ] &&
  pass "health: a bad max age is a usage error" || failed "health: max age 0 accepted"

# The map server: the version survives a restart; a replaced map file is served with the
# next version; a corrupt one is reported and the last good map stays served.
mkdir -p "$work/maps"
cp "$ZENITH_ROOT/config/maps/demo_warehouse.yaml" "$work/maps/map.yaml"
server_env=(ZENITH_MAP_FILE="$work/maps/map.yaml" ZENITH_HEALTH_FILE="$work/ms_health")
map_version_is() {  # the served map's version, as a late joiner receives it
  "$zenith" echo /zenith/landmark_map --count 1 --timeout-s 5 | grep -q "\"version\": $1\b"
}
start_container ms "$ZENITH_ROOT/config/launch/map_server.yaml" "${server_env[@]}"
wait_for 20 "map server: version 1 served" map_version_is 1
{ cat "$work/maps/map.yaml"; echo "  - {id: 98, type: default, x: 6.0, y: 0.0, z: 2.80, yaw: 0.0}"; } \
  >"$work/maps/new.yaml"
mv "$work/maps/new.yaml" "$work/maps/map.yaml"
wait_for 10 "map server: a replaced map file is served as version 2" map_version_is 2
stop_container "$ms_pid" TERM map_server
start_container ms "$ZENITH_ROOT/config/launch/map_server.yaml" "${server_env[@]}"
wait_for 20 "map server: after a restart, the same map under the same version" map_version_is 2
cp "$work/maps/map.yaml" "$work/maps/good.yaml"
echo "landmarks: [ {" >"$work/maps/bad.yaml"
mv "$work/maps/bad.yaml" "$work/maps/map.yaml"
wait_for 10 "map server: a corrupt map file is reported" \
  grep -q "still serving version 2" "$work/ms_health"
map_version_is 2 && pass "map server: the last good map is still served" ||
  failed "map server: lost the map on a corrupt file"
stop_container "$ms_pid" TERM map_server
cp "$work/maps/good.yaml" "$work/maps/map.yaml"
start_container ms "$ZENITH_ROOT/config/launch/map_server.yaml" "${server_env[@]}"
wait_for 20 "map server: the good file back after a restart: version 2 still" map_version_is 2
# zenith fleet check: a robot on the served map passes; one that is not there fails, named.
start_container r "$ZENITH_ROOT/config/launch/robot.yaml" ZENITH_ROBOT=bot2 \
  ZENITH_CALIBRATION="$ZENITH_ROOT/config/calibration/sim_800x600_wide.yaml" \
  ZENITH_ROBOT_FILE="$ZENITH_ROOT/config/robots/offset_mount.yaml"
"$zenith" fleet check --robots bot2 --map-version 2 --deadline-s 20 --json "$work/fc.json" \
  >"$work/fc.out" && grep -q '"passed": true' "$work/fc.json" &&
  pass "fleet check: a robot with another camera and mount localizes on map version 2" ||
  { failed "fleet check"; cat "$work/fc.out"; }
"$zenith" fleet check --robots bot2,ghost --deadline-s 2 >"$work/fc.out"; status=$?
[ "$status" -eq 1 ] && grep -q "^ghost: FAIL, .*0 poses seen" "$work/fc.out" &&
  pass "fleet check: a missing robot fails, named" || { failed "fleet check: ghost"; cat "$work/fc.out"; }
stop_container "$r_pid" TERM robot
stop_container "$ms_pid" TERM map_server

# Bad launch files: exit 1, the message names the file and what is wrong.
bad() {  # bad DESCRIPTION EXPECTED_TEXT YAML
  printf '%s\n' "$3" >"$work/bad.yaml"
  "$container_bin" "$work/bad.yaml" >"$work/out" 2>&1; local status=$?
  if [ "$status" -eq 1 ] && grep -q "$2" "$work/out" && [ "$(wc -l <"$work/out")" -le 3 ]; then
    pass "$1"
  else
    failed "$1 (exit $status)"; cat "$work/out"
  fi
}
bad "unknown type" "unknown type 'zenith::Nope'" "libraries: [zenith_components]
components: [{type: zenith::Nope, name: x}]"
bad "bad parameter" "parameter 'frame_rate_hz'" "libraries: [zenith_components]
components: [{type: zenith::CameraComponent, name: c, parameters: {frame_rate_hz: fast}}]"
bad "unknown key" "unknown key 'componets'" "componets: []"
bad "a key that is not a name" "a key must be a name" "? [a, b]
: 1
components: [{type: a, name: b}]"
bad "missing library" "cannot load component library 'nothere'" "libraries: [nothere]
components: [{type: a, name: b}]"
bad "not YAML" "not valid YAML" "components: [ {"
bad "unset variable" "ZENITH_UNSET_VARIABLE is not set" 'container: {namespace: $(env ZENITH_UNSET_VARIABLE)}
components: [{type: a, name: b}]'
bad "stop timeout" "stop_timeout_s: expected seconds in (0, 600], got '0'" "container: {stop_timeout_s: 0}
components: [{type: a, name: b}]"

# Components that misbehave: a worker that dies, a deactivation that never returns.
misbehaving="$ZENITH_BIN/test/libzenith_test_components.so"
cat >"$work/dying.yaml" <<YAML
container: {name: dying, domain_id: $ZENITH_DOMAIN_ID, dds_config: $ZENITH_ROOT/config/cyclonedds-loopback.xml, on_fault: exit}
libraries: [$misbehaving]
components: [{type: zenith::test::DyingWorker, name: worker}]
YAML
timeout 20 "$container_bin" "$work/dying.yaml" >"$work/dying.log" 2>&1; status=$?
[ "$status" -eq 3 ] && grep -q "worker: worker stopped: std::bad_alloc; the container stops (on_fault: exit)" "$work/dying.log" &&
  grep -q "dying: stopped" "$work/dying.log" &&
  pass "on_fault: exit: a dead worker stops the container with status 3, saying why" ||
  { failed "on_fault: exit (status $status)"; cat "$work/dying.log"; }
cat >"$work/stuck.yaml" <<YAML
container: {name: stuck, domain_id: $ZENITH_DOMAIN_ID, dds_config: $ZENITH_ROOT/config/cyclonedds-loopback.xml, stop_timeout_s: 2}
libraries: [$misbehaving]
components: [{type: zenith::test::StuckOnDeactivate, name: stuck}]
YAML
start_container stuck "$work/stuck.yaml"
wait_for 20 "a container with a component that cannot stop is up" grep -q "stuck (active)" "$work/stuck.log"
signalled=$(date +%s%N)
kill -TERM "$stuck_pid"
wait "$stuck_pid"; status=$?
took_ms=$(( ($(date +%s%N) - signalled) / 1000000 ))
[ "$status" -eq 4 ] && [ "$took_ms" -lt 5000 ] && grep -q "did not stop within 2" "$work/stuck.log" &&
  pass "SIGTERM with a blocked component: exit 4 after $took_ms ms (stop_timeout_s 2)" ||
  { failed "blocked stop: status $status after $took_ms ms"; cat "$work/stuck.log"; }
start_container stuck2 "$work/stuck.yaml"
wait_for 20 "and again" grep -q "stuck (active)" "$work/stuck2.log"
kill -TERM "$stuck2_pid"; sleep 0.3; kill -TERM "$stuck2_pid"
wait "$stuck2_pid"; status=$?
[ "$status" -eq 130 ] && pass "a second signal exits at once (status 130)" ||
  failed "second signal: status $status"
finish
