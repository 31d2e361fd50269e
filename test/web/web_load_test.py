#!/usr/bin/python3
"""The web monitor under load: ROBOTS robots at RATE Hz (web_fleet_publisher: poses,
ground truth, an overlay a second, diagnostics, a map) and PAGES pages open in headless
Chromium, for SECONDS. Reports the server's CPU per robot, every page's update rate and
latency, the server's memory and the pages' JavaScript heaps over time; fails when
something grows without bound (the last third of the run against the first third's
peak, with a margin), when a page falls behind, or when the page logs an error.

usage: web_load_test.py BUILD_DIR SOURCE_DIR OUT_DIR [ROBOTS RATE_HZ PAGES SECONDS]
       (defaults 10 robots, 30 Hz, 20 pages, 600 s: make web-load)
"""
import json
import os
import sys
import tempfile
import time
import urllib.request

BUILD, SOURCE, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
ROBOTS, RATE_HZ, PAGES, SECONDS = (int(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6]),
                                   float(sys.argv[7])) if len(sys.argv) > 4 else (10, 30.0, 20, 600.0)
sys.path.insert(0, os.path.join(SOURCE, "test/support"))
sys.path.insert(0, os.path.join(SOURCE, "test/web"))
from zenith_testing import Checks, Processes, free_tcp_port, join_test_domain, wait_until  # noqa: E402
from cdp import Browser  # noqa: E402

ZENITH = os.path.join(BUILD, "tools/zenith")
PUBLISHER = os.path.join(BUILD, "test/web_fleet_publisher")
CONFIG = os.path.join(SOURCE, "config")
DOMAIN = join_test_domain(CONFIG)
WORK = tempfile.mkdtemp(prefix="web_load_test.")
os.makedirs(OUT, exist_ok=True)

checks = Checks()
processes = Processes(WORK)


