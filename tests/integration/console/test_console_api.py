"""gpt-console's HTTP API and WebSocket against a real `gptd --sim`
(docs/console.md): every command kind is accepted and rejected with the
daemon's own reason; every malformed request is answered 4xx with a reason
and reaches nothing; trial files are served only as announced."""
import base64
import json
import os
import socket
import subprocess
import time

import pytest

from conftest import start_console, stop, ws_frame, ws_upgrade


def accepted(console, body):
    s, j = console.command(body)
    assert s == 200 and j["result"] == "accepted", (body, s, j)
    assert j["event"]["kind"] == "CommandAccepted" and j["event"]["own"], j
    return j


def rejected(console, body, reason, checked_by_console=False):
    s, j = console.command(body)
    assert s == 200 and j["result"] == "rejected", (body, s, j)
    assert j["reason"] == reason, (body, j)
    if checked_by_console:
        # The core's command check, made before sending: nothing reached the daemon.
        assert j["event"] is None and j["checked_by"] == "console", j
    else:
        assert j["event"]["kind"] == "CommandRejected" and j["event"]["own"], j
    return j


def state_is(name):
    return lambda s: s["telemetry"] is not None and s["telemetry"]["state"] == name


# ------------------------------------------------------------------ commands

def test_status_names_the_daemon_and_what_it_accepts(console):
    s = console.status()
    d = s["daemon"]
    assert d["backend"] == "sim" and d["device_profile"] == "gpt" and d["running"]
    assert s["telemetry"]["state"] == "Idle"
    # Fig. 3.6 in Idle: Start, Reel, Manual Reel (and parameters)
    assert s["allowed"] == ["start", "reel", "manual_reel_start", "set"]
    assert s["telemetry"]["force_measured_source"] == "simulation truth"
    assert s["telemetry"]["calibrating"] is False  # no calibration run in this configuration


