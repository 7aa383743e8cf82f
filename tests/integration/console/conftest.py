"""Fixtures of the gpt-console tests: a real `gptd --sim` on the test's own
DDS domain (no operator script: every command comes through the console)
and a `gpt-console` on a free loopback port. Paths and the domain come from
ctest's environment (tests/integration/console/CMakeLists.txt)."""
import base64
import http.client
import json
import os
import re
import shutil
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
    if not os.environ.get("GPT_KEEP_TEST_DIRS"):
        shutil.rmtree(tmp, ignore_errors=True)


@pytest.fixture(scope="module")
def console(daemon):
    c = start_console(daemon["domain"])
    c.wait(lambda s: s["daemon"] is not None and s["telemetry"] is not None, 30, "the daemon's status and telemetry")
    yield c
    stop(c.proc)


CHROMIUM = shutil.which("chromium")
CHROMEDRIVER = shutil.which("chromedriver")


def headless_chromium(extra_args=(), insecure_certs=False, downloads=None):
    """A headless Chromium (Debian's chromium, chromium-driver, python3-selenium)
    with a 1280x800 viewport and its own profile; skips the test with the
    reason when any of them is missing. Returns (driver, profile dir): the
    caller quits the driver and removes the profile."""
    if CHROMIUM is None or CHROMEDRIVER is None:
        pytest.skip("chromium and chromium-driver are not installed (tools/setup installs them)")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.skip("python3-selenium is not installed (tools/setup installs it)")
    profile = tempfile.mkdtemp(prefix="gpt-console-chromium-")
    o = webdriver.ChromeOptions()
    o.binary_location = CHROMIUM
    for a in ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
              "--disable-component-update", "--disable-sync", "--no-first-run", f"--user-data-dir={profile}",
              "--window-size=1280,800", *extra_args]:
        o.add_argument(a)
    o.accept_insecure_certs = insecure_certs
    if downloads is not None:
        o.add_experimental_option("prefs", {"download.default_directory": str(downloads),
                                            "download.prompt_for_download": False})
    d = webdriver.Chrome(service=Service(CHROMEDRIVER), options=o)
    # The page's viewport itself is 1280x800 (the window size includes no frame in headless mode,
    # but set the metrics explicitly so the screenshot shows exactly that screen).
    d.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                      {"width": 1280, "height": 800, "deviceScaleFactor": 1, "mobile": False})
    if downloads is not None:
        d.execute_cdp_cmd("Page.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(downloads)})
    return d, profile


def ws_upgrade(sock, host, port, headers=()):
    """Sends a WebSocket upgrade request for /ws on an open socket (plain or
    TLS) with the extra header lines `headers`; returns the answer's status
    line (bytes). The socket stays open."""
    key = base64.b64encode(os.urandom(16)).decode()
    req = (f"GET /ws HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
           f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n")
    for h in headers:
        req += h + "\r\n"
    sock.sendall((req + "\r\n").encode())
    resp = b""
    while b"\r\n\r\n" not in resp:
        b = sock.recv(1)
        if not b:
            break
        resp += b
    return resp.split(b"\r\n")[0]


def ws_frame(sock):
    """(opcode, payload) of the next server WebSocket frame (unmasked, as a
    server sends them); EOFError when the connection closes."""
    def exact(n):
        b = b""
        while len(b) < n:
            c = sock.recv(n - len(b))
            if not c:
                raise EOFError
            b += c
        return b
    h = exact(2)
    n = h[1] & 0x7F
    if n == 126:
        n = int.from_bytes(exact(2), "big")
    elif n == 127:
        n = int.from_bytes(exact(8), "big")
    return h[0] & 0x0F, exact(n)
