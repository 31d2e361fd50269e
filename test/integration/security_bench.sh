#!/usr/bin/env bash
# What DDS Security costs, secured against unsecured in the same run (`make bench`):
#   - frame -> pose latency at a monitor in another process (p50, p99) and the robot
#     process's CPU per frame, over SECONDS;
#   - discovery of a fleet of five participants (map server, two robots, a monitor, an
#     operator): from start until the monitor has both robots' poses and the operator an
#     answer from a robot.
# usage: security_bench.sh BUILD_DIR SOURCE_DIR [SECONDS]
ZENITH_BIN=$1 ZENITH_ROOT=$2 seconds=${3:-10}
. "$ZENITH_ROOT/test/integration/lib.sh"
launch="$ZENITH_ROOT/config/launch"
cp "$ZENITH_ROOT/config/maps/demo_warehouse.yaml" "$work/map.yaml"
ks="$work/keystore"
"$zenith" security create-keystore "$ks" >/dev/null
"$zenith" security create-enclave "$ks" /fleet/map_server --role map_server --namespace fleet >/dev/null
for e in robot1 robot2; do "$zenith" security create-enclave "$ks" /fleet/$e --role robot >/dev/null; done
"$zenith" security create-enclave "$ks" /site/monitor --role monitor >/dev/null
"$zenith" security create-enclave "$ks" /site/operator --role operator >/dev/null
tick=$(getconf CLK_TCK)
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }

for mode in unsecured secured; do
  sec() { [ $mode = secured ] && echo ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce \
    ROS_SECURITY_KEYSTORE=$ks ROS_SECURITY_ENCLAVE=$1; }
  # Discovery of five participants.
  start=$(now_ms)
  start_container server "$launch/map_server.yaml" ZENITH_MAP_FILE="$work/map.yaml" $(sec /fleet/map_server)
  start_container robot "$launch/robot.yaml" ZENITH_ROBOT=robot1 ZENITH_FRAME_RATE_HZ=30 $(sec /fleet/robot1)
  start_container robot2 "$launch/robot.yaml" ZENITH_ROBOT=robot2 ZENITH_FRAME_RATE_HZ=10 $(sec /fleet/robot2)
  env $(sec /site/monitor) "$zenith" echo /robot1/zenith/pose --count 1 --timeout-s 60 >/dev/null &&
    env $(sec /site/monitor) "$zenith" echo /robot2/zenith/pose --count 1 --timeout-s 60 >/dev/null &&
    env $(sec /site/operator) "$zenith" lifecycle localizer active --namespace robot2 --wait-s 30 >/dev/null ||
    failed "$mode: the fleet did not come up"
  discovery_ms=$(( $(now_ms) - start ))
  stop_container "$robot2_pid" TERM robot2 >/dev/null
  # Latency and CPU over the window.
  before=$(awk '{print $14 + $15}' "/proc/$robot_pid/stat")
  env $(sec /site/monitor) "$zenith" monitor --namespace robot1 --duration-s "$seconds" --quiet \
    --json "$work/$mode.json" >/dev/null 2>&1 || failed "$mode: monitor"
  cpu_ticks=$(( $(awk '{print $14 + $15}' "/proc/$robot_pid/stat") - before ))
  python3 - "$work/$mode.json" "$cpu_ticks" "$tick" "$seconds" "$mode" "$discovery_ms" >>"$work/figures" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
ticks, tick, seconds, mode, discovery = int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), sys.argv[5], int(sys.argv[6])
frames = max(1, j["poses"])
print(f"{mode} {j['latency_p50_ms']:.2f} {j['latency_p99_ms']:.2f} {1000.0 * ticks / tick / frames:.2f} {discovery} {j['poses']}")
PY
  stop_container "$robot_pid" TERM robot >/dev/null
  stop_container "$server_pid" TERM server >/dev/null
done
python3 - "$work/figures" <<'PY'
import sys
rows = {r.split()[0]: r.split()[1:] for r in open(sys.argv[1])}
for mode, (p50, p99, cpu, discovery, poses) in rows.items():
    print(f"figure: {mode}: latency frame -> pose at the monitor p50 {p50} ms, p99 {p99} ms; robot CPU {cpu} ms per frame ({poses} poses); five participants discovered in {int(discovery) / 1000:.1f} s")
o, s = rows["unsecured"], rows["secured"]
print(f"figure: secured / unsecured: latency p99 {float(s[1]) / float(o[1]):.2f} x (target <= 1.5), CPU per frame {float(s[2]) / float(o[2]):.2f} x, discovery {int(s[3]) / int(o[3]):.2f} x")
PY
finish