def test_every_command_accepted_and_rejected_with_the_daemons_reason(console, daemon):
    console.wait(state_is("Idle"), 10, "Idle")
    not_allowed = "not allowed in the current state"
    out_of_range = "out of range"

    # Idle: what only a running trial or manual reel allows is refused by the daemon.
    j = rejected(console, {"kind": "stop"}, not_allowed)
    assert "Stop rejected" in j["event"]["text"] and "(Idle)" in j["event"]["text"]
    rejected(console, {"kind": "manual_reel_stop"}, not_allowed)
    # Ranges: the core's command check with the daemon's limits (supervisor.max_force_N,
    # docs/parameters.md), made by the console before anything is sent.
    rejected(console, {"kind": "start", "subject": 1, "force_N": 1000}, out_of_range, checked_by_console=True)
    rejected(console, {"kind": "start", "subject": -1, "force_N": 28}, out_of_range, checked_by_console=True)
    rejected(console, {"kind": "set", "param": "ramp_time_s", "value": 5}, out_of_range, checked_by_console=True)
    rejected(console, {"kind": "set", "param": "telemetry_rate_Hz", "value": 0}, out_of_range,
             checked_by_console=True)
    accepted(console, {"kind": "set", "param": "ramp_time_s", "value": 0.06})
    accepted(console, {"kind": "set", "param": "telemetry_rate_Hz", "value": 100})

    # Manual reel: start in Idle; its own stop, or Stop, ends it.
    accepted(console, {"kind": "manual_reel_start"})
    console.wait(state_is("ManualReel"), 5, "ManualReel")
    rejected(console, {"kind": "manual_reel_start"}, not_allowed)
    accepted(console, {"kind": "manual_reel_stop"})
    console.wait(state_is("Idle"), 5, "Idle after manual reel")
    accepted(console, {"kind": "manual_reel_start"})
    console.wait(state_is("ManualReel"), 5, "ManualReel")
    accepted(console, {"kind": "stop"})
    console.wait(state_is("Idle"), 5, "Idle after Stop in ManualReel")

    # A trial: 40 % of a 140 N baseline (Table 3.1) = 56 N; the simulated person walks.
    accepted(console, {"kind": "start", "subject": 3, "percent_bl": 40, "baseline_N": 140})
    s = console.wait(state_is("Resisting"), 20, "Resisting")
    assert s["telemetry"]["subject"] == 3
    assert abs(s["telemetry"]["trial_force_N"] - 56.0) < 1e-9
    assert s["allowed"] == ["stop", "set"]
    rejected(console, {"kind": "start", "subject": 3, "force_N": 56}, not_allowed)
    rejected(console, {"kind": "reel"}, not_allowed)
    rejected(console, {"kind": "manual_reel_start"}, not_allowed)
    accepted(console, {"kind": "stop"})
    console.wait(state_is("Idle"), 5, "Idle after Stop")

    # Reel in Idle: right after Stop the simulated person is still clipped in,
    # so the tether check refuses it in words (DESIGN §9.10); once the person
    # has unclipped, the daemon enters Reeling (seen in its events) and
    # returns to Idle.
    t_end = time.monotonic() + 40
    while True:
        s, j = console.command({"kind": "reel"})
        assert s == 200, (s, j)
        if j["result"] == "accepted":
            break
        assert j["reason"] == "the person is still attached (unclip the harness first)", j
        assert time.monotonic() < t_end, "Reel never accepted after the person unclipped"
        time.sleep(0.25)
    assert j["event"]["kind"] == "CommandAccepted" and j["event"]["own"], j
    t_end, seen = time.monotonic() + 10, False
    while time.monotonic() < t_end and not seen:
        _, ev, _ = console.request("GET", f"/api/events?since={j['event']['id'] - 1}")
        seen = any(e["kind"] == "StateChanged" and e["from"] == "Idle" and e["to"] == "Reeling" for e in ev["events"])
        time.sleep(0.05)
    assert seen, ev
    console.wait(state_is("Idle"), 60, "Idle after reeling")

    # The trial file the daemon announced, served byte for byte.
    t_end = time.monotonic() + 10
    while time.monotonic() < t_end:
        _, tj, _ = console.request("GET", "/api/trials")
        saved = [t for t in tj["trials"] if t["state"] == "saved"]
        if saved:
            break
        time.sleep(0.1)
    assert saved, tj
    t = saved[-1]
    assert os.path.dirname(t["file"]) == str(daemon["record_dir"])
    s, csv, r = console.request("GET", t["csv"])
    assert s == 200 and r.getheader("Content-Type").startswith("text/csv")
    assert f'filename="{t["name"]}.csv"' in r.getheader("Content-Disposition")
    assert csv == open(t["file"], "rb").read()
    assert csv.startswith(b"t_s,state,")
    s, yml, _ = console.request("GET", t["yaml"])
    assert s == 200 and yml.startswith(b"format: gptd-trial/1")

    # The daemon counts what it saw; the console's events name them.
    _, ev, _ = console.request("GET", "/api/events?limit=2000")
    own = [e for e in ev["events"] if e.get("own")]
    assert {e["command"] for e in own if e["kind"] == "CommandAccepted"} >= {
        "Start", "Stop", "Reel", "ManualReelStart", "ManualReelStop", "SetParam"}
    # SetParam is taken in every state but Motor Error, so only its bounds can refuse it,
    # and those the console's own check (the core's) answers before sending.
    assert {e["command"] for e in own if e["kind"] == "CommandRejected"} >= {
        "Start", "Stop", "Reel", "ManualReelStart", "ManualReelStop"}


# ------------------------------------------------------------------ bad input

