#!/usr/bin/env bash
# The soak (make soak): the whole pipeline in one container at 100 frames a second for
# MINUTES (default 30), with `zenith monitor` attached all along, the map file republished
# every minute (a new version each time) and a calibration session started and cancelled
# every five. Every 5 minutes: the container's and the monitor's RSS, the pose rate and
# the latency p99 (from a 20 s monitor window). At the end: the slope of each one's
# anonymous resident memory (RssAnon: heap, arenas, stacks; what a leak grows) after a
# warm-up that holds one of each periodic event (7 minutes: map republished, calibration
# session), least squares over samples every 10 s; fails when either grows by more than
# MAX_KB_PER_MIN (default 16) or the pose rate falls below 95 Hz. The RSS slope (with the
# pages of the libraries' code, paged in once when first run) is reported beside it.
#
# The container runs with a smaller Cyclone receive buffer (64 KiB, in chunks of 32 KiB,
# instead of 1 MiB in 128 KiB): Cyclone fills a receive buffer from the front with what
# arrives and replaces it when full, so the container's memory is a sawtooth as tall as
# the buffer. At the soak's traffic (discovery and acknowledgements from the monitors)
# the default one fills at about 10 kB a minute: a rise for 100 minutes, longer than the
# soak, that a slope cannot tell from a leak. The small one fills and is replaced every
# few minutes; test/soak/churn.sh checks the default one bounded.
#   usage: test/soak/soak.sh BUILD_DIR SOURCE_DIR [MINUTES] [MAX_KB_PER_MIN]
ZENITH_BIN=$1 ZENITH_ROOT=$2 minutes=${3:-30} max_kb_per_min=${4:-16}
. "$ZENITH_ROOT/test/integration/lib.sh"
. "$ZENITH_ROOT/test/soak/pipeline.sh"
sed 's|</Domain>|<Sizing><ReceiveBufferSize>64KiB</ReceiveBufferSize><ReceiveBufferChunkSize>32KiB</ReceiveBufferChunkSize></Sizing></Domain>|' \
  "$ZENITH_ROOT/config/cyclonedds-loopback.xml" >"$work/cyclonedds-soak.xml"
start_pipeline "$work/cyclonedds-soak.xml"
seconds=$((minutes * 60))
"$zenith" monitor --namespace soak --duration-s "$seconds" --quiet --json "$work/monitor.json" \
  >"$work/monitor.out" 2>&1 &
monitor_pid=$!
pids+=("$monitor_pid")
start=$(date +%s)
: >"$work/rss"
echo "soak: $minutes min at 100 frames/s; t_min container_rss_kb monitor_rss_kb rate_hz latency_p99_ms"
next_map=60 next_calibration=300 next_report=0
while (( $(date +%s) - start < seconds )); do
  t=$(( $(date +%s) - start ))
  echo "$t $(rss_kb "$soak_pid") $(rss_kb "$monitor_pid") $(anon_kb "$soak_pid") $(anon_kb "$monitor_pid")" >>"$work/rss"
  if (( t >= next_map )); then  # the map republished: a new version, same landmarks
    cp "$work/map.yaml" "$work/map.next" && echo "# republished at $t s" >>"$work/map.next" &&
      mv "$work/map.next" "$work/map.yaml"
    next_map=$((next_map + 60))
  fi
  if (( t >= next_calibration )); then
    calibration_session
    next_calibration=$((next_calibration + 300))
  fi
  if (( t >= next_report )); then
    "$zenith" monitor --namespace soak --duration-s 20 --quiet --json "$work/window.json" >/dev/null 2>&1
    rate=$(grep -o '"rate_hz": [0-9.]*' "$work/window.json" | grep -o '[0-9.]*$')
    p99=$(grep -o '"latency_p99_ms": [0-9.]*' "$work/window.json" | grep -o '[0-9.]*$')
    echo "figure: soak t $((t / 60)) min: container $(rss_kb "$soak_pid") kB, monitor $(rss_kb "$monitor_pid") kB, pose rate ${rate:-?} Hz, latency p99 ${p99:-?} ms" | tee -a "$work/windows"
    awk -v r="${rate:-0}" 'BEGIN { exit !(r >= 95) }' || failed "pose rate ${rate:-?} Hz below 95 Hz"
    next_report=$((next_report + 300))
  fi
  sleep 10
done
wait "$monitor_pid"
warm_up_s=420
slope() {  # slope COLUMN: kB a minute after the warm-up, least squares
  awk -v c="$1" -v w="$warm_up_s" '$1 >= w && $c != "" { n++; sx += $1; sy += $c; sxx += $1 * $1; sxy += $1 * $c }
    END { if (n < 3) { print "nan"; exit } printf "%.1f", 60 * (n * sxy - sx * sy) / (n * sxx - sx * sx) }' "$work/rss"
}
container_slope=$(slope 4) monitor_slope=$(slope 5)
first=$(awk -v w="$warm_up_s" '$1 >= w {print $2; exit}' "$work/rss") last=$(tail -1 "$work/rss" | awk '{print $2}')
echo "figure: soak: container RSS $first kB after warm-up, $last kB at the end, RSS slope $(slope 2) kB/min, anonymous $container_slope kB/min; monitor RSS slope $(slope 3) kB/min, anonymous $monitor_slope kB/min"
grep -h "^poses\|^latency" "$work/monitor.out" | sed 's/^/figure: soak monitor (whole run): /'
for which in container monitor; do
  s=${which}_slope
  awk -v s="${!s}" -v m="$max_kb_per_min" 'BEGIN { exit !(s == s + 0 && s <= m) }' &&
    pass "$which anonymous memory slope ${!s} kB/min <= $max_kb_per_min" ||
    failed "$which anonymous memory grows ${!s} kB/min (bound $max_kb_per_min)"
done
stop_container "$soak_pid" TERM soak
finish
