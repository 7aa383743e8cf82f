"""gpt-calibrate --from-recording: calibration pairs from a recorded calibration run (§2.3.1).

A synthetic run, every expected number by hand: the brake current steps
through LEVELS_A (DWELL_S each, rising then falling); the cable force is
wrong (0 N) for the first SETTLE_S of each level and then exactly the
level's force (rising 500 N/A·i, falling 550 N/A·i, a hysteresis); at one
level the shaft stops for a while with a force that must not count
(§2.3.1: "the mean of the force data when the shaft was rotating")."""
import json

import numpy as np
import pytest

import synth
from gpt_analysis import calibrate as C
from gpt_analysis.recording import read_trial

LEVELS_A = [0.04, 0.08, 0.12, 0.16, 0.20, 0.16, 0.12, 0.08, 0.04]
DWELL_S = 2.0
SETTLE_S = 1.0
STOPPED = (4, 4.5, 1.0)   # level 4 (0.20 A): shaft at rest from 1.5 s to 2.0 s into it, 999 N meanwhile


def force_of(k):
    i = LEVELS_A[k]
    return (500.0 if k <= 4 else 550.0) * i


def run_cols(t_lead_s=0.5):
    dt = synth.DT
    T = t_lead_s + DWELL_S * len(LEVELS_A) + 0.5
    t = np.round(np.arange(0.0, T + dt / 2, dt), 6)
    n = len(t)
    cmd = np.zeros(n)
    tension = np.zeros(n)
    omega = np.full(n, 15.0)
    for k, i in enumerate(LEVELS_A):
        a = t_lead_s + k * DWELL_S
        m = (t >= a - 1e-9) & (t < a + DWELL_S - 1e-9)
        cmd[m] = i
        tension[m & (t >= a + SETTLE_S - 1e-9)] = force_of(k)
        if k == STOPPED[0]:
            s = m & (t >= a + 1.5 - 1e-9)
            omega[s] = 0.0
            tension[s] = 999.0
    cols = {c: np.zeros(n) for c in synth.BASE + synth.SENSORS + synth.TRUTH}
    cols.update({"t_s": t, "state": np.where(cmd > 0, "Resisting", "Idle"), "brake_cmd_A": cmd,
                 "omega_rad_s": omega, "true_tension_N": tension, "load_cell_N": np.full(n, np.nan),
                 "sonar_m": np.full(n, np.nan), "walking_angle_rad": np.full(n, np.nan),
                 "haptic": np.full(n, np.nan)})
    return cols


@pytest.fixture
def run_csv(tmp_path):
    return synth.write(str(tmp_path / "cal"), 1, run_cols(), force_N=0.0)


def test_one_pair_per_level_mean_while_the_shaft_turns(run_csv):
    df = C.pairs_from_trials([read_trial(run_csv)], settle_s=SETTLE_S)
    assert list(df["current_A"]) == pytest.approx(LEVELS_A)
    assert list(df["force_N"]) == pytest.approx([force_of(k) for k in range(len(LEVELS_A))], abs=1e-9)
    assert list(df["direction"]) == ["rising"] * 5 + ["falling"] * 4
    assert list(df["torque_Nm"]) == pytest.approx([force_of(k) * 0.0159 for k in range(len(LEVELS_A))])
    # 1 s of each 2 s level after the settle time; at the level with the stop, only 0.5 s of it turns.
    expect_n = [1000] * len(LEVELS_A)
    expect_n[STOPPED[0]] = 500
    assert list(df["samples"]) == expect_n
    assert set(df["force_source"]) == {"true_tension_N"}


def test_settle_time_shorter_than_the_lag_biases_the_pair(run_csv):
    df = C.pairs_from_trials([read_trial(run_csv)], settle_s=0.5)
    # The window (0.5 .. 2.0 s of the level) holds 0.5 s of the wrong 0 N: the mean is 2/3 of the force.
    assert df["force_N"].iloc[0] == pytest.approx(2.0 / 3.0 * force_of(0), abs=1e-6)


def test_rising_branch_fit_and_cli_snippet(run_csv, run_tool, tmp_path):
    df = C.pairs_from_trials([read_trial(run_csv)], settle_s=SETTLE_S)
    rising = C.calibrate(df, "gpt_power", "rising")["fits"]["gpt"]
    both = C.calibrate(df, "gpt_power", "all")["fits"]["gpt"]
    assert rising["n"] == 5 and both["n"] == 9
    # The rising pairs lie on i = F / 500: the fit through them alone reproduces them closely,
    # the fit through both branches cannot (the falling pairs need 10 % less current).
    assert rising["max_abs_residual_A"] < 1e-3
    assert both["max_abs_residual_A"] > 2e-3
    snip = tmp_path / "snip.yaml"
    p = run_tool("gpt-calibrate", "--from-recording", "--json", "--config-out", str(snip), run_csv)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["branch"] == "rising" and out["fits"]["gpt"]["n"] == 5
    assert len(out["recording_pairs"]) == 9
    g = run_tool("gptd", "--check-config", str(snip))
    assert g.returncode == 0, g.stderr + g.stdout


def test_a_recording_without_dwells_is_refused(tmp_path, run_tool):
    cols, *_ = synth.make([56.0, 56.0])   # walking trial: brake episodes of 0.4 s
    csv = synth.write(str(tmp_path / "walk"), 1, cols)
    p = run_tool("gpt-calibrate", "--from-recording", csv)
    assert p.returncode == 1
    assert "not a calibration run" in p.stderr and "trial-0001.csv" in p.stderr


def test_missing_omega_column_is_named(tmp_path, run_tool):
    cols = run_cols()
    order = [c for c in cols if c != "omega_rad_s"]
    csv = synth.write(str(tmp_path / "noomega"), 1, cols, order=order)
    p = run_tool("gpt-calibrate", "--from-recording", csv)
    assert p.returncode == 1
    assert "omega_rad_s" in p.stderr