MALFORMED = [
    ("", 400, "empty body"),
    ("stop", 400, "malformed JSON"),
    ('{"kind":"stop"} trailing', 400, "malformed JSON"),
    ("[]", 400, "must be a JSON object"),
    ("{}", 400, "'kind' is missing"),
    ('{"kind":5}', 400, "'kind' must be a string"),
    ('{"kind":"fly"}', 400, "unknown kind 'fly'"),
    ('{"kind":"stop","x":1}', 400, "unknown field 'x' for kind 'stop'"),
    ('{"kind":"stop","kind":"reel"}', 400, "appears twice"),
    ('{"kind":"start","subject":1,"force_N":NaN}', 400, "malformed JSON"),
    ('{"kind":"start","subject":1,"force_N":"NaN"}', 400, "'force_N' must be a number, not string"),
    ('{"kind":"start","subject":1,"force_N":Infinity}', 400, "malformed JSON"),
    ('{"kind":"start","subject":1,"force_N":1e999}', 400, "number overflow"),
    ('{"kind":"start","subject":1.5,"force_N":1}', 400, "'subject' must be an integer"),
    ('{"kind":"start","subject":99999999999,"force_N":1}', 400, "32-bit"),
    ('{"kind":"start","subject":1}', 400, "needs 'force_N'"),
    ('{"kind":"start","subject":1,"percent_bl":40}', 400, "'baseline_N' is missing"),
    ('{"kind":"start","subject":1,"percent_bl":1e300,"baseline_N":1e300}', 400, "not a finite number"),
    ('{"kind":"start","subject":1,"force_N":1,"haptic":"laser"}', 400, "unknown haptic"),
    ('{"kind":"set","param":"warp","value":1}', 400, "unknown param 'warp'"),
    ('{"kind":"set","param":"ramp_time_s","value":[1]}', 400, "'value' must be a number, not array"),
    (b'{"kind":"st\xffp"}', 400, "malformed JSON"),
    ("{" + " " * 5000 + "}", 413, "larger than 4096"),
]


def test_a_console_killed_mid_trial_leaves_the_trial_running_and_another_console_stops_it(console, daemon):
    """docs/safety.md, "operator console lost mid-trial": the trial goes on
    (a lost console must not stop a walking person abruptly); any other
    console can Stop it, and the trial is recorded whole."""
    console.wait(state_is("Idle"), 30, "Idle")
    lost = start_console(daemon["domain"])
    try:
        lost.wait(lambda s: s["daemon"] is not None and s["telemetry"] is not None, 30, "the daemon")
        accepted(lost, {"kind": "start", "subject": 7, "percent_bl": 30, "baseline_N": 140})
        lost.wait(state_is("Resisting"), 20, "Resisting")
    finally:
        lost.proc.kill()  # SIGKILL: no goodbye on DDS, the participant's lease simply runs out
        lost.proc.wait()
    t_killed = console.status()["telemetry"]["t_s"]
    time.sleep(3.0)
    s = console.status()
    assert s["telemetry"]["state"] in ("NonResisting", "Resisting", "ResistingTimer"), s["telemetry"]
    assert s["telemetry"]["subject"] == 7
    assert s["telemetry"]["t_s"] > t_killed + 2.5, "the daemon's loop went on"
    # The other console stops it; the trial's recording is complete.
    accepted(console, {"kind": "stop"})
    console.wait(state_is("Idle"), 10, "Idle after the other console's Stop")
    # The trial's YAML says "status: recording" until its recording has ended
    # (after the release), then complete.
    t_end = time.monotonic() + 20
    while True:
        mine = [y for y in daemon["record_dir"].glob("*.yaml") if "subject: 7" in y.read_text()]
        if (mine and "status: recording" not in mine[-1].read_text()) or time.monotonic() > t_end:
            break
        time.sleep(0.2)
    assert mine, f"no trial YAML of subject 7 in {daemon['record_dir']}"
    text = mine[-1].read_text()
    assert "status: complete" in text, text[:800]


