"""Hardware-in-the-loop tests: gptd with the real xbee and mcu drivers
against gpt-plant over pseudo-terminals (./tools/hil), in real time.

test_trial_matches_in_process: one short trial (hil-short.yaml, 9 s of real
time) through gpt-plant and the drivers, compared with the same scenario run
in-process (gptd --sim --fast). Tolerances and why:
  * state sequence per resisted stride: the most common sequence is the same
    and at least 75 % of HIL strides show it (radio timing differs run to
    run, so a stride may see an extra Resisting Timer);
  * onset and termination delays (gpt-analyze's definitions, truth contacts):
    medians over the steps within 0.030 s (the median, because one step
    whose frame the loaded machine delayed moves a 6-step mean by ~0.04 s). Budget of the wire path over the in-process plant:
    the plant's own radio model (latency, loss) is the same on both sides;
    added are pty transfer and the driver thread's wake-up (< 1 ms idle),
    the driver's poll and the loop's next tick (1 ms), the set-point period
    of the mcu link (5 ms) and the emulator's 1 ms loop, about 8 ms, plus
    scheduling jitter on this shared 2-core machine (measured up to ~10 ms);
  * mean force while resisting: within 10 % (the same plant and law; the
    set-point quantisation is 1 mA).
test_unplug_replug_and_corrupted_storm (hil-unplug.yaml, 11 s): each link
unplugged mid-trial (the backend fault, the motor command 0 from the fault
row on and the brake released over brake.release_time_s, gptd's log naming
the device that failed and came back, reconnect, the next trial resists),
then a storm of corrupted bytes (no crash; the loop never hangs: its largest
tick gap in the storm stays below supervisor.max_tick_gap_s and no row
carries the loop_stall fault; no NaN).
DDS domains 220-224 only (the test suite's other tests use 180-199).
"""
import os
import re
import statistics
import subprocess

from hil_common import (BUILD_DIR, SOURCE_DIR, R, check_device_fault, check_storm, env, gptd_log, need_tools,
                        read_truth, trials)
from gpt_analysis import verification as V  # noqa: E402 (hil_common puts the package on the path)

HERE = os.path.dirname(os.path.abspath(__file__))
STATES = ["Idle", "NonResisting", "Resisting", "ResistingTimer", "Reeling", "ManualReel", "MotorError"]


def run_hil(scenario, rec, links, domain):
    p = subprocess.run([os.path.join(SOURCE_DIR, "tools", "hil"), "--no-build", "--scenario", scenario,
                        "--record", rec, "--link-dir", links, "--dds-domain", str(domain)],
                       capture_output=True, text=True, env=env(), timeout=180)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def run_inprocess(scenario, rec, domain):
    p = subprocess.run([os.path.join(BUILD_DIR, "bin", "gptd"), "--sim", "--fast", "--scenario", scenario,
                        "--record", rec, "--dds-domain", str(domain)],
                       capture_output=True, text=True, env=env(), timeout=180)
    assert p.returncode == 0, p.stdout + p.stderr


def stride_sequences(tr):
    """The states visited (repeats collapsed) between successive true resisted heel strikes."""
    t = tr.t
    st = list(tr.data["state"])
    c = tr.col(R.S.TRUE_R_CONTACT)
    strikes = [k for k in range(1, len(t)) if c[k] > 0.5 and c[k - 1] < 0.5]
    seqs = []
    for a, b in zip(strikes, strikes[1:]):
        seq = []
        for s in st[a:b]:
            if not seq or seq[-1] != s:
                seq.append(s)
        seqs.append(tuple(seq))
    return seqs


def summary(tr):
    v = V.analyse_trial(tr, force_source="truth")
    steps = [e for e in v.episodes if e.kind == "step"]
    on = [e.onset_delay_s for e in steps if e.onset_delay_s is not None]
    off = [e.termination_delay_s for e in steps if e.termination_delay_s is not None]
    force = [e.mean_force_N for e in steps if e.mean_force_N is not None]
    mean = lambda x: sum(x) / len(x) if x else float("nan")
    median = lambda x: statistics.median(x) if x else float("nan")
    return {"steps": len(steps), "onset_s": median(on), "termination_s": median(off), "force_N": mean(force)}


def test_trial_matches_in_process(tmp_path):
    need_tools("gptd", "gpt-plant")
    scen = os.path.join(HERE, "hil-short.yaml")
    run_inprocess(scen, str(tmp_path / "inproc"), 220)
    out = run_hil(scen, str(tmp_path / "hil"), str(tmp_path / "links"), 221)
    assert "recording in" in out
    a, = trials(str(tmp_path / "inproc"))
    b, = trials(str(tmp_path / "hil"))
    assert b.has(R.S.TRUE_R_CONTACT), "the plant's truth was joined into the HIL recording"
    sa, sb = summary(a), summary(b)
    print("in-process", sa, "\nHIL       ", sb)
    assert sa["steps"] >= 3 and sb["steps"] >= 3, (sa, sb)
    assert abs(sb["steps"] - sa["steps"]) <= 1, (sa, sb)
    assert abs(sb["onset_s"] - sa["onset_s"]) <= 0.030, (sa, sb)
    assert abs(sb["termination_s"] - sa["termination_s"]) <= 0.030, (sa, sb)
    assert abs(sb["force_N"] - sa["force_N"]) <= 0.10 * sa["force_N"], (sa, sb)
    # The drivers' I/O threads (radio, microcontroller link) ask for SCHED_FIFO
    # below the control thread; gptd says whether it got it.
    log = gptd_log(out)
    io = re.search(r"driver I/O threads: (\d+) at SCHED_FIFO (\d+)|driver I/O threads: SCHED_FIFO (\d+) refused", log)
    assert io, "gptd names its drivers' I/O threads' scheduling"
    ctl = re.search(r"control thread: SCHED_FIFO priority (\d+)", log)
    if io.group(1) is not None:
        assert int(io.group(1)) >= 2, io.group(0)          # radio and microcontroller link
        assert ctl and int(io.group(2)) < int(ctl.group(1)), (io.group(0), ctl and ctl.group(0))

    qa, qb = stride_sequences(a), stride_sequences(b)
    assert qa and qb
    common = max(set(qa), key=qa.count)
    assert max(set(qb), key=qb.count) == common, (qa, qb)
    assert qb.count(common) >= 0.75 * len(qb), (common, qb)
    # The device links counted frames and no errors on a clean wire.
    last = {k: b.data[k].iloc[-1] for k in ("dev_frames", "dev_bad_frames", "dev_gaps", "dev_reconnects")}
    assert last["dev_frames"] > 500 and last["dev_bad_frames"] == 0 and last["dev_reconnects"] == 0, last
    # Sequence gaps: only the frames the radio model lost (1 % of ~700 radio frames, among ~7700 in all).
    assert last["dev_gaps"] <= 30, last


