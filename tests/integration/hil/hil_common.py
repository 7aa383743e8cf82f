"""What the hardware-in-the-loop tests (test_hil.py, ../can/test_hil_can.py)
share: the tree's paths and the analysis package, the environment, the
recordings and the checks of a device fault and of a corrupted-byte storm."""
import csv
import math
import os
import re
import sys

import pytest

SOURCE_DIR = os.environ.get("GPT_SOURCE_DIR") or os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
BUILD_DIR = os.environ.get("GPT_BUILD_DIR") or os.path.join(SOURCE_DIR, "build")
PKG_DIR = os.path.join(BUILD_DIR, "share", "gptd", "python")
if not os.path.isdir(os.path.join(PKG_DIR, "gpt_analysis")):
    PKG_DIR = os.path.join(SOURCE_DIR, "tools", "analysis")
sys.path.insert(0, PKG_DIR)

from gpt_analysis import recording as R  # noqa: E402

FAULT_BACKEND = 1 << 6     # gpt::core::kFaultBackend: a device is down
FAULT_LOOP_STALL = 1 << 8  # gpt::core::kFaultLoopStall: a control period beyond supervisor.max_tick_gap_s


def need_tools(*exes):
    for exe in exes:
        if not os.access(os.path.join(BUILD_DIR, "bin", exe), os.X_OK):
            pytest.skip(f"{BUILD_DIR}/bin/{exe} not built")
    if not os.access("/dev/ptmx", os.R_OK | os.W_OK):
        pytest.skip("no pseudo-terminals here (/dev/ptmx not usable)")


def env():
    e = dict(os.environ)
    e["CYCLONEDDS_URI"] = "file://" + os.path.join(SOURCE_DIR, "config", "dds", "loopback.xml")
    return e


def trials(rec):
    return [R.read_trial(os.path.join(rec, f)) for f in sorted(os.listdir(rec))
            if f.startswith("trial-") and f.endswith(".csv")]


def read_truth(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def gptd_log(hil_stdout):
    """gptd's log of a ./tools/hil run (the tool prints where its logs are)."""
    logs = re.search(r"hil: logs in (\S+)", hil_stdout).group(1)
    with open(os.path.join(logs, "gptd.log")) as f:
        return f.read()


def check_device_fault(tr, t_from, t_to):
    """The trial ended on a device fault (the backend fault bit) raised in
    [t_from, t_to), and the outputs were safe from that row on: the motor off
    at once, the brake only falling and released within brake.release_time_s
    (DESIGN §9.8). Returns the fault row's index and time."""
    assert list(tr.data["state"])[-1] == "Idle", tr.name
    fl = tr.data["faults"].to_numpy().astype(int)
    hit = [k for k in range(len(fl)) if fl[k] & FAULT_BACKEND]
    assert hit, f"{tr.name}: no row carries the backend fault"
    k0 = hit[0]
    t_fault = tr.t[k0]
    assert t_from <= t_fault < t_to, (tr.name, t_fault)
    motor = tr.data["motor_cmd_A"].to_numpy()
    brake = tr.data["brake_cmd_A"].to_numpy()
    assert (motor[k0:] == 0.0).all(), f"{tr.name}: motor command not 0 after the fault row"
    assert all(b <= a + 1e-9 for a, b in zip(brake[k0:], brake[k0 + 1:])), f"{tr.name}: brake rose after the fault"
    release_s = tr._get(R.S.META_CONFIG, "brake", "release_time_s")
    assert release_s is not None and release_s > 0, tr.meta
    assert all(b == 0.0 for t, b in zip(tr.t[k0:], brake[k0:]) if t > t_fault + release_s + 0.002), \
        f"{tr.name}: the brake is not released within brake.release_time_s"
    return k0, t_fault


def check_storm(ts, t0, t1):
    """A corrupted-byte storm over [t0, t1] never hangs the loop (no tick gap
    of a recorded row in it reaches supervisor.max_tick_gap_s, no row carries
    the loop_stall fault) and no NaN/inf ever reaches an output. Returns the
    number of rows recorded in the storm."""
    max_gap_s = ts[0]._get(R.S.META_CONFIG, "supervisor", "max_tick_gap_s")
    assert max_gap_s is not None and max_gap_s > 0, ts[0].meta
    in_storm = 0
    for tr in ts:
        t = tr.t
        storm = [k for k in range(1, len(t)) if t0 <= t[k] <= t1]
        in_storm += len(storm)
        if storm:
            gap = max(t[k] - t[k - 1] for k in storm)
            assert gap < max_gap_s, f"{tr.name}: tick gap {gap:.4f} s in the storm"
        fl = tr.data["faults"].to_numpy().astype(int)
        assert not (fl & FAULT_LOOP_STALL).any(), f"{tr.name}: loop_stall fault"
        for col in ("brake_cmd_A", "motor_cmd_A", "force_des_N"):
            v = tr.data[col].to_numpy()
            assert not any(math.isnan(x) or math.isinf(x) for x in v), (tr.name, col)
    return in_storm
