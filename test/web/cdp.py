"""Headless Chromium driven over the Chrome DevTools Protocol (CDP), with Debian's
chromium and python3-websocket: start a browser, open a page, evaluate script in it, click
where an element is, take screenshots, and collect what the page logs as errors.

The protocol: https://chromedevtools.github.io/devtools-protocol/ (Page, Runtime, Log,
Input domains). The browser writes its DevTools port to <user-data-dir>/DevToolsActivePort.
"""
import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request

import websocket


class BrowserError(RuntimeError):
    pass


class Browser:
    _DEFAULT = object()  # the first tab's session
    def __init__(self, chromium="chromium", width=1400, height=900, log_path=None):
        self.profile = tempfile.mkdtemp(prefix="zenith-chromium.")
        log = open(log_path or os.devnull, "w")
        self.process = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
             "--no-first-run", "--no-default-browser-check", "--disable-extensions",
             "--disable-background-networking", "--disable-component-update",
             "--remote-debugging-address=127.0.0.1", "--remote-debugging-port=0",
             "--user-data-dir=" + self.profile, "--window-size=%d,%d" % (width, height),
             "about:blank"],
            stdout=log, stderr=subprocess.STDOUT)
        port = self._devtools_port(timeout_s=30)
        # The browser's own endpoint; each tab is a session on it (flat mode), so that one
        # connection drives any number of tabs.
        version = json.load(urllib.request.urlopen("http://127.0.0.1:%d/json/version" % port))
        self.ws = websocket.create_connection(version["webSocketDebuggerUrl"], timeout=30,
                                              suppress_origin=True)
        self.next_id = 1
        self.events = []   # every event received, in order: (time, method, params)
        self.errors = []   # console errors, exceptions and error log entries: (time, text, source)
        self.session = None
        targets = self.call("Target.getTargets")["targetInfos"]
        page = next((t for t in targets if t.get("type") == "page"), None)
        if page is None:
            raise BrowserError("chromium: no page target among %s" % targets)
        self.session = self.attach(page["targetId"])
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})

    def attach(self, target_id):
        """A session on a target (a tab) with Page, Runtime and Log enabled."""
        session = self.call("Target.attachToTarget", {"targetId": target_id, "flatten": True},
                            session=None)["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            self.call(domain + ".enable", session=session)
        return session

    def _devtools_port(self, timeout_s):
        path = os.path.join(self.profile, "DevToolsActivePort")
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if self.process.poll() is not None:
                raise BrowserError("chromium exited with status %d" % self.process.returncode)
            try:
                with open(path) as f:
                    first = f.readline().strip()
                if first:
                    return int(first)
            except (OSError, ValueError):
                pass
            time.sleep(0.05)
        raise BrowserError("chromium wrote no DevToolsActivePort within %d s" % timeout_s)

    def _note(self, message):
        method, params = message.get("method"), message.get("params", {})
        now = time.monotonic()
        self.events.append((now, method, params))
        if method == "Runtime.consoleAPICalled" and params.get("type") == "error":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in params.get("args", []))
            self.errors.append((now, "console.error: " + text, "console"))
        elif method == "Runtime.exceptionThrown":
            d = params.get("exceptionDetails", {})
            text = d.get("exception", {}).get("description") or d.get("text", "")
            self.errors.append((now, "exception: " + text, "javascript"))
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            e = params["entry"]
            self.errors.append((now, "%s: %s %s" % (e.get("source"), e.get("text"), e.get("url", "")),
                                e.get("source", "")))

    def call(self, method, params=None, timeout_s=30, session=_DEFAULT):
        """Sends a command (to the first tab unless another session, or None for the
        browser, is given) and returns its result; events that arrive meanwhile are kept."""
        id_ = self.next_id
        self.next_id += 1
        message = {"id": id_, "method": method, "params": params or {}}
        session = self.session if session is Browser._DEFAULT else session
        if session:
            message["sessionId"] = session
        self.ws.send(json.dumps(message))
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            self.ws.settimeout(max(0.01, end - time.monotonic()))
            message = json.loads(self.ws.recv())
            if message.get("id") == id_:
                if "error" in message:
                    raise BrowserError("%s: %s" % (method, message["error"]))
                return message.get("result", {})
            if "method" in message:
                self._note(message)
        raise BrowserError("%s: no answer within %d s" % (method, timeout_s))

    def pump(self, seconds):
        """Receives events for `seconds` (the page keeps running either way)."""
        end = time.monotonic() + seconds
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return
            self.ws.settimeout(left)
            try:
                message = json.loads(self.ws.recv())
            except websocket.WebSocketTimeoutException:
                return
            if "method" in message:
                self._note(message)

    def navigate(self, url, timeout_s=30):
        self.call("Page.navigate", {"url": url})
        if not self.wait_for("document.readyState === 'complete'", timeout_s):
            raise BrowserError("%s: not loaded within %d s" % (url, timeout_s))

    def new_tab(self, url):
        """Opens url in another tab of the same browser context; returns its session."""
        target = self.call("Target.createTarget", {"url": url}, session=None)["targetId"]
        return self.attach(target)

    def evaluate(self, expression, await_promise=False, session=_DEFAULT):
        """The value of a JavaScript expression in the page (JSON-serialisable)."""
        result = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                "awaitPromise": await_promise}, session=session)
        if "exceptionDetails" in result:
            raise BrowserError("evaluate %s: %s" % (expression, result["exceptionDetails"]))
        return result.get("result", {}).get("value")

    def wait_for(self, expression, timeout_s, period_s=0.1):
        """Polls a JavaScript expression until it is truthy; False after timeout_s."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if self.evaluate(expression):
                return True
            self.pump(period_s)
        return bool(self.evaluate(expression))

    def box(self, selector):
        """The element's box in CSS pixels of the viewport: (x, y, width, height), or None."""
        return self.evaluate(
            "(() => { const e = document.querySelector(%s); if (!e) return null;"
            " const r = e.getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; })()"
            % json.dumps(selector))

    def click(self, selector):
        """A real mouse click at the element's centre (press and release)."""
        b = self.box(selector)
        if not b:
            raise BrowserError("click: no element %s" % selector)
        x, y = b[0] + b[2] / 2, b[1] + b[3] / 2
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent",
                      {"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1})

    def screenshot(self, path, session=_DEFAULT):
        data = self.call("Page.captureScreenshot", {"format": "png"}, session=session)["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))
        return path

    def close(self):
        try:
            self.ws.close()
        except Exception:
            pass
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        shutil.rmtree(self.profile, ignore_errors=True)
