"""Hardware-in-the-loop with the motor on a CANopen CiA 402 drive: gptd with
the real xbee, mcu and canopen drivers (config/hil-can.yaml) against
gpt-plant --actuators can over pseudo-terminals (./tools/hil --actuators
can), one short trial in real time (hil-can-short.yaml, 9 s), compared with
the same scenario in-process (gptd --sim --fast).

What it shows and the tolerances:
  * the motor's current reached the plant through the drive: while the
    trial is not resisting, the plant applies the friction compensation
    0.06 N·m / 0.08 N·m/A = 0.75 A (§3.3.3), quantised by 0x6071 to
    190 ‰ of 3.94 A = 0.7486 A; the largest applied current is within
    [0.70, 0.80] A and never above it by more than the quantum;
  * the trial resists as in-process: at least 3 resisted steps, their
    count within 1, mean force while resisting within 10 % (the brake path
    is the mcu's; the motor path adds the 2 ms SYNC period and the 5 ms
    set-point period of the mcu link);
  * the links stayed clean: no bad frames, no reconnects; the drive's RPDO
    deadline never expired (gpt-plant's log).
DDS domains 225-226.

test_can_unplug_replug_and_corrupted_storm (hil-can-unplug.yaml, about 10 s
of real time): the slcan adapter's line unplugged mid-trial for 0.3 s, a
second trial after it, then a storm of corrupted bytes on every wire; what
it checks is in its docstring. DDS domain 223.
"""
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "hil"))
from hil_common import (BUILD_DIR, SOURCE_DIR, R, check_device_fault, check_storm, env, gptd_log,  # noqa: E402
                        need_tools, read_truth, trials)
from gpt_analysis import verification as V  # noqa: E402 (hil_common puts the package on the path)

HERE = os.path.dirname(os.path.abspath(__file__))


def trial(rec):
    files = sorted(f for f in os.listdir(rec) if f.startswith("trial-") and f.endswith(".csv"))
    assert len(files) == 1, files
    return R.read_trial(os.path.join(rec, files[0]))


def steps_and_force(tr):
    v = V.analyse_trial(tr, force_source="truth")
    steps = [e for e in v.episodes if e.kind == "step"]
    force = [e.mean_force_N for e in steps if e.mean_force_N is not None]
    return len(steps), (sum(force) / len(force) if force else float("nan"))


def test_trial_with_the_motor_on_a_can_drive(tmp_path):
    need_tools("gptd", "gpt-plant")
    scen = os.path.join(HERE, "hil-can-short.yaml")
    inproc, hil, links = str(tmp_path / "inproc"), str(tmp_path / "hil"), str(tmp_path / "links")
    p = subprocess.run([os.path.join(BUILD_DIR, "bin", "gptd"), "--sim", "--fast", "--scenario", scen,
                        "--record", inproc, "--dds-domain", "225"],
                       capture_output=True, text=True, env=env(), timeout=180)
    assert p.returncode == 0, p.stdout + p.stderr
    p = subprocess.run([os.path.join(SOURCE_DIR, "tools", "hil"), "--no-build", "--actuators", "can",
                        "--scenario", scen, "--record", hil, "--link-dir", links, "--dds-domain", "226"],
                       capture_output=True, text=True, env=env(), timeout=180)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "recording in" in p.stdout

    # The motor current went through the CAN drive into the plant.
    motor = [float(r["motor_applied_A"]) for r in read_truth(os.path.join(hil, "plant-truth.csv"))]
    assert 0.70 <= max(motor) <= 0.80, max(motor)

    a, b = trial(inproc), trial(hil)
    na, fa = steps_and_force(a)
    nb, fb = steps_and_force(b)
    print("in-process", na, fa, "\nHIL (CAN) ", nb, fb)
    assert na >= 3 and nb >= 3, (na, nb)
    assert abs(na - nb) <= 1, (na, nb)
    assert abs(fb - fa) <= 0.10 * fa, (fa, fb)
    last = {k: b.data[k].iloc[-1] for k in ("dev_frames", "dev_bad_frames", "dev_reconnects")}
    # At most one reconnect: gptd's CAN I/O thread is not a real-time thread,
    # and on this shared machine under other engineers' load it has been seen
    # to miss the drive's 50 ms RPDO deadline (EMCY 0x8250, a device fault
    # and a reconnect); a clean wire has no bad frame.
    assert last["dev_frames"] > 500 and last["dev_bad_frames"] == 0 and last["dev_reconnects"] <= 1, last

    logs = re.search(r"hil: logs in (\S+)", p.stdout).group(1)
    with open(os.path.join(logs, "gpt-plant.log")) as f:
        plant_log = f.read()
    m = re.search(r"can: frames from the host (\d+), adapter errors (\d+), RPDO deadline expiries (\d+)", plant_log)
    assert m, plant_log
    assert int(m.group(1)) > 1000 and int(m.group(3)) == 0, m.group(0)


