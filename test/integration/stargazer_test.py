#!/usr/bin/env python3
"""The StarGazer drop-in, driven as robot software drives a StarGazer.

A client written from STARGAZER_SERIAL.md alone (it shares no code with the emulator)
opens the emulator's serial line and checks:
  - result frames field by field against the simulator's truth (a robot standing at
    waypoints), ANGLE's sign and wrap, Z, records nearest the optical axis first, the
    rate, DeadZone when no landmark is in view;
  - every command and read of the table with its exact answer and timing bounds;
  - bytes one at a time, many frames in one write, malformed and over-long frames (the
    component keeps running), a client closing and reopening, no reader for 60 s;
  - the single_id dialect with map building, on the real-device code path (termios on a
    pty pair the test makes), and BaudRate applied after SetEnd;
  - `zenith stargazer`, the emulator next to a running robot, fed over DDS.
Figures (round trip, frame-to-wire latency, CPU, rate) are printed as "figure:" lines.

usage: stargazer_test.py BUILD_DIR SOURCE_DIR
"""
import array
import fcntl
import json
import math
import os
import re
import select
import signal
import statistics
import struct
import subprocess
import sys
import tempfile
import termios
import time
import tty

BUILD, SOURCE = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(SOURCE, "test/support"))
from zenith_testing import join_test_domain  # noqa: E402
CONTAINER = os.path.join(BUILD, "components/container/zenith_container")
ZENITH = os.path.join(BUILD, "tools/zenith")
CONFIG = os.path.join(SOURCE, "config")
MAP = os.path.join(CONFIG, "maps/demo_warehouse.yaml")
CALIBRATION = os.path.join(CONFIG, "calibration/sim_640x480.yaml")
ROBOT = os.path.join(CONFIG, "robots/default.yaml")


DOMAIN = join_test_domain(CONFIG)
WORK = tempfile.mkdtemp(prefix="stargazer_test.")
CAMERA_HEIGHT_M = 0.30  # config/robots/default.yaml: camera 0.3 m up, axes as the base's

# Tolerances: the localizer's planar error is well under 1 mm here; these leave room for
# the worst frame of a run without hiding a unit, sign or frame mistake (1 cm, 1 degree).
TOLERANCE_XY_CM = 0.5
TOLERANCE_ANGLE_DEG = 0.3
TOLERANCE_Z_CM = 1.0

failures = []
processes = []


def ok(what):
    print("ok: " + what, flush=True)


def check(condition, what):
    if condition:
        ok(what)
    else:
        print("FAIL: " + what, flush=True)
        failures.append(what)
    return condition


def figure(text):
    print("figure: " + text, flush=True)


# --- the map and the truth, from the spec's formulas ----------------------------------

def load_map(path):
    """The demo map's landmarks: {id: (x, y, z, yaw)} (one flow mapping per line)."""
    landmarks = {}
    for line in open(path):
        m = re.search(r"\{id:\s*(\d+),.*x:\s*([-\d.]+), y:\s*([-\d.]+), z:\s*([-\d.]+), "
                      r"yaw:\s*([-\d.]+)\}", line)
        if m:
            landmarks[int(m.group(1))] = tuple(float(m.group(i)) for i in range(2, 6))
    return landmarks


LANDMARKS = load_map(MAP)


def wrap_deg(a):
    a = math.fmod(a, 360.0)
    if a <= -180.0:
        a += 360.0
    if a > 180.0:
        a -= 360.0
    return a


def expected_record(waypoint, landmark_id, reference=None, angle_sign=-1.0):
    """(ANGLE, X, Y, Z) of a record: the sensor (camera) at the waypoint, relative to the
    record's landmark or to `reference` (an id), per "Mapping Zenith's pose"."""
    x_s, y_s, yaw_s_deg = waypoint
    frame_id = reference if reference is not None else landmark_id
    x_f, y_f, _, yaw_f = LANDMARKS[frame_id]
    dx, dy = x_s - x_f, y_s - y_f
    c, s = math.cos(-yaw_f), math.sin(-yaw_f)
    theta = wrap_deg(yaw_s_deg - math.degrees(yaw_f))
    z_l = LANDMARKS[landmark_id][2]
    return (wrap_deg(angle_sign * theta), 100 * (c * dx - s * dy), 100 * (s * dx + c * dy),
            100 * (z_l - CAMERA_HEIGHT_M))


def off_axis(waypoint, landmark_id):
    x, y, z, _ = LANDMARKS[landmark_id]
    return math.atan2(math.hypot(x - waypoint[0], y - waypoint[1]), z - CAMERA_HEIGHT_M)


