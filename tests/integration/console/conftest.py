"""Fixtures of the gpt-console tests: a real `gptd --sim` on the test's own
DDS domain (no operator script: every command comes through the console)
and a `gpt-console` on a free loopback port. Paths and the domain come from
ctest's environment (tests/integration/console/CMakeLists.txt)."""
import http.client
import json
import os
import re
import signal
import subprocess
import tempfile
import time
import pathlib

import pytest


def env_path(name):
    p = os.environ.get(name)
    if not p or not os.path.exists(p):
        pytest.fail(f"{name}={p!r}: not built (run the test through ctest)")
    return p


class Console:
    def __init__(self, url, proc, domain):
        self.url = url
        self.proc = proc
        self.domain = domain
        m = re.match(r"http://([0-9.]+):(\d+)/", url)
        self.host, self.port = m.group(1), int(m.group(2))

    def request(self, method, path, body=None, headers=None, timeout=10):
        """(status, parsed JSON or raw bytes, headers) of one request."""
        c = http.client.HTTPConnection(self.host, self.port, timeout=timeout)
        h = {"Content-Type": "application/json"} if body is not None else {}
        h.update(headers or {})
        if isinstance(body, (dict, list)):
            body = json.dumps(body)
        c.request(method, path, body=body, headers=h)
        r = c.getresponse()
        data = r.read()
        c.close()
        ctype = r.getheader("Content-Type", "")
        if ctype.startswith("application/json"):
            return r.status, json.loads(data), r
        return r.status, data, r

    def status(self):
        s, j, _ = self.request("GET", "/api/status")
        assert s == 200, j
        return j

    def command(self, body, **kw):
        s, j, _ = self.request("POST", "/api/command", body, **kw)
        return s, j

    def wait(self, pred, timeout_s, what):
        t_end = time.monotonic() + timeout_s
        last = None
        while time.monotonic() < t_end:
            last = self.status()
            if pred(last):
                return last
            time.sleep(0.05)
        pytest.fail(f"timed out after {timeout_s} s waiting for {what}; last status: {json.dumps(last)[:600]}")


def start_console(domain, extra=()):
    exe = env_path("GPT_CONSOLE")
    proc = subprocess.Popen([exe, "--domain", str(domain), "--listen", "127.0.0.1:0", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    m = re.search(r"(http://127\.0\.0\.1:\d+/)", line)
    if not m:
        proc.kill()
        pytest.fail(f"gpt-console did not print its URL: {line!r} {proc.stderr.read()!r}")
    return Console(m.group(1), proc, domain)


def stop(proc):
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="module")
def daemon():
    gptd = env_path("GPT_GPTD")
    domain = int(os.environ["GPT_TEST_DOMAIN"])
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="gpt-console-test-"))
    scen = tmp / "no-script.yaml"
    scen.write_text("name: console-test\nseed: 1\nend_time_s: 900\n")
    rec = tmp / "rec"
    rec.mkdir()
    log = open(tmp / "gptd.log", "w")
    proc = subprocess.Popen([gptd, "--sim", "--scenario", str(scen), "--dds-domain", str(domain), "--record", str(rec)],
                            stdout=log, stderr=subprocess.STDOUT)
    yield {"domain": domain, "record_dir": rec, "proc": proc, "log": tmp / "gptd.log"}
    stop(proc)
    log.close()


@pytest.fixture(scope="module")
def console(daemon):
    c = start_console(daemon["domain"])
    c.wait(lambda s: s["daemon"] is not None and s["telemetry"] is not None, 30, "the daemon's status and telemetry")
    yield c
    stop(c.proc)
