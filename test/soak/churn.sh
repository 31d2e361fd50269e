#!/usr/bin/env bash
# The churn (make soak, after the soak): what operators' tools cost a robot that runs for
# weeks. Against the soak's pipeline with the product's DDS configuration (Cyclone's
# default receive buffer of 1 MiB), transient participants come and go (`zenith echo`, one
# pose each; every tenth a calibration session started and cancelled as well). Their
# discovery fills the receive buffer from the front; when it is full Cyclone replaces it
# and frees the old one, and anonymous memory drops by most of a buffer. The churn runs
# until that drop, then twice as many participants again, and passes when memory stays
# within one buffer (plus MARGIN_KB) of its lowest after the drop: the growth is the
# buffer's, bounded, and not a leak. It fails too when no buffer is replaced.
#   usage: test/soak/churn.sh BUILD_DIR SOURCE_DIR [MAX_PARTICIPANTS] [MARGIN_KB]
ZENITH_BIN=$1 ZENITH_ROOT=$2 max_participants=${3:-1500} margin_kb=${4:-64}
. "$ZENITH_ROOT/test/integration/lib.sh"
. "$ZENITH_ROOT/test/soak/pipeline.sh"
buffer_kb=1024 drop_kb=512
start_pipeline "$ZENITH_ROOT/config/cyclonedds-loopback.xml"
one_participant() {
  "$zenith" echo /soak/zenith/pose --count 1 --timeout-s 2 >/dev/null 2>&1
  (($1 % 10 == 0)) && calibration_session
  return 0
}
start_kb=$(anon_kb "$soak_pid") previous_kb=$start_kb peak_kb=$start_kb replaced_at=0
for ((i = 1; i <= max_participants && replaced_at == 0; i++)); do
  one_participant "$i"
  now_kb=$(anon_kb "$soak_pid")
  ((now_kb > peak_kb)) && peak_kb=$now_kb
  ((previous_kb - now_kb >= drop_kb)) && replaced_at=$i
  previous_kb=$now_kb
done
if ((replaced_at == 0)); then
  failed "no receive buffer replaced in $max_participants participants (anonymous $start_kb -> $previous_kb kB)"
  stop_container "$soak_pid" TERM soak
  finish
fi
echo "figure: churn: anonymous $start_kb kB at the start, $peak_kb kB at most; a receive buffer replaced after $replaced_at participants (down to $previous_kb kB)"
low_kb=$previous_kb high_kb=$previous_kb drops=0
for ((i = 1; i <= 2 * replaced_at; i++)); do
  one_participant "$i"
  now_kb=$(anon_kb "$soak_pid")
  ((previous_kb - now_kb >= drop_kb)) && drops=$((drops + 1))
  ((now_kb < low_kb)) && low_kb=$now_kb
  ((now_kb > high_kb)) && high_kb=$now_kb
  previous_kb=$now_kb
done
echo "figure: churn: $((2 * replaced_at)) participants more: anonymous $low_kb to $high_kb kB, $now_kb kB at the end, $drops buffers more replaced"
((high_kb <= low_kb + buffer_kb + margin_kb)) &&
  pass "anonymous memory within one receive buffer: $high_kb kB <= $low_kb + $buffer_kb + $margin_kb kB" ||
  failed "anonymous memory $high_kb kB, more than one receive buffer above its low, $low_kb + $buffer_kb + $margin_kb kB"
stop_container "$soak_pid" TERM soak
finish