SIGNED = re.compile(r"^[+-](0|[1-9]\d*)\.\d\d$")
UNSIGNED = re.compile(r"^(0|[1-9]\d*)\.\d\d$")


def parse_result(frame, dialect):
    """A result frame -> (lead, [(id, angle, x, y, z)]); raises ValueError when it does not
    follow the format (numbers with two decimals, explicit signs, no padding)."""
    if not (frame.startswith(b"~^") and frame.endswith(b"`")):
        raise ValueError("not a result frame")
    body = frame[2:-1].decode("ascii")
    lead, fields = body[0], body[1:].split("|")
    if dialect == "two_id":
        if lead not in "12Z":
            raise ValueError("two_id lead %r" % lead)
        count = 1 if lead == "Z" else int(lead)
    else:
        if lead not in "IFZ":
            raise ValueError("single_id lead %r" % lead)
        count = 1
    if len(fields) != 5 * count:
        raise ValueError("%d fields for %d records" % (len(fields), count))
    records = []
    for k in range(count):
        ident, angle, x, y, z = fields[5 * k:5 * k + 5]
        if not re.match(r"^[1-9]\d*$", ident):
            raise ValueError("ID %r" % ident)
        for value in (angle, x, y):
            if not SIGNED.match(value) or value == "-0.00":
                raise ValueError("signed number %r" % value)
        if not UNSIGNED.match(z):
            raise ValueError("Z %r" % z)
        records.append((int(ident), float(angle), float(x), float(y), float(z)))
    return lead, records


def record_error(record, waypoint, reference=None):
    """The worst field error of a record against a waypoint's truth, in tolerance units."""
    ident, angle, x, y, z = record
    if ident not in LANDMARKS:
        return float("inf")
    e_angle, e_x, e_y, e_z = expected_record(waypoint, ident, reference)
    return max(abs(wrap_deg(angle - e_angle)) / TOLERANCE_ANGLE_DEG,
               abs(x - e_x) / TOLERANCE_XY_CM, abs(y - e_y) / TOLERANCE_XY_CM,
               abs(z - e_z) / TOLERANCE_Z_CM)


# --- the client ----------------------------------------------------------------------

class Client:
    """A serial client from the spec: raw line, whole frames from STX to ETX."""

    def __init__(self, path, raw=True):
        self.path = path
        self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        if raw:
            tty.setraw(self.fd)
        self.pending = b""
        self.frames = []  # (time received, bytes), in order
        self.stray = b""  # bytes outside frames: the spec allows none

    def close(self):
        os.close(self.fd)

    def send(self, data, byte_gap_s=0.0):
        if byte_gap_s:
            for i in range(len(data)):
                os.write(self.fd, data[i:i + 1])
                time.sleep(byte_gap_s)
        else:
            os.write(self.fd, data)
        return time.monotonic()

    def pump(self, seconds):
        """Reads for `seconds`; returns the frames that arrived."""
        first = len(self.frames)
        end = time.monotonic() + seconds
        while True:
            left = end - time.monotonic()
            if left <= 0:
                break
            ready, _, _ = select.select([self.fd], [], [], left)
            if not ready:
                continue
            try:
                data = os.read(self.fd, 4096)
            except BlockingIOError:
                continue
            now = time.monotonic()
            self.pending += data
            while True:
                start = self.pending.find(b"~")
                if start > 0:
                    self.stray += self.pending[:start]
                    self.pending = self.pending[start:]
                end_byte = self.pending.find(b"`")
                if start < 0 or end_byte < 0:
                    break
                self.frames.append((now, self.pending[:end_byte + 1]))
                self.pending = self.pending[end_byte + 1:]
        return self.frames[first:]

    def wait_for(self, predicate, timeout_s):
        """The first frame (time, bytes) from now on that satisfies predicate, or None."""
        seen = len(self.frames)
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            self.pump(min(0.01, max(0.0, end - time.monotonic())))
            for t, f in self.frames[seen:]:
                if predicate(f):
                    return t, f
            seen = len(self.frames)
        return None

    def request(self, data, answers, timeout_s=1.0):
        """Sends `data` and waits for `answers` (frames, in order among the others). Returns
        (seconds from the send to the first answer, the replies seen, all frames)."""
        seen = len(self.frames)
        sent = self.send(data)
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            self.pump(0.005)
            replies = [f for _, f in self.frames[seen:] if f[1:2] in (b"!", b"$")]
            if len(replies) >= len(answers):
                break
        frames = self.frames[seen:]
        replies = [(t, f) for t, f in frames if f[1:2] in (b"!", b"$")]
        first = replies[0][0] - sent if replies else None
        return first, [f for _, f in replies], [f for _, f in frames]


