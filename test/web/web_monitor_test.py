#!/usr/bin/python3
"""The web monitor in a real browser: headless Chromium (Debian's chromium) driven over the
DevTools protocol (cdp.py), against real processes on loopback:
  - a robot container (simulated camera driving loops, localizer drawing its overlay,
    mapper serving the map) and a web monitor container (zenith::WebMonitorComponent with
    allow_commands), each on this test's DDS domain;
  - the page loads with no console error, shows the map's landmarks, the robot and its
    overlay;
  - two screenshots a second apart show the robot in different places, found in the pixels
    of the map canvas (the robot's colour), not in the page's script;
  - a lifecycle button, clicked with the mouse, deactivates the localizer (the page and
    rt/diagnostics say inactive), and another activates it again;
  - the monitor's container is stopped and started again: the page says it lost the
    stream, reconnects by itself and draws new poses;
  - figures: page update latency (frame stamp -> drawn, event sent -> drawn), the page's
    update rate, the monitor's CPU.
Screenshots are kept in OUT_DIR.

usage: web_monitor_test.py BUILD_DIR SOURCE_DIR OUT_DIR
"""
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

BUILD, SOURCE, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, os.path.join(SOURCE, "test/support"))
sys.path.insert(0, os.path.join(SOURCE, "test/web"))
from zenith_testing import Checks, Processes, free_tcp_port, join_test_domain, wait_until  # noqa: E402
from cdp import Browser  # noqa: E402
from PIL import Image  # noqa: E402

CONTAINER = os.path.join(BUILD, "components/container/zenith_container")
ZENITH = os.path.join(BUILD, "tools/zenith")
CONFIG = os.path.join(SOURCE, "config")
DOMAIN = join_test_domain(CONFIG)
WORK = tempfile.mkdtemp(prefix="web_monitor_test.")
os.makedirs(OUT, exist_ok=True)
ROBOT_RGB = (0xd6, 0x27, 0x28)  # the first robot's colour (app.js palette[0])

checks = Checks()
processes = Processes(WORK)


def write(name, text):
    path = os.path.join(WORK, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def robot_launch():
    with open(os.path.join(CONFIG, "maps/demo_warehouse.yaml")) as f:
        write("map.yaml", f.read())
    return write("robot.yaml", f"""container: {{name: robot_container, domain_id: {DOMAIN},
  namespace: robot1, dds_config: {CONFIG}/cyclonedds-loopback.xml}}
libraries: [zenith_components]
components:
  - type: zenith::MapperComponent
    name: mapper
    autostart: inactive
    parameters: {{map_file: {WORK}/map.yaml, calibration: {CONFIG}/calibration/sim_640x480.yaml,
                 robot: {CONFIG}/robots/default.yaml}}
  - type: zenith::CameraComponent
    name: camera
    parameters: {{source: sim, map: {CONFIG}/maps/demo_warehouse.yaml,
                 calibration: {CONFIG}/calibration/sim_640x480.yaml,
                 robot: {CONFIG}/robots/default.yaml, trajectory: loop, speed_mps: 0.5,
                 frame_rate_hz: 30, laps: 100}}
  - type: zenith::LocalizerComponent
    name: localizer
    parameters: {{calibration: {CONFIG}/calibration/sim_640x480.yaml,
                 robot: {CONFIG}/robots/default.yaml, debug_image_rate_hz: 2}}
""")


def monitor_launch(port):
    return write("monitor.yaml", f"""container: {{name: monitor_container, domain_id: {DOMAIN},
  dds_config: {CONFIG}/cyclonedds-loopback.xml}}
libraries: [zenith_components]
components:
  - type: zenith::WebMonitorComponent
    name: web_monitor
    parameters: {{bind_address: 127.0.0.1, port: {port}, allow_commands: true}}
""")


def http_json(url):
    try:
        with urllib.request.urlopen(url, timeout=2) as r:
            return json.load(r)
    except (OSError, ValueError):
        return None


def robot_pixels(png, box):
    """Centre (x, y) of the pixels of the robot's colour inside box (x, y, w, h), and their
    count; the trail is drawn translucent, so only the body and its ellipse match."""
    image = Image.open(png).convert("RGB")
    x0, y0, w, h = (int(round(v)) for v in box)
    region = image.crop((x0, y0, x0 + w, y0 + h))
    sx = sy = n = 0
    for i, (r, g, b) in enumerate(region.getdata()):
        if abs(r - ROBOT_RGB[0]) <= 12 and abs(g - ROBOT_RGB[1]) <= 12 and abs(b - ROBOT_RGB[2]) <= 12:
            sx += i % w
            sy += i // w
            n += 1
    return ((sx / n + x0, sy / n + y0) if n else None), n


def component_state(browser, node):
    return browser.evaluate(
        "(() => { const r = document.querySelector('#components tr[data-node=\"%s\"]');"
        " return r ? r.dataset.state : null; })()" % node)


def diagnostics_state(node):
    out = subprocess.run([ZENITH, "echo", "/diagnostics", "--count", "6", "--timeout-s", "10"],
                         capture_output=True, text=True).stdout
    for line in reversed(out.splitlines()):
        try:
            sample = json.loads(line)
        except ValueError:
            continue
        for status in sample.get("status", []):
            if status.get("name") == node:
                return status.get("values", {}).get("state")
    return None


def cpu_seconds(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def quantile(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))] if v else float("nan")


