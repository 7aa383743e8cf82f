"""gpt-console beyond loopback (docs/console.md, "Remote use"): refused
without TLS and operator logins; with them, against a real
`gptd --sim --dds-security DIR` on the test's own DDS domain, HTTPS with the
test's self-signed certificate, 401 before login, a wrong password 401 and
the per-address lock-out after repeated failures, a session cookie, two
operators whose commands the daemon names by each one's own DDS identity,
logout, a WebSocket refused without a session, and users files refused for
their mode or a bad line."""
import json
import os
import pathlib
import re
import socket
import ssl
import subprocess
import tempfile
import time
import http.client

import pytest

from conftest import env_path, stop, ws_frame, ws_upgrade

DOMAIN = int(os.environ.get("GPT_TEST_DOMAIN", "230"))
PASSWORDS = {"alice": "correct horse alice", "bob": "battery staple bob"}


def run_console(args, timeout=20):
    exe = env_path("GPT_CONSOLE")
    return subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout)


def hash_of(password):
    r = subprocess.run([env_path("GPT_CONSOLE"), "--hash-password"], input=password + "\n",
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    h = r.stdout.strip()
    assert re.fullmatch(r"pbkdf2-sha256\$\d+\$[A-Za-z0-9+/=]{24}\$[A-Za-z0-9+/=]{44}", h), h
    return h


def write_users(path, lines, mode=0o600):
    path.write_text("".join(l + "\n" for l in lines))
    os.chmod(path, mode)
    return path


def remote_address():
    """An address beyond 127.0.0.1 to listen on: 127.0.0.2 (any 127/8 address
    is local on Linux), else the machine's own (hostname -I)."""
    for a in ["127.0.0.2"] + subprocess.run(["hostname", "-I"], capture_output=True, text=True).stdout.split():
        if ":" in a:
            continue
        try:
            s = socket.socket()
            s.bind((a, 0))
            s.close()
            return a
        except OSError:
            continue
    return None


@pytest.fixture(scope="module")
def tmp():
    d = pathlib.Path(tempfile.mkdtemp(prefix="gpt-console-remote-"))
    yield d
    subprocess.run(["rm", "-rf", str(d)])


@pytest.fixture(scope="module")
def material(tmp):
    """DDS identities (tools/dds-security), a TLS certificate for the listen
    address (openssl), and a users file made with --hash-password."""
    addr = remote_address()
    if addr is None:
        pytest.skip("no address beyond 127.0.0.1 can be bound here (127.0.0.2 and hostname -I failed)")
    tool = env_path("GPT_DDS_SECURITY_TOOL")
    sec = tmp / "sec"
    r = subprocess.run(["bash", tool, str(sec), "--console", "alice-pc", "--console", "bob-pc",
                        "--console", "console-hub", "--viewer", "rec", "--days", "2"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    cert, key = tmp / "tls.pem", tmp / "tls.key"
    r = subprocess.run(["openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1",
                        "-nodes", "-keyout", str(key), "-out", str(cert), "-days", "2", "-subj", f"/CN={addr}",
                        "-addext", f"subjectAltName=IP:{addr}"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    users = write_users(tmp / "users", [
        "# operators of this test",
        f"alice alice-pc {hash_of(PASSWORDS['alice'])}",
        "",
        f"bob bob-pc {hash_of(PASSWORDS['bob'])}",
    ])
    return {"addr": addr, "sec": sec, "cert": cert, "key": key, "users": users}


def secure_args(m, users=None):
    return ["--tls-cert", str(m["cert"]), "--tls-key", str(m["key"]), "--users", str(users or m["users"]),
            "--dds-security", str(m["sec"]), "--dds-identity", "console-hub"]


# ---------------------------------------------------------------- refusals (no DDS: they exit before joining)

@pytest.mark.parametrize("extra,missing", [
    ([], "without --tls-cert and --tls-key and --users"),
    (["--tls-cert", "c.pem", "--tls-key", "k.pem"], "without --users"),
    (["--users", "u"], "without --tls-cert and --tls-key"),
])
def test_beyond_loopback_needs_tls_and_users(extra, missing):
    r = run_console(["--domain", str(DOMAIN), "--listen", "0.0.0.0:0", *extra])
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert "refusing to listen on 0.0.0.0:0 beyond loopback " + missing in r.stderr, r.stderr
    assert r.stdout == ""


def test_every_interface_needs_a_server_name():
    r = run_console(["--listen", "0.0.0.0:0", "--tls-cert", "c.pem", "--tls-key", "k.pem", "--users", "u"])
    assert r.returncode == 2 and "(every interface) needs --server-name" in r.stderr, r.stderr


def test_tls_cert_needs_key():
    r = run_console(["--listen", "127.0.0.1:0", "--tls-cert", "c.pem"])
    assert r.returncode == 2 and "--tls-key is missing" in r.stderr, r.stderr


def test_users_need_dds_security(material):
    r = run_console(["--listen", f"{material['addr']}:0", "--tls-cert", str(material["cert"]), "--tls-key",
                     str(material["key"]), "--users", str(material["users"])])
    assert r.returncode == 2 and "--users needs --dds-security" in r.stderr, r.stderr


def test_users_file_readable_by_others_is_refused(material, tmp):
    u = tmp / "users-0644"
    u.write_text(material["users"].read_text())
    os.chmod(u, 0o644)
    r = run_console(["--domain", str(DOMAIN), "--listen", f"{material['addr']}:0", *secure_args(material, u)])
    assert r.returncode == 2, r.stderr
    assert f"{u}: mode 0644" in r.stderr and "chmod 600" in r.stderr, r.stderr


@pytest.mark.parametrize("line,why", [
    ("alice alice-pc", ":2: expected 'NAME IDENTITY HASH'"),
    ("alice alice-pc pbkdf2-sha256$600000$AAAA$BBBB", ":2: HASH of 'alice': the salt is not 16 bytes"),
    ("al/ice alice-pc HASH", ":2: NAME 'al/ice'"),
    ("alice alice-pc HASH extra", ":2: more than 3 fields"),
    ("carol rec HASH", ":2: IDENTITY 'rec' is not an operator console identity"),
    ("carol nobody HASH", ":2: IDENTITY 'nobody' is not in"),
    ("alice bob-pc HASH", ":2: operator 'alice' is listed twice"),
])
def test_bad_users_file_names_file_and_line(material, tmp, line, why):
    good = material["users"].read_text().splitlines()[1]  # alice's line
    h = good.split()[2]
    u = write_users(tmp / "users-bad", [good, line.replace("HASH", h)])
    r = run_console(["--domain", str(DOMAIN), "--listen", f"{material['addr']}:0", *secure_args(material, u)])
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert f"{u}{why}" in r.stderr, r.stderr


# ---------------------------------------------------------------- a secured daemon and a remote console

class Remote:
    def __init__(self, addr, port, cafile):
        self.addr, self.port = addr, port
        self.ctx = ssl.create_default_context(cafile=str(cafile))

    def request(self, method, path, body=None, cookie=None, source=None, headers=None):
        c = http.client.HTTPSConnection(self.addr, self.port, context=self.ctx, timeout=20,
                                        source_address=(source, 0) if source else None)
        h = {"Content-Type": "application/json"} if body is not None else {}
        if cookie:
            h["Cookie"] = cookie
        h.update(headers or {})
        c.request(method, path, body=json.dumps(body) if isinstance(body, dict) else body, headers=h)
        r = c.getresponse()
        data = r.read()
        c.close()
        if r.getheader("Content-Type", "").startswith("application/json"):
            data = json.loads(data)
        return r.status, data, r

    def login(self, name, password, source=None):
        return self.request("POST", "/api/login", {"name": name, "password": password}, source=source)

    def ws_handshake(self, cookie=None, keep=False):
        """The status line of a WebSocket handshake on /ws over TLS (and the
        open socket with keep=True)."""
        raw = socket.create_connection((self.addr, self.port), timeout=10)
        s = self.ctx.wrap_socket(raw, server_hostname=self.addr)
        line = ws_upgrade(s, self.addr, self.port, [f"Cookie: {cookie}"] if cookie else []).decode()
        if keep:
            return line, s
        s.close()
        return line


def ws_frames(sock, timeout_s):
    """(opcode, payload) of each server frame until a close frame or timeout."""
    sock.settimeout(timeout_s)
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        op, payload = ws_frame(sock)
        yield op, payload
        if op == 8:
            return


@pytest.fixture(scope="module")
def remote(material, tmp):
    gptd = env_path("GPT_GPTD")
    scen = tmp / "idle.yaml"
    scen.write_text("name: remote-console-test\nseed: 1\nend_time_s: 900\n")
    dlog = open(tmp / "gptd.log", "w")
    daemon = subprocess.Popen([gptd, "--sim", "--scenario", str(scen), "--dds-domain", str(DOMAIN),
                               "--dds-security", str(material["sec"])], stdout=dlog, stderr=subprocess.STDOUT)
    clog = open(tmp / "console.err", "w")
    console = subprocess.Popen([env_path("GPT_CONSOLE"), "--domain", str(DOMAIN), "--listen",
                                f"{material['addr']}:0", *secure_args(material)],
                               stdout=subprocess.PIPE, stderr=clog, text=True)
    line = console.stdout.readline()
    m = re.search(r"https://([0-9.]+):(\d+)/", line)
    if not m:
        stop(console)
        stop(daemon)
        pytest.fail(f"gpt-console did not print an https URL: {line!r}; {(tmp / 'console.err').read_text()}")
    r = Remote(m.group(1), int(m.group(2)), material["cert"])
    r.log = tmp / "console.err"
    r.daemon_log = tmp / "gptd.log"
    yield r
    stop(console)
    stop(daemon)
    dlog.close()
    clog.close()


def cookie_of(resp):
    sc = resp.getheader("Set-Cookie")
    assert sc, "no Set-Cookie"
    return sc.split(";")[0], sc


def test_https_serves_the_page_and_refuses_the_api_without_login(remote):
    s, body, r = remote.request("GET", "/")
    assert s == 200 and b"Operator login" in body
    for method, path, body in [("GET", "/api/status", None), ("GET", "/api/events", None),
                               ("GET", "/api/trials", None), ("GET", "/api/session", None),
                               ("POST", "/api/command", {"kind": "stop"}), ("POST", "/api/logout", "")]:
        s, j, _ = remote.request(method, path, body)
        assert s == 401, (path, s, j)
        assert j["result"] == "invalid" and "log in first" in j["reason"], j
    # A made-up session is no session.
    s, j, _ = remote.request("GET", "/api/status", cookie="gpt_session=" + "0" * 32)
    assert s == 401, j


def test_plain_http_is_not_served(remote):
    c = http.client.HTTPConnection(remote.addr, remote.port, timeout=10)
    try:
        c.request("GET", "/api/status")
        r = c.getresponse()
        status = r.status
    except (http.client.HTTPException, OSError):
        status = None
    finally:
        c.close()
    assert status != 200, "the API answered plain HTTP"


def test_websocket_refused_without_a_session(remote):
    assert remote.ws_handshake().startswith("HTTP/1.1 401"), remote.ws_handshake()
    assert remote.ws_handshake("gpt_session=" + "f" * 32).startswith("HTTP/1.1 401")


def test_wrong_password_then_lockout_per_address(remote):
    # From 127.0.0.3, so that 127.0.0.1's logins below are not locked out.
    src = "127.0.0.3"
    s, j, _ = remote.login("alice", "wrong", source=src)
    assert s == 401 and j["reason"] == "wrong name or password", j
    s, j, _ = remote.login("mallory", "anything", source=src)
    assert s == 401 and j["reason"] == "wrong name or password", j
    for _ in range(3):
        assert remote.login("alice", "wrong", source=src)[0] == 401
    # Five failures: this address is locked out, even with the right password.
    s, j, r = remote.login("alice", PASSWORDS["alice"], source=src)
    assert s == 429, j
    assert "too many failed logins from 127.0.0.3" in j["reason"], j
    assert 1 <= int(r.getheader("Retry-After")) <= 60
    assert r.getheader("Set-Cookie") is None
    # Another address is not.
    s, j, r = remote.login("alice", PASSWORDS["alice"])
    assert s == 200, j


def test_two_operators_each_command_as_their_own_identity(remote):
    s, j, r = remote.login("alice", PASSWORDS["alice"])
    assert s == 200 and j["user"] == "alice" and j["identity"] == "alice-pc", j
    alice, raw = cookie_of(r)
    assert re.fullmatch(r"gpt_session=[0-9a-f]{32}", alice), alice
    for attr in ["Secure", "HttpOnly", "SameSite=Strict", "Path=/", "Max-Age=43200"]:
        assert attr in raw, raw
    s, j, r = remote.login("bob", PASSWORDS["bob"])
    assert s == 200 and j["identity"] == "bob-pc", j
    bob, _ = cookie_of(r)
    assert bob != alice

    s, j, _ = remote.request("GET", "/api/session", cookie=alice)
    assert s == 200 and j == {"user": "alice", "identity": "alice-pc"}, j
    # The console's reading participant sees the secured daemon.
    t_end = time.monotonic() + 40
    while True:
        s, st, _ = remote.request("GET", "/api/status", cookie=alice)
        assert s == 200, st
        if st["daemon"] is not None and st["telemetry"] is not None and "start" in st["allowed"]:
            break
        assert time.monotonic() < t_end, f"no daemon seen: {st}; {remote.log.read_text()}"
        time.sleep(0.2)

    s, j, _ = remote.request("POST", "/api/command", {"kind": "start", "subject": 7, "force_N": 20.0}, cookie=alice)
    assert s == 200 and j["result"] == "accepted", j
    assert "[from alice-pc]" in j["event"]["text"], j
    assert j["event"]["own"] is True
    s, j, _ = remote.request("POST", "/api/command", {"kind": "stop"}, cookie=bob)
    assert s == 200 and j["result"] == "accepted", j
    assert "[from bob-pc]" in j["event"]["text"], j

    # The daemon's events, as every console sees them, name each operator's identity.
    s, ev, _ = remote.request("GET", "/api/events?limit=2000", cookie=bob)
    assert s == 200
    acks = [e for e in ev["events"] if e["kind"] == "CommandAccepted"]
    assert any(e["command"] == "Start" and "[from alice-pc]" in e["text"] for e in acks), acks
    assert any(e["command"] == "Stop" and "[from bob-pc]" in e["text"] for e in acks), acks
    assert not any("[from console-hub]" in e["text"] for e in acks), acks

    # A WebSocket with a session is let in.
    assert remote.ws_handshake(alice).startswith("HTTP/1.1 101"), remote.ws_handshake(alice)

    # Logout ends alice's session and nobody else's.
    s, j, r = remote.request("POST", "/api/logout", "", cookie=alice)
    assert s == 200 and j["user"] == "alice", j
    assert "Max-Age=0" in r.getheader("Set-Cookie")
    for path in ["/api/status", "/api/events"]:
        assert remote.request("GET", path, cookie=alice)[0] == 401
    assert remote.request("POST", "/api/command", {"kind": "stop"}, cookie=alice)[0] == 401
    assert remote.ws_handshake(alice).startswith("HTTP/1.1 401")
    assert remote.request("GET", "/api/status", cookie=bob)[0] == 200

    # Alice's participant went with her last session; bob's still commands,
    # and alice's new one (a new login) is named by her identity again.
    s, j, _ = remote.request("POST", "/api/command", {"kind": "set", "param": "ramp_time_s", "value": 0.07},
                             cookie=bob)
    assert s == 200 and j["result"] == "accepted" and "[from bob-pc]" in j["event"]["text"], j
    s, j, r = remote.login("alice", PASSWORDS["alice"])
    assert s == 200, j
    alice2, _ = cookie_of(r)
    s, j, _ = remote.request("POST", "/api/command", {"kind": "set", "param": "ramp_time_s", "value": 0.06},
                             cookie=alice2)
    assert s == 200 and j["result"] == "accepted" and "[from alice-pc]" in j["event"]["text"], j


def test_an_open_websocket_closes_when_its_session_ends(remote):
    s, j, r = remote.login("bob", PASSWORDS["bob"])
    assert s == 200, j
    bob = r.getheader("Set-Cookie").split(";")[0]
    line, sock = remote.ws_handshake(bob, keep=True)
    assert line.startswith("HTTP/1.1 101"), line
    frames = ws_frames(sock, 15)
    op, first = next(frames)
    assert op == 1 and json.loads(first)["type"] == "hello"
    assert remote.request("POST", "/api/logout", "", cookie=bob)[0] == 200
    closes = [p for op, p in frames if op == 8]
    sock.close()
    assert closes and int.from_bytes(closes[0][:2], "big") == 1008 and b"session ended" in closes[0], closes


def test_foreign_host_and_origin_still_refused(remote, material):
    s, j, _ = remote.request("GET", "/api/status", headers={"Host": f"evil.example:{remote.port}"})
    assert s == 403 and "is not this console" in j["reason"], j
    s, j, r = remote.login("bob", PASSWORDS["bob"])
    assert s == 200, j
    bob = r.getheader("Set-Cookie").split(";")[0]
    s, j, _ = remote.request("POST", "/api/command", {"kind": "stop"}, cookie=bob,
                             headers={"Origin": f"http://{remote.addr}:{remote.port}"})
    assert s == 403 and "Origin" in j["reason"], j


def test_a_key_that_is_not_the_certificates_stops_the_start(material, tmp):
    other = tmp / "other.key"
    r = subprocess.run(["openssl", "ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", str(other)],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    args = secure_args(material)
    args[args.index("--tls-key") + 1] = str(other)
    r = run_console(["--domain", str(DOMAIN), "--listen", f"{material['addr']}:0", *args])
    assert r.returncode == 1, (r.stdout, r.stderr)
    assert f"(TLS): Error initializing SSL context (--tls-key {other}: " in r.stderr, r.stderr
    assert "key values mismatch" in r.stderr, r.stderr


def test_a_session_ends_after_its_lifetime(material, remote):
    # A second console on the same domain whose sessions live 3.6 s.
    p = subprocess.Popen([env_path("GPT_CONSOLE"), "--domain", str(DOMAIN), "--listen", f"{material['addr']}:0",
                          *secure_args(material), "--session-hours", "0.001"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        m = re.search(r"https://([0-9.]+):(\d+)/", p.stdout.readline())
        assert m, p.stderr.read()
        short = Remote(m.group(1), int(m.group(2)), material["cert"])
        s, j, r = short.login("alice", PASSWORDS["alice"])
        assert s == 200 and j["expires_in_s"] == 3, j
        assert "Max-Age=3;" in r.getheader("Set-Cookie")
        cookie = r.getheader("Set-Cookie").split(";")[0]
        assert short.request("GET", "/api/session", cookie=cookie)[0] == 200
        time.sleep(4.0)
        s, j, _ = short.request("GET", "/api/session", cookie=cookie)
        assert s == 401, j
    finally:
        stop(p)
