"""Helpers for the Python multi-process tests: a DDS domain of their own, ok/FAIL lines and
figures, processes that never outlive the test."""
import fcntl
import os
import socket
import subprocess
import sys
import time


def lease_domain():
    """A DDS domain no other running test holds (test/support/test_domain.hpp): an
    exclusive lock on /tmp/zenith-test-domains/<d>.lock for as long as this process runs.
    Cyclone maps domain d to ports 7400 + 250 d: 1 to 229."""
    folder = "/tmp/zenith-test-domains"
    os.makedirs(folder, exist_ok=True)
    for i in range(229):
        domain = 1 + (os.getpid() + i) % 229
        f = open(os.path.join(folder, "%d.lock" % domain), "a+")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        lease_domain.held = f  # the lease lasts as long as this process
        return domain
    sys.exit("no free test domain in " + folder)


def join_test_domain(config_dir):
    """Leases a domain (lease_domain) and points the processes this test starts at it, on
    loopback (config_dir/cyclonedds-loopback.xml); returns the domain."""
    domain = lease_domain()
    os.environ["ZENITH_DOMAIN_ID"] = str(domain)
    os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(config_dir, "cyclonedds-loopback.xml")
    return domain


def free_tcp_port():
    """A TCP port of 127.0.0.1 that nothing listens on right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Checks:
    """ok:/FAIL:/figure: lines; failures are collected for the exit status."""

    def __init__(self):
        self.failures = []

    def ok(self, what):
        print("ok: " + what, flush=True)

    def check(self, condition, what):
        if condition:
            self.ok(what)
        else:
            print("FAIL: " + what, flush=True)
            self.failures.append(what)
        return condition

    def figure(self, text):
        print("figure: " + text, flush=True)

    def finish(self, work):
        """Exits 1 naming the failures' count and where the logs are, else says all passed."""
        if self.failures:
            print("%d check(s) failed; logs in %s" % (len(self.failures), work))
            sys.exit(1)
        print("all checks passed")


class Processes:
    """Processes started with their output in WORK/<name>.log, killed at the end."""

    def __init__(self, work):
        self.work = work
        self.running = []

    def start(self, name, argv, env=None):
        log = open(os.path.join(self.work, name + ".log"), "a")
        p = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env)
        self.running.append(p)
        return p

    def stop(self, p, timeout_s=10):
        """SIGTERM, then SIGKILL after timeout_s; returns the exit status."""
        if p.poll() is None:
            p.terminate()
            try:
                p.wait(timeout_s)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        return p.returncode

    def stop_all(self):
        for p in self.running:
            if p.poll() is None:
                p.kill()
                p.wait()


def wait_until(predicate, timeout_s, period_s=0.1):
    """Polls predicate() until it is true (returns True) or timeout_s passes (False)."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(period_s)
    return bool(predicate())