def is_measurement(frame):
    return frame.startswith(b"~^") or frame == b"~*DeadZone`"


# --- processes -----------------------------------------------------------------------

def start(name, argv):
    log = open(os.path.join(WORK, name + ".log"), "w")
    p = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT)
    processes.append(p)
    return p


def launch_file(name, ns, waypoints, stargazer_parameters):
    path = os.path.join(WORK, name + ".yaml")
    with open(path, "w") as f:
        f.write(f"""container: {{name: {name}, domain_id: {DOMAIN}, namespace: {ns},
            dds_config: {CONFIG}/cyclonedds-loopback.xml}}
libraries: [zenith_components]
components:
  - type: zenith::CameraComponent
    name: camera
    parameters: {{source: sim, map: {MAP}, calibration: {CALIBRATION}, robot: {ROBOT},
                 trajectory: waypoints, waypoints: "{'; '.join('%g %g %g' % w for w in waypoints)}",
                 dwell_s: {DWELL_S}, frame_rate_hz: 30, repeat: true}}
  - type: zenith::LocalizerComponent
    name: localizer
    parameters: {{calibration: {CALIBRATION}, robot: {ROBOT}, map: {MAP}}}
  - type: zenith::StarGazerSerialComponent
    name: stargazer
    parameters: {stargazer_parameters}
""")
    return path


def wait_path(path, timeout_s, process):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if os.path.exists(path):
            return True
        if process.poll() is not None:
            return False
        time.sleep(0.05)
    return False


def component_values(ns, component):
    """The component's named values from rt/diagnostics (ROS 2's DiagnosticArray), {} if none."""
    out = subprocess.run([ZENITH, "echo", "/diagnostics", "--count", "8", "--timeout-s", "10"],
                         capture_output=True, text=True).stdout
    for line in out.splitlines():
        try:
            sample = json.loads(line)
        except ValueError:
            continue
        for status in sample.get("status", []):
            if status.get("name") == "/%s/%s" % (ns, component):
                return status.get("values", {})
    return {}


def cpu_seconds(pid):
    fields = open("/proc/%d/stat" % pid).read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


DWELL_S = 3.0
# The robot stands under three parts of the ceiling, then where no landmark is in view.
# W3 faces 170 degrees over a landmark at -11.5: theta -178.5, ANGLE wraps to +178.54.
WAYPOINTS_A = [(0.7, 0.2, 20.0), (2.2, 1.4, -100.0), (3.9, 2.6, 170.0), (20.0, 20.0, 0.0)]
IN_VIEW_A = WAYPOINTS_A[:3]


def classify(records, waypoints, reference=None):
    """The waypoint whose truth every record of a frame matches, or None."""
    best, best_error = None, float("inf")
    for w in waypoints:
        error = max(record_error(r, w, reference) for r in records)
        if error < best_error:
            best, best_error = w, error
    return best if best_error <= 1.0 else None


