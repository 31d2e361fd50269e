#!/usr/bin/env bash
# zenith_container: starts the components of a launch file, serves lifecycle commands,
# stops cleanly on SIGINT and SIGTERM; bad launch files are one-line errors.
ZENITH_BIN=$1 ZENITH_ROOT=$2 DOMAIN_BASE=20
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
bad "missing library" "cannot load component library 'nothere'" "libraries: [nothere]
components: [{type: a, name: b}]"
bad "not YAML" "not valid YAML" "components: [ {"
bad "unset variable" "ZENITH_UNSET_VARIABLE is not set" 'container: {namespace: $(env ZENITH_UNSET_VARIABLE)}
components: [{type: a, name: b}]'
finish