@pytest.mark.parametrize("body,status,reason", MALFORMED, ids=[f"case{i}" for i in range(len(MALFORMED))])
def test_malformed_command_bodies_are_4xx_with_the_reason(console, body, status, reason):
    s, j = console.command(body)
    assert s == status, (body, j)
    assert j["result"] == "invalid" and reason in j["reason"], (body, j)


def test_malformed_requests_never_reach_the_daemon(console):
    before = console.status()["daemon"]
    for body, _, _ in MALFORMED:
        console.command(body)
    for req in [
        ("POST", "/api/command", '{"kind":"stop"}', {"Content-Type": "text/plain"}, 415, "Content-Type"),
        ("POST", "/api/command", "kind=stop", {"Content-Type": "application/x-www-form-urlencoded"}, 415, ""),
        ("GET", "/api/command", None, {}, 405, "only POST"),
        ("POST", "/api/command", '{"kind":"stop"}', {"Host": "evil.example:80"}, 403, "Host"),
        ("POST", "/api/command", '{"kind":"stop"}', {"Origin": "http://evil.example"}, 403, "Origin"),
    ]:
        method, path, body, headers, status, why = req
        s, j, _ = console.request(method, path, body, headers)
        assert s == status and why in j["reason"], (req, s, j)
    time.sleep(0.5)
    after = console.status()["daemon"]
    assert after["commands_accepted"] == before["commands_accepted"]
    assert after["commands_rejected"] == before["commands_rejected"]


def raw(console, data, read_timeout=5.0):
    s = socket.create_connection((console.host, console.port), timeout=read_timeout)
    s.sendall(data)
    out = b""
    try:
        while True:
            b = s.recv(65536)
            if not b:
                break
            out += b
    except socket.timeout:
        pass
    s.close()
    return out


def test_huge_declared_or_chunked_bodies_are_413_unread(console):
    host = f"{console.host}:{console.port}".encode()
    r = raw(console, b"POST /api/command HTTP/1.1\r\nHost: " + host +
            b"\r\nContent-Type: application/json\r\nContent-Length: 1000000000\r\n\r\n{")
    assert r.startswith(b"HTTP/1.1 413"), r[:200]
    chunk = b"{" + b" " * 6000 + b"}"
    r = raw(console, b"POST /api/command HTTP/1.1\r\nHost: " + host +
            b"\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n" +
            f"{len(chunk):x}\r\n".encode() + chunk + b"\r\n0\r\n\r\n")
    assert r.startswith(b"HTTP/1.1 413"), r[:200]


def test_queries_and_paths_are_checked(console):
    for path, status, why in [
        ("/api/events?limit=abc", 400, "non-negative integer"),
        ("/api/events?limit=0", 400, "'limit' must be"),
        ("/api/events?bogus=1", 400, "unknown query parameter"),
        ("/api/status?x=1", 400, "no query"),
        ("/api/trials/999/csv", 404, "no trial 999"),
        ("/api/trials/1/passwd", 404, "no such resource"),
        ("/api/trials/1%2F..%2F..%2Fetc%2Fpasswd/csv", 404, "no such resource"),
        ("/api/trials/../../etc/passwd", 404, "no such resource"),
        ("/etc/passwd", 404, "no such resource"),
        ("/console.js/../../../etc/passwd", 404, "no such resource"),
    ]:
        s, j, _ = console.request("GET", path)
        assert s == status and why in j["reason"], (path, s, j)
    s, j, _ = console.request("POST", "/api/status", "{}")
    assert s == 405


def test_slow_client_is_dropped_and_others_are_served(console):
    s = socket.create_connection((console.host, console.port))
    s.sendall(b"POST /api/command HTTP/1.1\r\nHost: x")  # and nothing more
    t0 = time.monotonic()
    assert console.status()["daemon"] is not None  # others are served meanwhile
    s.settimeout(30)
    try:
        while s.recv(4096):
            pass
    except ConnectionResetError:
        pass
    assert time.monotonic() - t0 < 25, "the slow connection was not closed by the request timeout"
    s.close()