def test_unplug_replug_and_corrupted_storm(tmp_path):
    need_tools("gptd", "gpt-plant")
    scen = os.path.join(HERE, "hil-unplug.yaml")
    rec = str(tmp_path / "hil")
    out = run_hil(scen, rec, str(tmp_path / "links"), 222)
    ts = trials(rec)
    # Trial 1 ends at the radio unplug (2.5 s), trial 2 at the mcu unplug
    # (5.0 s); trial 3 starts once both are back.
    assert len(ts) >= 3, [t.name for t in ts]
    t1, t2, t3 = ts[0], ts[1], ts[2]
    assert t1.t[-1] < 3.2, t1.t[-1]
    assert 3.4 < t2.t[0] and t2.t[-1] < 5.7, (t2.t[0], t2.t[-1])  # the start at 3.5 s was accepted
    assert t3.t[0] >= 5.9
    for tr, t_unplug in ((t1, 2.5), (t2, 5.0)):
        # Ended by the device fault, not by the script; outputs safe from its row on.
        check_device_fault(tr, t_unplug, t_unplug + 0.3)
    # gptd's log names the device that failed and the one that came back.
    log = gptd_log(out)
    assert re.search(r"device wearable failed at t=2\.\d+ s: \S+", log), log
    assert re.search(r"device wearable recovered at t=[23]\.\d+ s: active again \(reconnect 1\)", log), log
    assert re.search(r"device micro failed at t=5\.\d+ s: \S+", log), log
    assert re.search(r"device micro recovered at t=[56]\.\d+ s: active again \(reconnect 1\)", log), log
    # The next trial works: it resists again after both reconnects, before the storm.
    st3 = list(t3.data["state"])
    t3t = t3.t
    assert any(s == "Resisting" and t < 8.0 for s, t in zip(st3, t3t)), "no resistance after the reconnects"
    # Counters: two reconnects, bad frames from the storm.
    end = ts[-1].data
    assert end["dev_reconnects"].iloc[-1] >= 2, end["dev_reconnects"].iloc[-1]
    assert end["dev_bad_frames"].iloc[-1] > 0
    # The storm (8.0 s, 0.8 s) never hangs the loop and puts no NaN on an output.
    assert check_storm(ts, 8.0, 8.8) > 500, "no trial was recording through the storm"
    # The brake command is never negative.
    for tr in ts:
        assert (tr.data["brake_cmd_A"].to_numpy() >= 0).all()
    # Outputs safe while the mcu line is out: the amplifiers' currents are
    # zero within the command timeout (0.1 s) plus a loop period.
    truth = read_truth(os.path.join(rec, "plant-truth.csv"))
    out = [r for r in truth if r["mcu_plugged"] == "0"]
    assert out, "the mcu link was never unplugged"
    t_unplug = float(out[0]["plant_t_s"])
    late = [r for r in out if float(r["plant_t_s"]) > t_unplug + 0.11]
    assert late and all(float(r["brake_applied_A"]) == 0.0 and float(r["motor_applied_A"]) == 0.0 for r in late)


def test_missing_link_names_the_path(tmp_path):
    """gptd on config/hil.yaml without gpt-plant: exit 4, the device and its path named."""
    need_tools("gptd", "gpt-plant")
    cfg = tmp_path / "hil.yaml"
    with open(os.path.join(SOURCE_DIR, "config", "hil.yaml")) as f:
        text = f.read().replace("/tmp/gpt-hil/", str(tmp_path / "nowhere") + "/")
    # The copy names its base (config/gpt.yaml) by absolute path.
    assert "\nbase: gpt.yaml\n" in text
    text = text.replace("\nbase: gpt.yaml\n", "\nbase: " + os.path.join(SOURCE_DIR, "config", "gpt.yaml") + "\n")
    cfg.write_text(text)
    p = subprocess.run([os.path.join(BUILD_DIR, "bin", "gptd"), "--config", str(cfg), "--duration", "1",
                        "--dds-domain", "224"], capture_output=True, text=True, env=env(), timeout=60)
    assert p.returncode == 4, p.stdout + p.stderr
    assert "device wearable: failed to start: disconnected" in p.stderr, p.stderr
    assert str(tmp_path / "nowhere" / "xbee") in p.stderr and "No such file" in p.stderr, p.stderr