def proc_stat(pid):
    """(CPU seconds, resident MB) of a process."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    cpu = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    rss_mb = int(fields[21]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    return cpu, rss_mb


def tree_cpu_seconds(root):
    """CPU seconds of a process and all its descendants (the browser and its renderers)."""
    children = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % entry) as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(
            (int(entry), (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")))
    total, todo = proc_stat(root)[0], [root]
    while todo:
        for pid, cpu in children.get(todo.pop(), []):
            total += cpu
            todo.append(pid)
    return total


def quantile(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))] if v else float("nan")


def health(url):
    try:
        with urllib.request.urlopen(url + "api/health", timeout=2) as r:
            return json.load(r)
    except (OSError, ValueError):
        return {}


class Page:
    """One viewer: a tab in a browser context of its own (as another person's browser:
    its own connections, cache and workers), with its own DevTools session."""

    def __init__(self, browser, url, index):
        self.browser, self.index = browser, index
        context = browser.call("Target.createBrowserContext", {"disposeOnDetach": True},
                               session=None)["browserContextId"]
        target = browser.call("Target.createTarget",
                              {"url": "about:blank", "browserContextId": context},
                              session=None)["targetId"]
        self.session = browser.attach(target)
        self.call("Performance.enable")
        self.call("Page.navigate", {"url": url})

    def call(self, method, params=None):
        return self.browser.call(method, params, session=self.session)

    def evaluate(self, expression):
        r = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True})
        return r.get("result", {}).get("value")

    def heap_mb(self):
        # Garbage first: a heap sampled between collections measures what the page has
        # not yet freed, not what it holds.
        self.call("HeapProfiler.collectGarbage")
        metrics = {m["name"]: m["value"] for m in self.call("Performance.getMetrics")["metrics"]}
        return metrics.get("JSHeapUsedSize", 0) / 2**20


def main():
    port = free_tcp_port()
    url = "http://127.0.0.1:%d/" % port
    publisher = processes.start("publisher", [PUBLISHER, str(ROBOTS), str(RATE_HZ), "100",
                                              str(SECONDS + 120)])
    monitor = processes.start("monitor", [ZENITH, "monitor", "--web", "--port", str(port),
                                          "--domain", str(DOMAIN)])
    checks.check(wait_until(lambda: health(url).get("robots", 0) == ROBOTS, 30),
                 "the monitor finds the %d robots" % ROBOTS)
    idle_cpu0, _ = proc_stat(monitor.pid)
    time.sleep(5)
    idle_cpu = (proc_stat(monitor.pid)[0] - idle_cpu0) / 5
    checks.figure("monitor without pages: %.1f %% of a core for %d robots at %g Hz (%.2f %% per robot)"
                  % (100 * idle_cpu, ROBOTS, RATE_HZ, 100 * idle_cpu / ROBOTS))

    browser = Browser(log_path=os.path.join(WORK, "chromium.log"), width=1200, height=800)
    pages = []
    try:
        for i in range(PAGES):
            pages.append(Page(browser, url, i))
        ready = wait_until(lambda: all((p.evaluate("window.zenith ? window.zenith.stats.poses : 0") or 0) > 0
                                       for p in pages), 60, period_s=0.5)
        checks.check(ready, "all %d pages draw poses" % PAGES)
        landmarks = pages[0].evaluate("window.zenith.state.map ? window.zenith.state.map.landmarks.length : 0")
        checks.check(landmarks == 100, "the pages hold the map's 100 landmarks (%s)" % landmarks)
        checks.check(health(url).get("pages") == PAGES, "the server holds %d event streams" % PAGES)

        samples = []  # (t, server cpu s, server rss MB, [page heap MB], [page poses])
        start = time.monotonic()
        browser_cpu0 = tree_cpu_seconds(browser.process.pid)
        next_sample = start
        while time.monotonic() - start < SECONDS:
            browser.pump(max(0.0, next_sample - time.monotonic()))
            next_sample += 10
            cpu, rss = proc_stat(monitor.pid)
            samples.append((time.monotonic() - start, cpu, rss, [p.heap_mb() for p in pages],
                            [p.evaluate("window.zenith.stats.poses") for p in pages]))
            print("t %4.0f s: server %.1f MB, pages' heaps %.1f-%.1f MB" % (
                samples[-1][0], rss, min(samples[-1][3]), max(samples[-1][3])), flush=True)
        elapsed = samples[-1][0] - samples[0][0]
        server_cpu = (samples[-1][1] - samples[0][1]) / elapsed
        browser_cpu = (tree_cpu_seconds(browser.process.pid) - browser_cpu0) / (time.monotonic() - start)
        checks.figure("the browser with %d pages: %.0f %% of a core (%d cores here)"
                      % (PAGES, 100 * browser_cpu, os.cpu_count()))
        rates = [(samples[-1][4][i] - samples[0][4][i]) / elapsed / ROBOTS for i in range(PAGES)]
        checks.figure("monitor with %d pages: %.1f %% of a core (%.2f %% per robot)"
                      % (PAGES, 100 * server_cpu, 100 * server_cpu / ROBOTS))
        checks.figure("pages: every robot's pose drawn at %.1f-%.1f Hz (median %.1f) of %g Hz"
                      % (min(rates), max(rates), quantile(rates, 0.5), RATE_HZ))
        latency = [p.evaluate("window.zenith.stats.latencyFromStampMs") or [] for p in pages]
        server_latency = [p.evaluate("window.zenith.stats.latencyFromServerMs") or [] for p in pages]
        flat = [x for l in latency for x in l]
        flat_server = [x for l in server_latency for x in l]
        checks.figure("page update latency, pose stamped -> drawn: p50 %.1f ms, p95 %.1f ms; event "
                      "sent -> drawn: p50 %.1f ms, p95 %.1f ms (last 1000 poses of each page)"
                      % (quantile(flat, 0.5), quantile(flat, 0.95), quantile(flat_server, 0.5),
                         quantile(flat_server, 0.95)))
        third = max(1, len(samples) // 3)
        early_rss = max(s[2] for s in samples[:third])
        late_rss = max(s[2] for s in samples[-third:])
        checks.figure("monitor memory: %.1f MB after the first third, %.1f MB at the end (%.0f s)"
                      % (early_rss, late_rss, elapsed))
        checks.check(late_rss <= early_rss * 1.10 + 2, "the server's memory does not grow")
        growth = []  # per page: (first third's peak, last third's peak) of the JS heap, MB
        for i in range(PAGES):
            growth.append((max(s[3][i] for s in samples[:third]), max(s[3][i] for s in samples[-third:])))
        worst = max(range(PAGES), key=lambda i: growth[i][1] - growth[i][0])
        checks.figure("pages' JavaScript heaps: at most %.1f MB; the most grown, page %d: %.1f -> %.1f MB"
                      % (max(g[1] for g in growth), worst, growth[worst][0], growth[worst][1]))
        checks.check(all(late <= early * 1.25 + 2 for early, late in growth),
                     "no page's heap grows")
        checks.check(min(rates) >= 0.5 * RATE_HZ,
                     "every page keeps up with at least half the robots' rate")
        errors = [e for e in browser.errors]
        checks.check(not errors, "no console error (%s)" % errors[:3])
        browser.screenshot(os.path.join(OUT, "web_load.png"), session=pages[0].session)
    finally:
        browser.close()
        processes.stop(monitor)
        processes.stop(publisher)
        processes.stop_all()
    checks.finish(WORK)


if __name__ == "__main__":
    main()
