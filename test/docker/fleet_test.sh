#!/usr/bin/env bash
# The containerised fleet test (make docker-test): builds the images (what is cached is
# reused), then runs docker/compose.fleet.yaml with faults, each check a late-joining
# checker container (`zenith fleet check`, `zenith monitor`) with a deadline:
#   1. every robot localizes within 5 mm of the simulator's truth;
#   2. the map server killed and restarted: the same map version served to every robot,
#      and a robot started during the outage localizes once it is back;
#   3. a robot killed and restarted localizes within 3 s of starting;
#   4. a robot cut off the network for 10 s keeps localizing on its cached map and, once
#      reconnected, takes the newer map version published meanwhile (read from its health
#      report: see the known limit at that check);
#   5. a late-joining monitor gets the map and the poses, and so does a late-joining web
#      monitor's page (its state fetched over the fleet network);
#   6. the fleet again with DDS Security (docker/compose.secure.yaml, a keystore made by
#      `zenith security` in the image): every robot localizes, read by a checker in the
#      monitor enclave; a checker without credentials gets nothing, and one in robot2's
#      enclave reads none of robot1's poses.
# Starts a Docker daemon when none answers, and stops only the one it started, and only
# the containers, networks and volumes of its own compose project. Figures and, when a
# check fails, every container's log go to build/docker-test/.
#   usage: test/docker/fleet_test.sh
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$root/build/docker-test
mkdir -p "$out/logs"
rm -f "$out"/logs/*.log
report=$out/report.txt
: >"$report"
project=zenith-fleet-test
image=zenith:fleet-test
export ZENITH_IMAGE=$image
compose=(docker-compose -p "$project" -f "$root/docker/compose.fleet.yaml")
fail=0
started_daemon=""

note() { echo "$*" | tee -a "$report"; }
pass() { echo "ok: $*"; }
failed() { echo "FAIL: $*"; fail=1; }
now_ns() { date +%s%N; }
seconds_since() { awk -v a="$1" -v b="$(now_ns)" 'BEGIN { printf "%.1f", (b - a) / 1e9 }'; }

keep_logs() {
  for service in map_server robot1 robot2 robot3 robot4 web; do
    local id
    id=$("${compose[@]}" ps -q "$service" 2>/dev/null)
    [ -n "$id" ] && docker logs "$id" >"$out/logs/$service.log" 2>&1
  done
  echo "container logs in $out/logs/"
}

cleanup() {
  if [ "$fail" -ne 0 ]; then keep_logs; fi
  "${compose[@]}" --profile late --profile web --profile tools down -v --remove-orphans >/dev/null 2>&1
  if [ -n "$started_daemon" ]; then
    kill "$started_daemon" 2>/dev/null
    for _ in $(seq 100); do kill -0 "$started_daemon" 2>/dev/null || break; sleep 0.1; done
    echo "docker-test: stopped the Docker daemon it started"
  fi
}
trap cleanup EXIT
trap 'fail=1; exit 1' INT TERM

# --- the daemon -------------------------------------------------------------------------
if ! docker info >/dev/null 2>&1; then
  command -v dockerd >/dev/null || { echo "docker-test: no dockerd (tools/setup-debian.sh --docker)"; exit 1; }
  # No overlay mounts and no iptables on these machines: vfs, and no default bridge (the
  # fleet's network is a user-defined one).
  dockerd --storage-driver vfs --iptables=false --bridge=none \
    --pidfile /var/run/zenith-test-dockerd.pid >"$out/logs/dockerd.log" 2>&1 &
  started_daemon=$!
  for _ in $(seq 300); do docker info >/dev/null 2>&1 && break; sleep 0.1; done
  docker info >/dev/null 2>&1 || { echo "docker-test: dockerd did not start"; tail "$out/logs/dockerd.log"; exit 1; }
  echo "docker-test: started a Docker daemon (pid $started_daemon)"
fi

# --- the images -------------------------------------------------------------------------
"$root/docker/base-image.sh" || exit 1
start=$(now_ns)
revision=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
# This test's images from an earlier run: removed once rebuilt (with the layers only they
# used), or the storage driver's full copies of every layer (vfs) fill the disk run by run.
previous_images=$(docker image inspect -f '{{.Id}}' "$image" "$image-build" 2>/dev/null)
for target in build runtime; do
  tag=$image
  [ "$target" = build ] && tag=$image-build
  if ! docker build --network host -f "$root/docker/Dockerfile" --target "$target" \
    --build-arg ZENITH_TEST=0 --build-arg ZENITH_REVISION="$revision" -t "$tag" "$root" \
    >"$out/logs/build-$target.log" 2>&1; then
    echo "docker-test: building the $target image failed:"; tail -n 30 "$out/logs/build-$target.log"
    fail=1; exit 1
  fi
done
current_images=$(docker image inspect -f '{{.Id}}' "$image" "$image-build" 2>/dev/null)
for id in $previous_images; do
  grep -qx "$id" <<<"$current_images" || docker rmi "$id" >/dev/null 2>&1
done
size_mb() { docker image inspect -f '{{.Size}}' "$1" | awk '{ printf "%.0f", $1 / 1e6 }'; }
note "images: built in $(seconds_since "$start") s; runtime $(size_mb "$image") MB, build stage $(size_mb "$image-build") MB"
runtime_mb=$(size_mb "$image")
[ "$runtime_mb" -le 350 ] && pass "runtime image <= 350 MB" || failed "runtime image $runtime_mb MB > 350 MB"
[ "$(docker image inspect -f '{{.Config.User}}' "$image")" = zenith ] &&
  pass "runtime image runs as user zenith" || failed "runtime image user"

# --- the fleet --------------------------------------------------------------------------
test_start=$(now_ns)
"${compose[@]}" --profile late --profile web --profile tools down -v --remove-orphans >/dev/null 2>&1
"${compose[@]}" up -d map_server robot1 robot2 robot3 >"$out/logs/compose-up.log" 2>&1 ||
  { failed "compose up"; cat "$out/logs/compose-up.log"; exit 1; }
id_of() { "${compose[@]}" ps -q "$1"; }
started_ns() { date -d "$(docker inspect -f '{{.State.StartedAt}}' "$(id_of "$1")")" +%s%N; }
check() {  # check SLUG DESCRIPTION ARGS...: a checker container runs `zenith fleet check ARGS`
  local slug=$1 what=$2; shift 2
  if "${compose[@]}" run --rm -T checker zenith fleet check "$@" \
    >"$out/logs/check-$slug.log" 2>&1; then
    pass "$what"; sed 's/^/    /' "$out/logs/check-$slug.log" | grep -v "^    fleet check: [0-9]"
    return 0
  fi
  failed "$what"; cat "$out/logs/check-$slug.log"; return 1
}
# A checker that must be listening before a fault ends (it counts from --since-unix-ns):
# check_start SLUG ARGS... runs it detached and returns once it has joined the domain;
# check_finish SLUG DESCRIPTION waits for its verdict.
check_start() {
  local slug=$1; shift
  local name=$project-check-$slug
  docker rm -f "$name" >/dev/null 2>&1
  "${compose[@]}" run -d -T --name "$name" checker zenith fleet check "$@" >/dev/null 2>&1
  for _ in $(seq 200); do
    docker logs "$name" 2>&1 | grep -q "^fleet check: [0-9]* robots" && break
    sleep 0.1
  done
  sleep 1  # discovery
}
check_finish() {
  local slug=$1 what=$2 name=$project-check-$1 status
  status=$(docker wait "$name")
  docker logs "$name" >"$out/logs/check-$slug.log" 2>&1
  docker rm -f "$name" >/dev/null 2>&1
  if [ "$status" = 0 ]; then
    pass "$what"; sed 's/^/    /' "$out/logs/check-$slug.log" | grep -v "^    fleet check: [0-9]"
    return 0
  fi
  failed "$what"; cat "$out/logs/check-$slug.log"; return 1
}
after() {  # after T0_NS SECONDS_AFTER_T0 T1_NS: seconds from T1 to T0 + SECONDS_AFTER_T0
  awk -v a="$1" -v s="$2" -v b="$3" 'BEGIN { printf "%.2f", (a - b) / 1e9 + s }'
}
first_pose_s() {  # first_pose_s SLUG ROBOT: from that check's log
  sed -n "s/^$2: ok.*first pose \([0-9.]*\) s after the start.*/\1/p" "$out/logs/check-$1.log"
}
status_of() {  # the container's health report (components' states and statuses)
  docker exec "$(id_of "$1")" zenith_container --check-health /tmp/zenith-health 2>&1
}
field() {  # field STATUS REGEX: a number from the localizer's line of a health report
  sed -n "s/^localizer .*$2.*/\1/p" <<<"$1"
}