def main():
    port = free_tcp_port()
    url = "http://127.0.0.1:%d/" % port
    robot = processes.start("robot_container", [CONTAINER, robot_launch()])
    monitor = processes.start("monitor_container", [CONTAINER, monitor_launch(port)])
    checks.check(wait_until(lambda: (http_json(url + "api/health") or {}).get("poses", 0) > 30, 60),
                 "the monitor serves %s and receives the robot's poses" % url)

    browser = Browser(log_path=os.path.join(WORK, "chromium.log"))
    try:
        browser.navigate(url)
        checks.check(browser.wait_for("window.zenith && window.zenith.stats.poses > 30", 20),
                     "the page draws poses from the event stream")
        checks.check(browser.evaluate("document.getElementById('connection').textContent") == "live",
                     "the page says it is live")
        landmarks = browser.evaluate("window.zenith.state.map ? window.zenith.state.map.landmarks.length : 0")
        checks.check(landmarks == 12, "the page holds the map's 12 landmarks (%s)" % landmarks)
        # The overlay is drawn at twice the camera's 640 x 480 (debug_overlay.hpp).
        checks.check(browser.wait_for("document.getElementById('camera').naturalWidth >= 640", 15),
                     "the selected robot's overlay is shown (%s px wide)" % browser.evaluate(
                         "document.getElementById('camera').naturalWidth"))
        # What the monitor reads: the overlay's JPEG (sensor_msgs/CompressedImage), as any
        # DDS or ROS 2 client sees it.
        out = subprocess.run([ZENITH, "echo", "/robot1/zenith/debug_image/compressed", "--count",
                              "1", "--timeout-s", "10"], capture_output=True, text=True).stdout
        try:
            jpeg = json.loads(out.splitlines()[-1])
        except (IndexError, ValueError):
            jpeg = {}
        checks.check(jpeg.get("format") == "bgr8; jpeg compressed bgr8" and
                     0 < jpeg.get("data_bytes", 0) < 1280 * 960 * 3 // 4,
                     "zenith echo reads the overlay as JPEG (%s bytes, '%s'; raw it is %d)"
                     % (jpeg.get("data_bytes"), jpeg.get("format"), 1280 * 960 * 3))
        rows = browser.evaluate("document.querySelectorAll('#robots tbody tr').length")
        checks.check(rows == 1, "one robot in the table (%s)" % rows)
        error_mm = browser.evaluate(
            "parseFloat(document.querySelector('#robots tbody tr').cells[5].textContent)")
        checks.check(error_mm is not None and error_mm < 5,
                     "the table shows the error against the ground truth (%s mm)" % error_mm)
        browser.pump(0.5)
        errors = list(browser.errors)
        checks.check(not errors, "no console error while loading (%s)" % errors)

        # Two screenshots a second apart: the robot moved, in the pixels.
        canvas = browser.box("#map")
        first = browser.screenshot(os.path.join(OUT, "web_monitor_1.png"))
        browser.pump(1.0)
        second = browser.screenshot(os.path.join(OUT, "web_monitor_2.png"))
        (a, na), (b, nb) = robot_pixels(first, canvas), robot_pixels(second, canvas)
        checks.check(a is not None and b is not None,
                     "the robot is drawn in both screenshots (%d and %d pixels)" % (na, nb))
        if a and b:
            moved = math.hypot(a[0] - b[0], a[1] - b[1])
            # 0.5 m/s at the canvas's scale (about 130 px/m): some 65 px in a second.
            checks.check(moved > 10, "the robot moved %.1f px between the screenshots" % moved)

        # The page's update rate and latency, over 3 s.
        before = browser.evaluate("[window.zenith.stats.poses, window.zenith.stats.drawn]")
        cpu_before, t_before = cpu_seconds(monitor.pid), time.monotonic()
        browser.pump(3.0)
        after = browser.evaluate("[window.zenith.stats.poses, window.zenith.stats.drawn]")
        elapsed = time.monotonic() - t_before
        cpu = (cpu_seconds(monitor.pid) - cpu_before) / elapsed
        stamp_ms = browser.evaluate("window.zenith.stats.latencyFromStampMs")
        server_ms = browser.evaluate("window.zenith.stats.latencyFromServerMs")
        rate = (after[0] - before[0]) / elapsed
        checks.check(rate > 20, "the page takes %.1f poses/s of a 30 Hz robot" % rate)
        checks.figure("page: %.1f poses/s, %.1f frames drawn/s; latency frame stamp -> drawn "
                      "p50 %.1f ms, p95 %.1f ms; event sent -> drawn p50 %.1f ms, p95 %.1f ms"
                      % (rate, (after[1] - before[1]) / elapsed, quantile(stamp_ms, 0.5),
                         quantile(stamp_ms, 0.95), quantile(server_ms, 0.5),
                         quantile(server_ms, 0.95)))
        checks.figure("monitor container: %.1f %% of a core with one robot at 30 Hz and one page"
                      % (100 * cpu))

        # A lifecycle button, clicked: the localizer goes inactive, then active again.
        node = "/robot1/localizer"
        button = "#components tr[data-node=\"%s\"] button[data-transition=\"%%s\"]" % node
        checks.check(browser.wait_for("!!document.querySelector('%s')"
                                      % (button % "deactivate").replace("'", "\\'"), 10),
                     "the localizer has a deactivate button")
        browser.click(button % "deactivate")
        checks.check(browser.wait_for(
            "document.getElementById('command-result').textContent.includes('done, now inactive')", 15),
            "the button's command is answered: %s" % browser.evaluate(
                "document.getElementById('command-result').textContent"))
        checks.check(wait_until(lambda: component_state(browser, node) == "inactive", 10),
                     "the page shows the localizer inactive (from rt/diagnostics)")
        checks.check(diagnostics_state(node) == "inactive", "rt/diagnostics says inactive")
        poses = browser.evaluate("window.zenith.stats.poses")
        browser.pump(1.0)
        checks.check(browser.evaluate("window.zenith.stats.poses") - poses <= 2,
                     "no poses arrive while the localizer is inactive")
        checks.check(browser.wait_for("!!document.querySelector('%s')"
                                      % (button % "activate").replace("'", "\\'"), 10),
                     "the inactive localizer has an activate button")
        browser.click(button % "activate")
        checks.check(wait_until(lambda: component_state(browser, node) == "active", 15),
                     "activated again from the page")
        poses = browser.evaluate("window.zenith.stats.poses")
        checks.check(browser.wait_for("window.zenith.stats.poses > %d + 20" % poses, 10),
                     "poses arrive again")

        # Eight tabs of one browser: they share one stream (a browser opens at most six
        # connections to a server, and each stream holds one).
        tabs = [browser.new_tab(url) for _ in range(7)]
        all_live = wait_until(lambda: all(
            (browser.evaluate("window.zenith ? window.zenith.stats.poses : 0", session=t) or 0) > 10
            for t in tabs), 20)
        pages = (http_json(url + "api/health") or {}).get("pages")
        checks.check(all_live and pages == 1,
                     "eight tabs of one browser draw poses over one stream (the server holds %s)"
                     % pages)
        for t in tabs:
            browser.call("Page.close", session=t)

        # The monitor's container restarts: the page reconnects by itself.
        connects = browser.evaluate("window.zenith.stats.connects")
        down_at = time.monotonic()
        checks.check(processes.stop(monitor) == 0, "the monitor container stops cleanly")
        checks.check(browser.wait_for(
            "document.getElementById('connection').textContent === 'reconnecting'", 10),
            "the page says it lost the stream")
        monitor = processes.start("monitor_container", [CONTAINER, monitor_launch(port)])
        poses = browser.evaluate("window.zenith.stats.poses")
        checks.check(browser.wait_for("window.zenith.stats.connects > %d && "
                                      "document.getElementById('connection').textContent === 'live'"
                                      % connects, 30),
                     "the page reconnects by itself after %.1f s" % (time.monotonic() - down_at))
        checks.check(browser.wait_for("window.zenith.stats.poses > %d + 30" % poses, 20),
                     "and draws new poses")
        images = browser.evaluate("window.zenith.stats.images")
        new_overlays = browser.wait_for("window.zenith.stats.images >= %d + 2" % images, 10)
        checks.check(new_overlays, "and new overlays (the localizer draws two a second; the "
                     "monitor took %s since it came back)"
                     % (http_json(url + "api/health") or {}).get("images"))
        browser.screenshot(os.path.join(OUT, "web_monitor_reconnected.png"))
        # While the server was down, the browser logs the refused connections (network);
        # nothing else may be an error.
        others = [e for e in browser.errors if e[2] != "network" or e[0] < down_at]
        checks.check(not others, "no console error from the page (%s)" % others)
        checks.ok("screenshots: " + ", ".join(os.path.join(OUT, n) for n in
                                               ("web_monitor_1.png", "web_monitor_2.png",
                                                "web_monitor_reconnected.png")))
    finally:
        browser.close()
        processes.stop(monitor)
        processes.stop(robot)
        processes.stop_all()
    checks.finish(WORK)


if __name__ == "__main__":
    main()