def test_two_id_pty():
    ns = "sg%d" % os.getpid()
    link = os.path.join(WORK, "stargazer")
    container = start("two_id", [CONTAINER, launch_file("two_id", ns, WAYPOINTS_A,
                                                        "{device: \"pty:%s\"}" % link)])
    if not check(wait_path(link, 30, container), "the emulator publishes its pty at a stable link"):
        return
    client = Client(link)
    first = client.wait_for(is_measurement, 5.0)
    check(first is not None, "calculating from start-up: measurements without CalcStart")

    # --- result frames against the truth ---
    frames = [f for _, f in client.pump(4 * DWELL_S + 1)]
    results = [f for f in frames if f.startswith(b"~^")]
    dead = [f for f in frames if f == b"~*DeadZone`"]
    other = [f for f in frames if not is_measurement(f)]
    check(not other and not client.stray, "only result and DeadZone frames, nothing between "
          "frames (%d other, %d stray bytes)" % (len(other), len(client.stray)))
    rate = len(results + dead) / (4 * DWELL_S + 1)
    figure("two_id result rate %.2f Hz (configured 10)" % rate)
    check(9.5 <= rate <= 10.5, "the rate is held: %.2f Hz" % rate)
    per_waypoint = {w: 0 for w in IN_VIEW_A}
    bad, order_bad, errors_cm, angle_errors = [], 0, [], []
    for f in results:
        try:
            lead, records = parse_result(f, "two_id")
        except ValueError as e:
            bad.append((f, str(e)))
            continue
        w = classify(records, IN_VIEW_A)
        if w is None:
            bad.append((f, "matches no waypoint's truth"))
            continue
        per_waypoint[w] += 1
        if [off_axis(w, r[0]) for r in records] != sorted(off_axis(w, r[0]) for r in records):
            order_bad += 1
        for r in records:
            e = expected_record(w, r[0])
            errors_cm.append(math.hypot(r[2] - e[1], r[3] - e[2]))
            angle_errors.append(abs(wrap_deg(r[1] - e[0])))
    check(not bad, "every result frame is well formed and matches the truth field by field "
          "(X, Y within %.1f cm, ANGLE %.1f deg, Z %.1f cm): %d of %d do not%s" % (
              TOLERANCE_XY_CM, TOLERANCE_ANGLE_DEG, TOLERANCE_Z_CM, len(bad), len(results),
              "" if not bad else ", e.g. %r" % (bad[0],)))
    check(all(n >= 20 for n in per_waypoint.values()),
          "each waypoint in view reported: %s" % sorted(per_waypoint.values()))
    check(order_bad == 0, "records nearest the optical axis first (%d frames out of order)"
          % order_bad)
    two_records = sum(1 for f in results if f.startswith(b"~^2"))
    check(two_records > len(results) // 2, "two records when two landmarks are in view "
          "(%d of %d frames)" % (two_records, len(results)))
    wrapped = [f for f in results if b"|+178.5" in f]
    check(len(wrapped) >= 20, "ANGLE near 180 degrees wraps to +178.5x (%d frames)" % len(wrapped))
    check(len(dead) >= 20, "DeadZone when no landmark is in view (%d frames)" % len(dead))
    if errors_cm:
        errors_cm.sort()
        angle_errors.sort()
        figure("two_id position error vs truth p50 %.3f cm p99 %.3f cm, angle p50 %.3f deg "
               "p99 %.3f deg over %d records" % (
                   errors_cm[len(errors_cm) // 2], errors_cm[int(0.99 * len(errors_cm))],
                   angle_errors[len(angle_errors) // 2],
                   angle_errors[int(0.99 * len(angle_errors))], len(errors_cm)))

    # --- reads: acknowledgement then value, adjacent; the round trip ---
    round_trips = []
    adjacent = True
    for _ in range(50):
        rtt, replies, frames = client.request(b"~@Version`", [b"~!Version`",
                                                             b"~$Version|03.1008.11`"])
        if replies != [b"~!Version`", b"~$Version|03.1008.11`"]:
            adjacent = False
            break
        i = frames.index(b"~!Version`")
        adjacent = adjacent and frames[i + 1] == b"~$Version|03.1008.11`"
        round_trips.append(rtt)
    check(adjacent and len(round_trips) == 50,
          "50 reads of Version: ~!Version` then ~$Version|03.1008.11` adjacent")
    if round_trips:
        round_trips.sort()
        figure("command round trip (write to acknowledgement) p50 %.2f ms p99 %.2f ms max "
               "%.2f ms" % (1e3 * round_trips[25], 1e3 * round_trips[49], 1e3 * round_trips[-1]))
        # The contract (STARGAZER_SERIAL.md): every acknowledgement within 20 ms of the ETX.
        check(round_trips[-1] <= 0.020, "all 50 acknowledged within 20 ms (max %.1f ms)"
              % (1e3 * round_trips[-1]))

    # --- writes, SetEnd, ParameterUpdate, and nothing measured in between ---
    _, replies, _ = client.request(b"~#MarkHeight|2750`", [b"~!MarkHeight|2750`"])
    check(replies == [b"~!MarkHeight|2750`"], "a write is echoed byte for byte")
    _, replies, _ = client.request(b"~@MarkHeight`", [1, 2])
    check(replies == [b"~!MarkHeight`", b"~$MarkHeight|2400`"],
          "a pending write is not read back before SetEnd: %r" % replies)
    seen = len(client.frames)
    sent = client.send(b"~#SetEnd`")
    update = client.wait_for(lambda f: f == b"~!ParameterUpdate`", 3.0)
    between = [f for _, f in client.frames[seen:] if is_measurement(f)]
    if update:
        k = [f for _, f in client.frames[seen:]].index(b"~!ParameterUpdate`")
        between = [f for _, f in client.frames[seen:seen + k] if is_measurement(f)]
    check(update is not None and 0.45 <= update[0] - sent <= 1.5,
          "~!SetEnd` then ~!ParameterUpdate` after the flash delay (%s s)" % (
              "%.3f" % (update[0] - sent) if update else "never"))
    check(not between, "no measurement between SetEnd and ParameterUpdate (%d)" % len(between))
    resumed = client.wait_for(is_measurement, 0.5)
    check(resumed is not None, "output resumes after ParameterUpdate (it was running)")
    _, replies, _ = client.request(b"~@MarkHeight`", [1, 2])
    check(replies == [b"~!MarkHeight`", b"~$MarkHeight|2750`"], "committed by SetEnd")
    _, replies, _ = client.request(b"~#MarkHeight|7`", [1])
    check(replies == [b"~!MarkHeight|7`"], "an invalid value is still acknowledged")
    _, replies, _ = client.request(b"~@MarkHeight`", [1, 2])
    check(replies == [b"~!MarkHeight`", b"~$MarkHeight|2750`"], "... and not stored")

    # --- no answer at all ---
    for silent in (b"~#Explode`", b"~@Explode`", b"~#IDNum`", b"~#CalcStart|1`",
                   b"~@SetEnd`", b"~#Version|1.0`", b"~&CalcStop`"):
        _, replies, _ = client.request(silent, [1], timeout_s=0.4)
        check(not replies, "%s: no answer (%r)" % (silent.decode(), replies))

    # --- CalcStop / CalcStart ---
    _, replies, _ = client.request(b"~#CalcStop`", [1])
    check(replies == [b"~!CalcStop`"], "~#CalcStop` acknowledged")
    after = [f for _, f in client.pump(1.0)]
    check(not [f for f in after if is_measurement(f)], "after ~!CalcStop` no measurement starts")
    _, replies, _ = client.request(b"~#CalcStop`", [1])
    check(replies == [b"~!CalcStop`"], "CalcStop again: acknowledged again")
    sent = client.send(b"~#CalcStart`")
    got = client.wait_for(is_measurement, 1.0)
    check(got is not None and got[0] - sent <= 0.2, "~#CalcStart`: the first frame within 200 ms "
          "(%s)" % ("%.0f ms" % (1e3 * (got[0] - sent)) if got else "none"))

    # --- HeightCalc, once a waypoint in view has begun ---
    client.wait_for(lambda f: f == b"~*DeadZone`", 4 * DWELL_S + 2)
    client.wait_for(lambda f: f.startswith(b"~^"), DWELL_S + 2)  # W1 begins: 9 s in view
    seen = len(client.frames)
    _, replies, _ = client.request(b"~#HeightCalc`", [1])
    check(replies == [b"~!HeightCalc`"], "~#HeightCalc` acknowledged")
    done = client.wait_for(lambda f: f == b"~!ParameterUpdate`", 4.0)
    z_frames = [f for _, f in client.frames[seen:] if f.startswith(b"~^Z")]
    z_cm = []
    for f in z_frames:
        try:
            _, records = parse_result(f, "two_id")
            z_cm.append(records[0][4])
            expected_z = expected_record(IN_VIEW_A[0], records[0][0])[3]
            if abs(records[0][4] - expected_z) > TOLERANCE_Z_CM:
                z_cm = []
                break
        except ValueError:
            z_cm = []
            break
    check(done is not None and 17 <= len(z_frames) <= 23 and z_cm,
          "HeightCalc: %d Z frames in 2 s, each Z the landmark's height, then ParameterUpdate"
          % len(z_frames))
    if z_cm:
        mean_mm = round(10 * statistics.mean(z_cm))
        _, replies, _ = client.request(b"~@MarkHeight`", [1, 2])
        value = int(replies[1][len(b"~$MarkHeight|"):-1]) if len(replies) == 2 else -1
        check(abs(value - mean_mm) <= 1, "MarkHeight holds the measured height: %d mm (Z frames "
              "%d mm)" % (value, mean_mm))
    check(not [f for _, f in client.pump(0.5) if is_measurement(f)],
          "stopped after HeightCalc")
    client.request(b"~#CalcStart`", [1])

    # --- Reset ---
    _, replies, _ = client.request(b"~#Reset`", [1])
    update = client.wait_for(lambda f: f == b"~!ParameterUpdate`", 3.0)
    _, values, _ = client.request(b"~@MarkHeight`", [1, 2])
    check(replies == [b"~!Reset`"] and update and values[1:] == [b"~$MarkHeight|2400`"],
          "~#Reset`: acknowledged, ParameterUpdate, defaults again")
    _, replies, frames = client.request(b"~#MapMode|Start`", [1])
    later = [f for _, f in client.pump(0.5)]
    check(replies == [b"~!MapMode|Start`"] and not [f for f in later if f.startswith(b"~^F")],
          "MapMode|Start in two_id: acknowledged, no effect")

    # --- bytes one at a time; many frames in one write ---
    seen = len(client.frames)
    etx = client.send(b"~@MarkType`", byte_gap_s=0.02)
    got = client.wait_for(lambda f: f == b"~$MarkType|HLD1S`", 1.0)
    replies = [f for _, f in client.frames[seen:] if f[1:2] in (b"!", b"$")]
    check(replies == [b"~!MarkType`", b"~$MarkType|HLD1S`"] and got and got[0] - etx < 0.1,
          "a read sent one byte every 20 ms is answered (%r)" % replies)
    _, replies, _ = client.request(b"~@Version`~@MarkHeight`~#CalcStart`~@IDNum`", [1] * 7)
    check(replies == [b"~!Version`", b"~$Version|03.1008.11`", b"~!MarkHeight`",
                      b"~$MarkHeight|2400`", b"~!CalcStart`", b"~!IDNum`", b"~$IDNum|4`"],
          "four frames in one write, answered in order (%r)" % replies)
    client.pump(0.2)

    # --- malformed input: ignored, the component carries on ---
    seen = len(client.frames)
    client.send(b"~#" + b"A" * 100 + b"`")
    client.send(b"~#Calc\x01Stop`~#Calc\xffStop`\x00\x7f garbage ``")
    client.send(b"~#CalcSt")  # left idle 2.5 s before its ETX
    client.pump(2.5)
    client.send(b"op`")
    _, replies, _ = client.request(b"~@Version`", [1, 2])
    answers = [f for _, f in client.frames[seen:] if f[1:2] in (b"!", b"$")]
    check(answers == [b"~!Version`", b"~$Version|03.1008.11`"],
          "over-long, control-byte, non-ASCII and idle frames get no answer; the next read does"
          " (%r)" % answers)
    check(client.wait_for(is_measurement, 1.0) is not None and container.poll() is None,
          "the idle ~#CalcStop was discarded: still calculating, the component running")

    # --- a client closing and reopening: the state survives ---
    client.request(b"~#CalcStop`", [1])
    client.close()
    client = Client(link)
    client.pump(0.3)  # what was written before the stop
    check(not [f for _, f in client.pump(1.0) if is_measurement(f)],
          "reopened: still stopped (the state survives the client)")
    client.request(b"~#CalcStart`", [1])
    check(client.wait_for(is_measurement, 0.5) is not None, "and it starts again")

    # --- no reader for 60 s, then one ---
    client.close()
    echo = subprocess.run([ZENITH, "echo", "/%s/zenith/pose" % ns, "--count", "900",
                           "--timeout-s", "45"], capture_output=True, text=True)
    poses = len(echo.stdout.splitlines())
    check(echo.returncode == 0, "no reader: the localizer keeps publishing (%d poses in 45 s "
          "at 30 Hz, 900 wanted)" % poses)
    time.sleep(max(0.0, 60 - 45))
    values = component_values(ns, "stargazer")
    dropped = int(values.get("dropped_no_reader", "-1"))
    check(dropped > 400, "measurements dropped while no one reads, counted: %d (%s)"
          % (dropped, values))
    client = Client(link)
    frames = [f for _, f in client.pump(2.0)]
    malformed = [f for f in frames if is_measurement(f) and f != b"~*DeadZone`"
                 and not re.match(rb"^~\^[12Z][0-9|.+-]+`$", f)]
    fresh = [f for f in frames if is_measurement(f)]
    check(not client.stray and not malformed and frames and frames[0].startswith(b"~"),
          "after 60 s without a reader: whole frames only (%d frames, %d stray bytes)"
          % (len(frames), len(client.stray)))
    check(len(fresh) >= 15, "and output at the rate again (%d in 2 s, at most 512 bytes stale)"
          % len(fresh))
    if "latency_p50_ms" in values:
        figure("camera frame to result frame on the wire p50 %s ms p99 %s ms"
               % (values["latency_p50_ms"], values.get("latency_p99_ms", "?")))
    client.close()
    container.send_signal(signal.SIGTERM)
    check(container.wait(timeout=20) == 0, "the container stops cleanly")
    check(not os.path.lexists(link), "and removes its link")


def termios2_speeds(fd):
    """(ispeed, ospeed) through Linux's TCGETS2 (any rate, as the emulator sets it)."""
    TCGETS2 = 0x802C542A
    buffer = array.array("B", bytes(44))
    fcntl.ioctl(fd, TCGETS2, buffer, True)
    return struct.unpack_from("II", buffer, 36)


def test_single_id_device():
    """single_id on the real-device path: the test makes a pty pair and gives the emulator
    the slave as its device; the client is the master side."""
    ns = "sgs%d" % os.getpid()
    master, slave = os.openpty()
    slave_path = os.ttyname(slave)
    tty.setraw(master)
    waypoints = [(0.7, 0.2, 20.0), (2.2, 1.4, -100.0)]
    flash = os.path.join(WORK, "flash.yaml")
    # The device by a stable name, as udev gives a USB adapter one.
    device = os.path.join(WORK, "ttyUSB0")
    os.symlink(slave_path, device)
    params = "{device: \"%s\", dialect: single_id, baud_rate: 19200, parameters_file: %s}" % (
        device, flash)
    container = start("single_id", [CONTAINER, launch_file("single_id", ns, waypoints, params)])
    client = Client.__new__(Client)
    client.path, client.fd, client.pending, client.frames, client.stray = (
        slave_path, master, b"", [], b"")
    first = client.wait_for(lambda f: f.startswith(b"~^I"), 20.0)
    check(first is not None, "single_id on a device: ~^I frames")
    check(termios2_speeds(slave) == (19200, 19200), "the device is set to baud_rate (19200): %r"
          % (termios2_speeds(slave),))
    _, replies, _ = client.request(b"~@Version`", [1, 2])
    check(replies == [b"~!Version`", b"~$Version|2.1601.08`"], "single_id Version 2.1601.08")
    frames = [f for _, f in client.pump(2 * DWELL_S)]
    bad = 0
    for f in frames:
        if f.startswith(b"~^"):
            try:
                lead, records = parse_result(f, "single_id")
                bad += lead != "I" or classify(records, waypoints) is None
            except ValueError:
                bad += 1
    check(bad == 0 and len(frames) >= 50, "single_id Alone: one record each, against the truth "
          "(%d of %d wrong)" % (bad, len(frames)))
    # Map building: IDNum 3, RefID 2 (the default).
    client.request(b"~#IDNum|3`", [1])
    client.request(b"~#SetEnd`", [1])
    client.wait_for(lambda f: f == b"~!ParameterUpdate`", 3.0)
    seen = len(client.frames)
    _, replies, _ = client.request(b"~#MapMode|Start`", [1])
    saved = client.wait_for(lambda f: f == b"~!ParameterUpdate`", 5.0)
    during = client.frames[seen:]
    names = [(t, int(f[len(b"~*MAPID|"):-1])) for t, f in during if f.startswith(b"~*MAPID|")]
    ids = [i for _, i in names]
    nearest_chain = len(ids) == 3 and ids[0] == 2 and all(
        math.isclose(math.dist(LANDMARKS[ids[k]][:2], LANDMARKS[ids[k + 1]][:2]),
                     min(math.dist(LANDMARKS[ids[k]][:2], LANDMARKS[o][:2])
                         for o in LANDMARKS if o not in ids[:k + 1]), abs_tol=1e-6)
        for k in range(2))
    gaps = [b[0] - a[0] for a, b in zip(names, names[1:])]
    check(replies == [b"~!MapMode|Start`"] and nearest_chain and
          all(0.2 <= g <= 0.45 for g in gaps),
          "map building: MAPID for RefID then nearest neighbours, every 0.3 s: %r, gaps %r"
          % (ids, ["%.2f" % g for g in gaps]))
    tail = [f for _, f in during if f[1:2] in (b"!", b"*")]
    check(saved is not None and tail[-2:] == [b"~!MapDataSave`", b"~!ParameterUpdate`"],
          "then ~!MapDataSave` and ~!ParameterUpdate`")
    f_frames = [f for _, f in during if f.startswith(b"~^F")]
    f_bad = sum(1 for f in f_frames
                if classify(parse_result(f, "single_id")[1], waypoints, reference=2) is None)
    check(len(f_frames) >= 3 and f_bad == 0, "F frames during map building, relative to RefID 2 "
          "(%d, %d wrong)" % (len(f_frames), f_bad))
    _, replies, _ = client.request(b"~@MarkMode`", [1, 2])
    check(replies == [b"~!MarkMode`", b"~$MarkMode|Map`"], "MarkMode is Map afterwards")
    frames = [f for _, f in client.pump(1.0) if f.startswith(b"~^")]
    i_bad = sum(1 for f in frames if not f.startswith(b"~^I") or
                classify(parse_result(f, "single_id")[1], waypoints, reference=2) is None)
    check(frames and i_bad == 0, "then I frames relative to RefID (%d, %d wrong)"
          % (len(frames), i_bad))
    # BaudRate: applied right after the SetEnd acknowledgement.
    client.request(b"~#BaudRate|57600`", [1])
    _, replies, _ = client.request(b"~#SetEnd`", [1])
    client.wait_for(lambda f: f == b"~!ParameterUpdate`", 3.0)
    check(replies == [b"~!SetEnd`"] and termios2_speeds(slave) == (57600, 57600),
          "BaudRate|57600 applies at SetEnd: %r" % (termios2_speeds(slave),))
    container.send_signal(signal.SIGTERM)
    check(container.wait(timeout=20) == 0, "the single_id container stops cleanly")
    client.pump(0.3)  # what it wrote last: the line is the same pty pair
    # A power cycle: what was committed (IDNum, MarkMode from map building, BaudRate) comes
    # back from the parameters file; the line opens at the stored rate.
    container = start("single_id_again",
                      [CONTAINER, launch_file("single_id_again", ns, waypoints, params)])
    client.frames = []
    first = client.wait_for(lambda f: f.startswith(b"~^I"), 20.0)
    _, mark_mode, _ = client.request(b"~@MarkMode`", [1, 2])
    _, id_num, _ = client.request(b"~@IDNum`", [1, 2])
    check(first is not None and termios2_speeds(slave) == (57600, 57600) and
          mark_mode[1:] == [b"~$MarkMode|Map`"] and id_num[1:] == [b"~$IDNum|3`"],
          "restarted on its parameters file: 57600 baud, MarkMode Map, IDNum 3 (%r, %r, %r)"
          % (termios2_speeds(slave), mark_mode, id_num))
    # The adapter unplugged (its pty hung up), then plugged in again under the same name:
    # the emulator reopens it by itself and carries on, its state kept.
    os.close(master)
    os.close(slave)
    time.sleep(1.5)
    master, slave = os.openpty()
    tty.setraw(master)
    os.symlink(os.ttyname(slave), device + ".new")
    os.rename(device + ".new", device)
    client.fd, client.frames, client.pending = master, [], b""
    back = client.wait_for(lambda f: f.startswith(b"~^I"), 10.0)
    _, mark_mode, _ = client.request(b"~@MarkMode`", [1, 2])
    check(back is not None and mark_mode[1:] == [b"~$MarkMode|Map`"] and container.poll() is None,
          "a device unplugged and back: reopened by the emulator, output and state as before")
    container.send_signal(signal.SIGTERM)
    container.wait(timeout=20)
    os.close(master)
    os.close(slave)


def test_cli_over_dds():
    """zenith stargazer next to a running robot: poses over DDS, the map from a file."""
    ns = "sgc%d" % os.getpid()
    waypoints = [(0.7, 0.2, 20.0), (3.9, 2.6, 170.0)]
    # A robot without an emulator of its own (input dds needs only its poses).
    robot = start("robot", [CONTAINER, launch_file(
        "robot", ns, waypoints, "{device: \"pty:%s\"}" % os.path.join(WORK, "unused"))])
    link = os.path.join(WORK, "cli")
    cli = start("cli", [ZENITH, "stargazer", "--device", "pty:" + link, "--namespace", ns,
                        "--robot", ROBOT, "--map", MAP, "--quiet"])
    if not check(wait_path(link, 30, cli), "zenith stargazer publishes its pty"):
        return
    client = Client(link)
    client.wait_for(lambda f: f.startswith(b"~^"), 20.0)
    cpu0, t0 = cpu_seconds(cli.pid), time.monotonic()
    frames = [f for _, f in client.pump(2 * DWELL_S)]
    cpu = (cpu_seconds(cli.pid) - cpu0) / (time.monotonic() - t0)
    results = [f for f in frames if f.startswith(b"~^")]
    bad = sum(1 for f in results if classify(parse_result(f, "two_id")[1], waypoints) is None)
    rate = len([f for f in frames if is_measurement(f)]) / (2 * DWELL_S)
    check(len(results) >= 40 and bad == 0, "zenith stargazer: %d result frames over DDS against "
          "the truth, %d wrong" % (len(results), bad))
    figure("zenith stargazer: %.2f Hz, CPU %.1f %% of a core (the whole process: DDS, emulator,"
           " pty)" % (rate, 100 * cpu))
    client.close()
    for p in (cli, robot):
        p.send_signal(signal.SIGTERM)
    check(cli.wait(timeout=20) == 0, "zenith stargazer stops on SIGTERM")
    robot.wait(timeout=20)


def main():
    try:
        test_two_id_pty()
        test_single_id_device()
        test_cli_over_dds()
    finally:
        for p in processes:
            if p.poll() is None:
                p.kill()
                p.wait()
        if failures:
            for name in os.listdir(WORK):
                if name.endswith(".log"):
                    print("--- %s" % name)
                    print(open(os.path.join(WORK, name)).read()[-3000:])
        subprocess.run(["rm", "-rf", WORK])
    print("%d checks failed" % len(failures) if failures else "all passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
