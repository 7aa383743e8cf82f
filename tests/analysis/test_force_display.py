"""The chapter-2 force-display experiments (§2.5, Figs. 2.6–2.8) end to end:
gptd --sim --fast runs each shipped fd-* scenario with its configuration, and
gpt-analyze's force-display metrics (tools/analysis/gpt_analysis/forcedisplay.py)
are checked against what §2.5 reports. Force is the plant's true cable
tension; "steady" is each move away without its first 0.5 s and last 0.2 s.

Measured on this machine (seeds as shipped), for the report in docs/analysis.md:
brake only 4.2 N in the first move, then slack; motor only 0.89 N; combined
2.75 N slow, 2.88 N fast; 59.9 N and 99.6 N for 60 and 100 N; spring slope
58.9 N/m for 60; damper 210 N·s/m for 200, its residual about the line over
every moving-away sample 5.7 times the spring's.
"""
import json
import os
import subprocess

import numpy as np
import pandas as pd
import pytest

from conftest import SOURCE_DIR, tool

pytestmark = pytest.mark.integration

CFG = {"brake_only": "force-display-brake-only.yaml", "motor_only": "force-display-motor-only.yaml",
       "both": "force-display.yaml"}
SCENARIOS = {
    "fd-free-space-brake-only": "brake_only",
    "fd-free-space-motor-only": "motor_only",
    "fd-free-space-combined-slow": "both",
    "fd-free-space-combined-fast": "both",
    "fd-constant-60N": "both",
    "fd-constant-100N": "both",
    "fd-spring": "both",
    "fd-damper": "both",
}


def _need(path):
    if not os.access(path, os.X_OK):
        pytest.skip(f"{path} not built (build the project first)")