# 1. Every robot localizes.
check localize "every robot localizes within 5 mm of the truth" \
  --robots robot1,robot2,robot3 --same-map-version --deadline-s 90 --max-error-mm 5
version=$(field "$(status_of robot1)" 'map_version=\([0-9]*\)')
note "fleet: up and checked $(seconds_since "$test_start") s after compose up; map version $version"
for service in map_server robot1; do
  health=$(docker inspect -f '{{.State.Health.Status}}' "$(id_of "$service")")
  for _ in $(seq 40); do [ "$health" = healthy ] && break; sleep 0.5
    health=$(docker inspect -f '{{.State.Health.Status}}' "$(id_of "$service")"); done
  [ "$health" = healthy ] && pass "$service: Docker reports it healthy" || failed "$service health: $health"
done

# 2. The map server killed, a robot started during the outage, the server back.
"${compose[@]}" kill map_server >/dev/null 2>&1
outage_start=$(now_ns)
"${compose[@]}" --profile late up -d --no-deps robot4 >>"$out/logs/compose-up.log" 2>&1
t0=$(now_ns)
check_start map-restart --robots robot1,robot2,robot3,robot4 --map-version "$version" \
  --since-unix-ns "$t0" --deadline-s 60 --poses 15
sleep 2
"${compose[@]}" start map_server >/dev/null 2>&1
back_ns=$(started_ns map_server)
note "map server: outage $(awk -v a="$outage_start" -v b="$back_ns" 'BEGIN { printf "%.1f", (b - a) / 1e9 }') s"
if check_finish map-restart "after the map server's restart: every robot on map version $version, robot4 (started during the outage) too"; then
  note "map server restart: robot4's first pose $(after "$t0" "$(first_pose_s map-restart robot4)" "$back_ns") s after the server started; robots 1-3 never stopped (cached map)"