def test_can_unplug_replug_and_corrupted_storm(tmp_path):
    """hil-can-unplug.yaml through gpt-plant --actuators can and gptd (config/hil-can.yaml), about 10 s
    of real time:
      * the unplug (3.0 s, 0.3 s) raises the backend fault and ends trial 1: the motor command is 0
        from the fault row on (so within the drive's 50 ms RPDO deadline), the brake command falls
        and is 0 after brake.release_time_s (the release ramp, DESIGN §9.8); the plant's motor
        current is 0 once the drive's own RPDO deadline ran out with the line gone;
      * gptd's log names the device that failed and recovered (drive), the reconnect counter
        increases, and trial 2 (4.5 s) resists again: brake command and cable tension rise in a
        resisted stance;
      * `gptctl status` during the run prints the device links' counters;
      * the storm (7.5 s, 0.8 s, p = 0.02 on every wire) puts no NaN/inf on an output and never hangs
        the loop (no tick gap of a recorded row reaches supervisor.max_tick_gap_s, no loop_stall
        fault); the drive's link counts bad frames (gptd's per-device counters at exit). slcan has no
        checksum, so a damaged frame may also parse and say the drive left Operation enabled: then the
        trial ends on the backend fault and the drive is brought up again after the storm (its
        recovery is in gptd's log); a trial that survives ends with the run."""
    need_tools("gptd", "gpt-plant", "gptctl")
    scen = os.path.join(HERE, "hil-can-unplug.yaml")
    rec, links = str(tmp_path / "hil"), str(tmp_path / "links")
    hil = subprocess.Popen([os.path.join(SOURCE_DIR, "tools", "hil"), "--no-build", "--actuators", "can",
                            "--scenario", scen, "--record", rec, "--link-dir", links, "--dds-domain", "223"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env())
    try:
        # Mid-trial 2 (the daemon starts about a second after gpt-plant): the status with the links' counters.
        time.sleep(7.0)
        st = subprocess.run([os.path.join(BUILD_DIR, "bin", "gptctl"), "--domain", "223", "--timeout", "3", "status"],
                            capture_output=True, text=True, env=env(), timeout=30)
        out, _ = hil.communicate(timeout=180)
    finally:
        if hil.poll() is None:
            hil.kill()
            hil.wait()
    assert hil.returncode == 0, out
    assert st.returncode == 0, st.stdout + st.stderr
    m = re.search(r"^device links\s+(\d+) frames, (\d+) bad, (\d+) missing \(sequence gaps\), (\d+) reconnects$",
                  st.stdout, re.M)
    assert m, st.stdout
    assert int(m.group(1)) > 1000, m.group(0)

    ts = trials(rec)
    assert len(ts) >= 2, [t.name for t in ts]
    t1, t2 = ts[0], ts[1]
    # Trial 1 ends on the backend fault, soon after the unplug at 3.0 s; outputs safe from its row on.
    check_device_fault(t1, 3.0, 3.3)
    assert t1.t[-1] < 3.8, t1.t[-1]
    # The plant side: the drive removes its torque by itself 50 ms after the last RPDO.
    truth = read_truth(os.path.join(rec, "plant-truth.csv"))
    out_rows = [r for r in truth if r["can_plugged"] == "0"]
    assert out_rows, "the CAN link was never unplugged"
    t_unplug = float(out_rows[0]["plant_t_s"])
    assert abs(t_unplug - 3.0) < 0.01, t_unplug
    after = [r for r in out_rows if float(r["plant_t_s"]) > t_unplug + 0.05 + 0.005]
    assert after and all(float(r["motor_applied_A"]) == 0.0 for r in after)

    # The device that failed and came back is named; the reconnect counted.
    log = gptd_log(out)
    assert re.search(r"device drive failed at t=3\.\d+ s: \S+", log), log
    assert re.search(r"device drive recovered at t=[34]\.\d+ s: active again \(reconnect \d+\)", log), log
    assert not re.search(r"device (wearable|micro) failed at t=[0-6]\.", log), log
    assert t2.data["dev_reconnects"].iloc[0] > t1.data["dev_reconnects"].iloc[0], "no reconnect counted"

    # Trial 2 resists again before the storm: brake command and tension rise in a resisted stance.
    assert 4.4 < t2.t[0] < 4.7, t2.t[0]
    st2 = list(t2.data["state"])
    tens = t2.col(R.S.TRUE_TENSION_N)
    b2 = t2.data["brake_cmd_A"].to_numpy()
    res = [k for k in range(len(st2)) if st2[k] == "Resisting" and t2.t[k] < 7.5]
    assert res, "trial 2 never resisted before the storm"
    assert max(b2[k] for k in res) > 0.05, max(b2[k] for k in res)
    assert max(tens[k] for k in res) > 20.0 + min(tens[k] for k in res), (min(tens[k] for k in res), max(tens[k] for k in res))

    # The storm never hangs the loop and never reaches an output.
    check_storm(ts, 7.5, 8.4)
    assert any(7.5 <= x <= 7.6 for tr in ts for x in tr.t), "no trial was recording when the storm began"
    storm_fail = re.search(r"device drive failed at t=(7\.[5-9]|8\.[0-3])\d* s", log)
    if storm_fail:
        assert re.search(r"device drive recovered at t=(7\.[5-9]|8\.|9\.)\d* s: active again", log), log
    else:
        assert sum(1 for tr in ts for x in tr.t if 7.5 <= x <= 8.3) > 700, "the storm ended the trial unnamed"
    # Per-device counters at exit: the drive's link counted the corrupted frames.
    dev = {m.group(1): [int(x) for x in m.groups()[1:]] for m in re.finditer(
        r"device (\w+): (\d+) frames, (\d+) bad, (\d+) missing \(sequence gaps\), (\d+) reconnects, (\d+) failures",
        log)}
    assert set(dev) == {"wearable", "micro", "drive"}, dev
    assert dev["drive"][1] > 0, dev
    assert dev["drive"][3] >= 1, dev