# gptd exits 3 for a bad configuration or scenario (daemon/gptd/main.cpp kExitBadInput).
def _gptd(*args, timeout=600):
    return subprocess.run([tool("gptd"), *args], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    _need(tool("gptd"))
    _need(tool("gpt-analyze"))
    base = tmp_path_factory.mktemp("fd")
    out = {}
    for name, shaft in SCENARIOS.items():
        d = base / name
        r = _gptd("--sim", "--fast", "--no-dds", "--log-level", "error",
                  "--config", os.path.join(SOURCE_DIR, "config", CFG[shaft]),
                  "--scenario", os.path.join(SOURCE_DIR, "config", "scenarios", name + ".yaml"), "--record", str(d))
        assert r.returncode == 0, f"{name}: {r.stderr}"
        assert "motor runaway" not in r.stdout, f"{name}: a fault latched:\n{r.stdout}"
        trials = sorted(d.glob("trial-*.csv"))
        assert len(trials) == 3, f"{name}: {len(trials)} trials"
        a = subprocess.run([tool("gpt-analyze"), "--json", str(d)], capture_output=True, text=True, timeout=600)
        assert a.returncode == 0, a.stderr
        conds = json.loads(a.stdout)["conditions"]
        assert len(conds) == 1
        out[name] = {"dir": d, "fd": conds[0]["force_display"],
                     "csv": [pd.read_csv(t) for t in trials]}
    return out


def test_brake_only_about_4N_and_no_reeling(runs):
    r = runs["fd-free-space-brake-only"]
    first = r["csv"][0]
    away = first["true_pelvis_v_m_s"] > 0.05
    t = first["t_s"][away]
    steady = away & (first["t_s"] > t.iloc[0] + 0.5) & (first["t_s"] < t.iloc[-1] - 0.2)
    f = first["true_tension_N"][steady].mean()
    print(f"brake only: {f:.2f} N moving away (first move)")
    assert 3.5 <= f <= 4.5        # §2.5.1: "a force of about 4 N"
    for d in r["csv"]:
        assert (d["motor_cmd_A"] == 0).all()          # the motor is off the shaft: never driven
        # No reeling: the cable paid out stays out (θ never falls back).
        assert d["theta_rad"].iloc[-1] >= d["theta_rad"].max() - 0.05
    # Later moves: the unreeled cable is slack, nothing is felt.
    for d in r["csv"][1:]:
        assert d["true_tension_N"].max() < 0.5


def _reeled(d):
    return d["theta_rad"].iloc[-1] < 5.0 and d["theta_rad"].max() > 100.0


def test_motor_only_below_1N_with_taut_spikes_and_reeled(runs):
    fd = runs["fd-free-space-motor-only"]["fd"]
    m = fd["away_steady_N"]["mean"]
    print(f"motor only: {m:.2f} N steady, taut peaks {fd['taut_peak_N']}")
    assert m < 1.0                                   # §2.5.1: "an average force of less than 1 N"
    assert fd["taut_peak_N"]["mean"] > 5 * m         # the spikes when the cable first becomes taut
    for d in runs["fd-free-space-motor-only"]["csv"]:
        assert (d["brake_cmd_A"] == 0).all()         # the brake is off the shaft
        assert _reeled(d)


@pytest.mark.parametrize("name", ["fd-free-space-combined-slow", "fd-free-space-combined-fast"])
def test_combined_about_2N_and_slack_reeled_without_spikes(runs, name):
    fd = runs[name]["fd"]
    m = fd["away_steady_N"]["mean"]
    print(f"{name}: {m:.2f} N steady, taut peaks {fd['taut_peak_N']}, max back {fd['back_max_N']:.2f} N")
    assert 1.5 <= m <= 3.5                           # §2.5.1: "the average force felt is about 2 N"
    assert m > runs["fd-free-space-motor-only"]["fd"]["away_steady_N"]["mean"]   # the brake's friction is felt
    assert fd["back_max_N"] < 1.0                    # reeling the slack never yanks the hand
    for d in runs[name]["csv"]:
        assert _reeled(d)


@pytest.mark.parametrize("name,force", [("fd-constant-60N", 60.0), ("fd-constant-100N", 100.0)])
def test_constant_force_tracked_while_moving_away(runs, name, force):
    fd = runs[name]["fd"]
    st = fd["away_steady_N"]
    print(f"{name}: {st['mean']:.2f} ± {st['sd']:.2f} N")
    assert abs(st["mean"] - force) < 0.03 * force
    assert st["sd"] < 0.05 * force
    for d in runs[name]["csv"]:
        assert _reeled(d)                            # and the cable is reeled in at the appropriate times


def test_spring_and_damper_slopes_and_damper_noisier(runs):
    spring, damper = runs["fd-spring"]["fd"], runs["fd-damper"]["fd"]
    ks, cs = spring["force_vs_position_steady"], damper["force_vs_velocity_steady"]
    print(f"spring slope {ks['slope']:.1f} N/m (60), damper slope {cs['slope']:.1f} N·s/m (200)")
    assert abs(ks["slope"] - 60.0) < 0.05 * 60.0
    assert abs(cs["slope"] - 200.0) < 0.10 * 200.0
    # Noise about the commanded line over every sample moving away (Fig. 2.8):
    noise_s = spring["force_vs_position_away"]["residual_sd_N"]
    noise_d = damper["force_vs_velocity_away"]["residual_sd_N"]
    print(f"residual sd about the line: spring {noise_s:.2f} N, damper {noise_d:.2f} N ({noise_d / noise_s:.1f}x)")
    assert noise_d > 2.0 * noise_s


def test_force_display_plots(runs, tmp_path):
    for name in ("fd-free-space-combined-slow", "fd-constant-60N", "fd-spring", "fd-damper"):
        p = tmp_path / name
        r = subprocess.run([tool("gpt-analyze"), "--plots", str(p), str(runs[name]["dir"])],
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        svgs = sorted(x.name for x in p.glob("fd-*.svg"))
        assert svgs and all((p / s).stat().st_size > 0 for s in svgs), svgs


def _scenario(tmp_path, shaft, start, kind="force_display"):
    text = (f"end_time_s: 5\nrig:\n  kind: {kind}\n  spool_radius_m: 0.0127\n  brake_friction_Nm: 0.034\n"
            f"  brake_max_torque_Nm: 1.69\n  shaft: {shaft}\nwalk:\n  kind: hand\nscript:\n"
            f"  - {{t_s: 1, command: start, subject: 0, {start}}}\n")
    p = tmp_path / "s.yaml"
    p.write_text(text)
    return str(p)


def test_motor_alone_refuses_a_force_it_cannot_hold(tmp_path):
    _need(tool("gptd"))
    cfg = os.path.join(SOURCE_DIR, "config", CFG["motor_only"])
    r = _gptd("--check-config", "--config", cfg,
              "--scenario", _scenario(tmp_path, "motor_only", "force_N: 60, haptic: constant_force"))
    assert r.returncode == 3
    assert "beyond what the motor alone can hold (the brake is disconnected)" in r.stderr, r.stderr
    assert "script[0]" in r.stderr
    # 20 N is within 0.35 N·m / 1.27 cm = 27.56 N, but the motor never resists.
    r = _gptd("--check-config", "--config", cfg,
              "--scenario", _scenario(tmp_path, "motor_only", "force_N: 20, haptic: constant_force"))
    assert r.returncode == 3 and "needs an actuator that is disconnected from the shaft" in r.stderr, r.stderr
    # Free space is what the motor alone displays.
    r = _gptd("--check-config", "--config", cfg,
              "--scenario", _scenario(tmp_path, "motor_only", "force_N: 0, haptic: free_space"))
    assert r.returncode == 0, r.stderr
    # The combined device holds 60 N (the brake does).
    r = _gptd("--check-config", "--config", os.path.join(SOURCE_DIR, "config", CFG["both"]),
              "--scenario", _scenario(tmp_path, "both", "force_N: 60, haptic: constant_force"))
    assert r.returncode == 0, r.stderr


def test_shaft_and_configuration_must_agree(tmp_path):
    _need(tool("gptd"))
    r = _gptd("--check-config", "--config", os.path.join(SOURCE_DIR, "config", CFG["both"]),
              "--scenario", _scenario(tmp_path, "motor_only", "force_N: 0, haptic: free_space"))
    assert r.returncode == 3
    assert "rig.shaft motor_only does not match" in r.stderr and "force_display.actuators both" in r.stderr


def test_shaft_option_is_validated(tmp_path):
    _need(tool("gptd"))
    r = _gptd("--check-config", "--scenario", _scenario(tmp_path, "motor_only", "force_N: 0", kind="gpt"))
    assert r.returncode == 3 and "rig.shaft" in r.stderr and "force_display" in r.stderr, r.stderr
    r = _gptd("--check-config", "--config", os.path.join(SOURCE_DIR, "config", CFG["both"]),
              "--scenario", _scenario(tmp_path, "sideways", "force_N: 0"))
    assert r.returncode == 3 and "rig.shaft" in r.stderr, r.stderr
    p = tmp_path / "b.yaml"
    p.write_text("end_time_s: 5\nrig:\n  kind: force_display\n  bearing_friction_Nm: 0.02\nwalk:\n  kind: hand\n")
    r = _gptd("--check-config", "--config", os.path.join(SOURCE_DIR, "config", CFG["both"]), "--scenario", str(p))
    assert r.returncode == 3 and "bearing_friction_Nm" in r.stderr and "brake_only or motor_only" in r.stderr
