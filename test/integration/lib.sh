# Helpers for the multi-process tests: each test gets its own DDS domain and folder, waits
# on conditions with deadlines (never bare sleeps), and leaves no process behind.
# Sourced with: ZENITH_BIN (build tree) and ZENITH_ROOT (source tree) set.
set -u
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
# A DDS domain no other running test holds (test/support/test_domain.hpp): an exclusive
# lock on /tmp/zenith-test-domains/<d>.lock, held by this shell (and the processes it
# starts) until they end. Cyclone maps domain d to ports 7400 + 250 d: 1 to 229.
lease_domain() {
  mkdir -p /tmp/zenith-test-domains
  local i d
  for ((i = 0; i < 229; i++)); do
    d=$(( 1 + ($$ + i) % 229 ))
    exec {domain_lock_fd}<>"/tmp/zenith-test-domains/$d.lock" || continue
    if flock -n "$domain_lock_fd"; then echo "$d" >&"$domain_lock_fd"; ZENITH_DOMAIN_ID=$d; return 0; fi
    exec {domain_lock_fd}>&-
  done
  echo "no free test domain in /tmp/zenith-test-domains" >&2; exit 1
}
lease_domain
export ZENITH_DOMAIN_ID
export CYCLONEDDS_URI="file://$ZENITH_ROOT/config/cyclonedds-loopback.xml"
zenith="$ZENITH_BIN/tools/zenith"
container_bin="$ZENITH_BIN/components/container/zenith_container"
fail=0

pass() { echo "ok: $*"; }
failed() { echo "FAIL: $*"; fail=1; }

# wait_for SECONDS DESCRIPTION COMMAND...: polls COMMAND until it succeeds.
wait_for() {
  local seconds=$1 what=$2; shift 2
  local end=$(( $(date +%s%N) + seconds * 1000000000 ))
  while (( $(date +%s%N) < end )); do
    if "$@" >/dev/null 2>&1; then pass "$what"; return 0; fi
    sleep 0.1
  done
  failed "$what (not within ${seconds} s)"; return 1
}

# start_container NAME LAUNCH [ENV=VALUE...]: runs a container in the background; its pid in
# ${NAME}_pid, its log in $work/NAME.log.
start_container() {
  local name=$1 launch=$2; shift 2
  env "$@" "$container_bin" "$launch" >"$work/$name.log" 2>&1 &
  local pid=$!
  pids+=("$pid")
  printf -v "${name}_pid" '%s' "$pid"
}

# stop_container PID SIGNAL NAME: sends the signal and waits up to 10 s for a clean exit.
stop_container() {
  local pid=$1 signal=$2 name=$3
  kill "-$signal" "$pid" 2>/dev/null
  local end=$(( $(date +%s) + 10 ))
  while kill -0 "$pid" 2>/dev/null && (( $(date +%s) < end )); do sleep 0.05; done
  if kill -0 "$pid" 2>/dev/null; then failed "$name did not stop on SIG$signal"; return 1; fi
  wait "$pid"; local status=$?
  if [ "$signal" != KILL ]; then
    [ "$status" -eq 0 ] && pass "$name stopped cleanly on SIG$signal" ||
      { failed "$name exited $status on SIG$signal"; cat "$work/$name.log"; }
  fi
}

is_state() {  # is_state COMPONENT NAMESPACE STATE: the component answers in that state
  "$zenith" lifecycle "$1" "$3" --namespace "$2" --wait-s 2 | grep -qx "$1: $3"
}

finish() {
  [ "$fail" -eq 0 ] && echo "all passed" || echo "some checks failed"
  exit "$fail"
}