# ------------------------------------------------------------------ WebSocket

def ws_open(console, origin=True):
    s = socket.create_connection((console.host, console.port), timeout=10)
    origin_hdr = [f"Origin: http://{console.host}:{console.port}"] if origin else []
    return s, ws_upgrade(s, console.host, console.port, origin_hdr)


def test_websocket_streams_hello_telemetry_and_events(console):
    s, line = ws_open(console)
    assert b" 101 " in line, line
    op, m = ws_frame(s)
    hello = json.loads(m)
    assert hello["type"] == "hello" and hello["status"]["daemon"] is not None
    kinds, t_end = set(), time.monotonic() + 5
    n_tel = 0
    while time.monotonic() < t_end and n_tel < 10:
        op, m = ws_frame(s)
        if op == 1:
            j = json.loads(m)
            kinds.add(j["type"])
            if j["type"] == "telemetry":
                n_tel += 1
                assert len(j["series"]["t_s"]) >= 1 and "latest" in j
    assert n_tel >= 10, kinds  # 20 messages/s, the 100 Hz telemetry batched
    s.close()


def test_websocket_from_a_foreign_page_is_refused(console):
    s = socket.create_connection((console.host, console.port), timeout=10)
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall((f"GET /ws HTTP/1.1\r\nHost: {console.host}:{console.port}\r\nUpgrade: websocket\r\n"
               f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
               f"Origin: http://evil.example\r\n\r\n").encode())
    r = b""
    while True:
        b = s.recv(4096)
        if not b:
            break
        r += b
    assert r.startswith(b"HTTP/1.1 403") and b"Origin 'http://evil.example'" in r, r[:300]
    s.close()


def test_a_hundred_websockets_get_at_most_max_clients_and_the_rest_are_refused(console):
    socks, opened, refused = [], 0, 0
    for _ in range(100):
        s, line = ws_open(console)
        socks.append(s)
        if b" 101 " in line:
            opened += 1
        else:
            assert line == b"HTTP/1.1 429 Too Many Requests", line
            refused += 1
    assert opened == 16 and refused == 84, (opened, refused)  # --max-clients default 16
    assert console.status()["daemon"] is not None  # HTTP still answers
    for s in socks:
        s.close()
    # Slots are given back once those are gone.
    t_end = time.monotonic() + 15
    while time.monotonic() < t_end:
        s, line = ws_open(console)
        s.close()
        if b" 101 " in line:
            break
        time.sleep(0.2)
    assert b" 101 " in line


# ------------------------------------------------------------------ start-up and no daemon

def test_refuses_to_listen_beyond_loopback():
    exe = os.environ["GPT_CONSOLE"]
    for addr in ["0.0.0.0:0", "192.168.1.5:8080", "[::]:8080", "example.org:80"]:
        r = subprocess.run([exe, "--listen", addr], capture_output=True, text=True, timeout=20)
        assert r.returncode == 2, (addr, r)
        assert r.stderr.startswith("gpt-console: "), r.stderr
    r = subprocess.run([exe, "--listen", "0.0.0.0:8080"], capture_output=True, text=True, timeout=20)
    assert "beyond loopback without --tls-cert and --tls-key and --users" in r.stderr, r.stderr
    assert "TLS" in r.stderr and "DDS Security" in r.stderr, r.stderr


def test_without_a_daemon_commands_answer_no_daemon():
    c = start_console(int(os.environ["GPT_TEST_NO_DAEMON_DOMAIN"]))
    try:
        time.sleep(0.5)
        st = c.status()
        assert st["daemon"] is None and st["allowed"] == []
        s, j = c.command({"kind": "stop"})
        assert s == 503 and j["result"] == "no_daemon" and "no daemon on DDS domain" in j["reason"], j
        s, j = c.command({"kind": "stop", "x": 1})  # still checked first
        assert s == 400
    finally:
        stop(c.proc)