fi

# 3. A robot killed and restarted.
"${compose[@]}" kill robot2 >/dev/null 2>&1
t0=$(now_ns)
check_start robot-restart --robots robot2 --since-unix-ns "$t0" --poses 15 --deadline-s 30
"${compose[@]}" start robot2 >/dev/null 2>&1
robot2_ns=$(started_ns robot2)
if check_finish robot-restart "robot2 killed and restarted localizes again"; then
  first=$(after "$t0" "$(first_pose_s robot-restart robot2)" "$robot2_ns")
  note "robot restart: robot2's first pose $first s after its container started"
  awk -v f="$first" 'BEGIN { exit !(f <= 3) }' && pass "robot2 localizes within 3 s of starting" ||
    failed "robot2's first pose $first s after starting (more than 3 s)"
fi

# 4. robot1 off the network for 10 s; a newer map published meanwhile.
network=${project//-/}_fleet
docker network inspect "$network" >/dev/null 2>&1 || network=${project}_fleet
poses_before=$(field "$(status_of robot1)" ' poses=\([0-9]*\)')
docker network disconnect "$network" "$(id_of robot1)"
cut_start=$(now_ns)
docker exec "$(id_of map_server)" sh -c 'cp maps/map.yaml maps/map.next &&
  echo "  - {id: 98, type: default, x: 6.0, y: 0.0, z: 2.80, yaw: 0.0}" >>maps/map.next &&
  mv maps/map.next maps/map.yaml'
new_version=$((version + 1))
sleep "$(awk -v a="$cut_start" -v b="$(now_ns)" 'BEGIN { s = 10 - (b - a) / 1e9; print (s > 0 ? s : 0) }')"
status_cut=$(status_of robot1)
docker network connect --ip 172.31.77.11 "$network" "$(id_of robot1)"
cut_s=$(seconds_since "$cut_start")
poses_after=$(field "$status_cut" ' poses=\([0-9]*\)')
cut_version=$(field "$status_cut" 'map_version=\([0-9]*\)')
cut_max=$(field "$status_cut" 'error_vs_truth_max_mm=\([0-9.e+-]*\)')
cut_p50=$(field "$status_cut" 'error_vs_truth_p50_mm=\([0-9.e+-]*\)')
gained=$(( ${poses_after:-0} - ${poses_before:-0} ))
note "network cut: robot1 off for $cut_s s: $gained poses meanwhile on map version $cut_version, error vs truth p50 ${cut_p50:-?} mm, max ${cut_max:-?} mm (since its start)"
# At least 5 poses a second of the cut (15 frames a second are sent, on 2 shared cores).
awk -v g="$gained" -v s="$cut_s" 'BEGIN { exit !(g >= 5 * s) }' &&
  pass "cut off, robot1 kept localizing ($gained poses in $cut_s s)" ||
  { failed "cut off, robot1 made $gained poses"; echo "$status_cut"; }
[ "$cut_version" = "$version" ] && pass "cut off, robot1 stayed on its cached map (version $version)" ||
  failed "cut off, robot1 on map version $cut_version"
awk -v m="${cut_max:-1e9}" 'BEGIN { exit !(m <= 5) }' &&
  pass "cut off, robot1 within 5 mm of the truth" || failed "cut off, robot1 error ${cut_max:-?} mm"
reconnect_ns=$(now_ns)
# Reconnected, robot1 takes the new version from the map server it knew (reliable,
# transient-local, its lease kept): read from its own health report, with a deadline.
reconnected_version=""
for _ in $(seq 60); do
  reconnected_version=$(field "$(status_of robot1)" 'map_version=\([0-9]*\)')
  [ "$reconnected_version" = "$new_version" ] && break
  sleep 0.5
done
if [ "$reconnected_version" = "$new_version" ]; then
  pass "reconnected, robot1 took map version $new_version"
  note "reconnection: robot1 on map version $new_version $(seconds_since "$reconnect_ns") s after it was reconnected"
else
  failed "reconnected, robot1 still on map version ${reconnected_version:-?}"
fi
check reconnect "the rest of the fleet on map version $new_version" \
  --robots robot2,robot3 --map-version "$new_version" --deadline-s 60 --poses 15
# Known limit (Cyclone DDS 0.10): an interface removed and added again (docker network
# disconnect / connect) loses the process's multicast memberships, so participants that
# join later do not discover robot1 until it restarts; those it knew keep talking to it.

# 5. A late-joining monitor.
if "${compose[@]}" run --rm -T checker zenith monitor --namespace robot3 --duration-s 6 \
  --min-poses 30 --max-error-mm 5 --quiet >"$out/logs/check-monitor.log" 2>&1 &&
  grep -q "map version $new_version" "$out/logs/check-monitor.log"; then
  pass "a late-joining monitor gets the map (version $new_version) and robot3's poses"
  sed -n 's/^\(poses\|position error\).*/    &/p' "$out/logs/check-monitor.log"
else
  failed "late-joining monitor"; cat "$out/logs/check-monitor.log"
fi

# 5b. The web monitor joins late too (config/launch/web_monitor.yaml): its page's state,
# fetched over the fleet network by another container (bash's /dev/tcp: the runtime
# image has no HTTP client), shows the new map and robots 2 and 3 within 5 mm of the
# truth (robot1 is not discovered by late joiners: see the known limit above).
"${compose[@]}" --profile web up -d --no-deps web >>"$out/logs/compose-up.log" 2>&1
web_start=$(now_ns)
web_verdict="no answer"
for _ in $(seq 30); do
  "${compose[@]}" run --rm -T checker bash -c 'exec 3<>/dev/tcp/172.31.77.20/8080 &&
    printf "GET /api/state HTTP/1.0\r\nHost: web\r\nConnection: close\r\n\r\n" >&3 && cat <&3' \
    >"$out/logs/check-web.log" 2>&1
  web_verdict=$(python3 - "$out/logs/check-web.log" "$new_version" <<'EOF'
import json, re, sys
text = open(sys.argv[1], encoding="utf-8", errors="replace").read()
# After the status line and the headers (docker-compose's own lines come first, and the
# terminal it passes the stream through may turn CR LF into LF).
response = text[text.find("HTTP/1."):]
end = re.search(r"\r?\n\r?\n", response)
body = response[end.end():] if end else ""
try:
    state = json.loads(body)
except ValueError:
    print("no state yet"); sys.exit()
robots = {r["ns"]: r for r in state.get("robots", [])}
problems = []
version = (state.get("map") or {}).get("version")
if version != int(sys.argv[2]):
    problems.append(f"map version {version}")
for ns in ("robot2", "robot3"):
    r = robots.get(ns)
    if r is None: problems.append(f"{ns} not shown"); continue
    if r.get("stale") or r.get("error_m") is None or r["error_m"] > 0.005:
        problems.append(f"{ns}: stale {r.get('stale')}, error {r.get('error_m')} m")
print("; ".join(problems) if problems else
      "ok " + ", ".join(f"{ns} {robots[ns]['rate_hz']} Hz, {robots[ns]['error_m'] * 1e3:.2f} mm"
                        for ns in ("robot2", "robot3")))
EOF
)
  [[ $web_verdict == ok* ]] && break
  sleep 1
done
if [[ $web_verdict == ok* ]]; then
  pass "a late-joining web monitor serves the map (version $new_version) and robots 2 and 3"
  note "web monitor: page state complete $(seconds_since "$web_start") s after its container started: ${web_verdict#ok }"
else
  failed "web monitor: $web_verdict"; tail -c 2000 "$out/logs/check-web.log"; echo
fi

# 6. The fleet secured.
secure_start=$(now_ns)
"${compose[@]}" --profile late --profile web --profile tools down -v --remove-orphans >/dev/null 2>&1
keystore=$out/keystore
rm -rf "$keystore" && mkdir -p "$keystore" && chmod 0777 "$keystore"
# Made by the image's own user, so the keys are its to read (0600) in every container.
if docker run --rm --network none -v "$keystore:/keystore" "$image" sh -c '
  zenith security create-keystore /keystore >/dev/null &&
  zenith security create-enclave /keystore /fleet/map_server --role map_server --namespace fleet >/dev/null &&
  for r in robot1 robot2 robot3 robot4; do
    zenith security create-enclave /keystore /fleet/$r --role robot >/dev/null || exit 1
  done &&
  zenith security create-enclave /keystore /site/monitor --role monitor >/dev/null &&
  zenith security list /keystore >/dev/null' >"$out/logs/keystore.log" 2>&1; then
  pass "keystore made in the image (map server, four robots, monitor), every enclave checked"
else
  failed "making the keystore"; cat "$out/logs/keystore.log"
fi
secure=(docker-compose -p "$project" -f "$root/docker/compose.fleet.yaml" -f "$root/docker/compose.secure.yaml")
export ZENITH_KEYSTORE=$keystore
"${secure[@]}" up -d map_server robot1 robot2 robot3 >"$out/logs/compose-up-secure.log" 2>&1 ||
  { failed "secured compose up"; cat "$out/logs/compose-up-secure.log"; }
if "${secure[@]}" run --rm -T checker zenith fleet check --robots robot1,robot2,robot3 \
  --same-map-version --deadline-s 90 --max-error-mm 5 >"$out/logs/check-secure.log" 2>&1; then
  pass "secured: every robot localizes within 5 mm, read by the monitor enclave"
  sed 's/^/    /' "$out/logs/check-secure.log" | grep -v "^    fleet check: [0-9]"
  note "secured fleet: up and checked $(seconds_since "$secure_start") s after the open fleet went down"
else
  failed "secured fleet"; cat "$out/logs/check-secure.log"
fi
"${compose[@]}" run --rm -T checker zenith fleet check --robots robot1 --deadline-s 10 \
  >"$out/logs/check-open.log" 2>&1
if [ $? -ne 0 ] && grep -q "map: none received" "$out/logs/check-open.log" &&
  grep -q "(0 poses seen" "$out/logs/check-open.log"; then
  pass "secured: a checker without credentials receives no map and no pose"
else
  failed "a checker without credentials read the secured fleet"; cat "$out/logs/check-open.log"
fi
ZENITH_CHECKER_ENCLAVE=/fleet/robot2 "${secure[@]}" run --rm -T checker zenith fleet check \
  --robots robot1 --deadline-s 10 >"$out/logs/check-robot2.log" 2>&1
if [ $? -ne 0 ] && grep -q "rt/robot1/zenith/pose (the enclave's permissions do not allow it)" \
  "$out/logs/check-robot2.log"; then
  pass "secured: robot2's enclave may not read robot1's poses (refused by its permissions)"
else
  failed "robot2's enclave and robot1's poses"; cat "$out/logs/check-robot2.log"
fi
for service in map_server robot1; do
  for _ in $(seq 40); do
    health=$(docker inspect -f '{{.State.Health.Status}}' "$("${secure[@]}" ps -q "$service")")
    [ "$health" = healthy ] && break; sleep 0.5
  done
  [ "$health" = healthy ] && pass "secured $service: Docker reports it healthy" || failed "secured $service health: $health"
done
unset ZENITH_KEYSTORE

note "fleet test: $(seconds_since "$test_start") s"
[ "$fail" -eq 0 ] && echo "docker-test: all passed" || echo "docker-test: some checks failed"
exit "$fail"
