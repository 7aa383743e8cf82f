"""Device verification (Tables 3.2, 3.3) on synthetic recordings with hand-computed answers."""
import hashlib
import json
import math
import os

import numpy as np
import pytest

import synth
from gpt_analysis import analyze, verification as V
from gpt_analysis.recording import read_trial

ONSET = synth.BRAKE_AFTER_URTO_S + synth.ONSET_LAG_S        # 0.060 s by construction
TERM = synth.BRAKE_AFTER_RTO_S + synth.RELEASE_LAG_S        # 0.090 s
SEG_SAMPLES = 530   # (2.6 + 0.03 + 0.06) − (2.1 + 0.02 + 0.04) = 0.53 s at 1 ms per resisted step


def _one(tmp_path, levels, **kw):
    meta = {k: kw.pop(k) for k in ("force_N", "backend") if k in kw}
    cols, r, ur, ep = synth.make(levels, **kw)
    p = synth.write(str(tmp_path), 1, cols, **meta)
    return read_trial(p), r, ur, ep


def test_delays_and_force_of_constant_steps(tmp_path):
    tr, r, ur, ep = _one(tmp_path, [50.0, 50.0, 50.0])
    res = V.analyse_trial(tr)
    assert res.force_source == "true_tension_N" and res.event_source == "truth"
    assert [e.kind for e in res.episodes] == ["step"] * 3
    for e in res.episodes:
        assert e.onset_delay_s == pytest.approx(ONSET, abs=1e-9)
        assert e.termination_delay_s == pytest.approx(TERM, abs=1e-9)
        assert len(e.samples_N) == SEG_SAMPLES
        assert e.mean_force_N == pytest.approx(50.0)
    # 4 strides: 8 heel strikes and 8 toe offs, all at the constructed delays.
    assert len(res.heel_strike_s) == 8 and len(res.toe_off_s) == 8
    assert np.allclose(res.heel_strike_s, synth.HS_DELAY_S, atol=1e-9)
    assert np.allclose(res.toe_off_s, synth.TO_DELAY_S, atol=1e-9)


def test_pooled_sd_and_sd_of_step_means(tmp_path):
    levels = [40.0, 50.0, 60.0]
    tr, *_ = _one(tmp_path, levels, residual_ripple_N=2.0)
    s = V.condition_summary([V.analyse_trial(tr)], 56.0)
    # Every step's ±2 N ripple over an even number of samples averages out.
    assert s["force_step_means_N"]["mean"] == pytest.approx(50.0)
    assert s["force_step_means_N"]["sd"] == pytest.approx(10.0)          # sd of 40, 50, 60
    assert s["force_step_means_N"]["n"] == 3
    n = 3 * SEG_SAMPLES
    vals = np.concatenate([np.tile([L + 2.0, L - 2.0], SEG_SAMPLES // 2) for L in levels])
    assert s["force_N"]["n"] == n
    assert s["force_N"]["mean"] == pytest.approx(50.0)
    # By hand: Σ(x−50)² = 530·(100+0+100) + 1590·4, over n − 1.
    assert s["force_N"]["sd"] == pytest.approx(math.sqrt((530 * 200 + 1590 * 4) / (n - 1)))
    assert s["force_N"]["sd"] == pytest.approx(np.std(vals, ddof=1))
    assert s["residual_N"] is None


def test_episodes_without_a_step_are_counted_apart(tmp_path):
    # Stride 1: a regular step. Stride 2: released at 3.40 s, before the resisted
    # toe-off at 3.60 s. After stride 1: brake on at 2.75 s, 0.65 s after the last
    # unresisted toe-off (held without a step).
    extra = [(3.12, 3.40, 70.0), (2.75, 2.85, 90.0)]
    tr, *_ = _one(tmp_path, [50.0, None, 50.0], extra_episodes=extra)
    res = V.analyse_trial(tr)
    kinds = sorted(e.kind for e in res.episodes)
    assert kinds == ["held_without_step", "released_before_toe_off", "step", "step"]
    s = V.condition_summary([res], 50.0)
    assert s["counted_apart"] == {"held_without_step": 1, "released_before_toe_off": 1}
    assert s["force_N"]["mean"] == pytest.approx(50.0)      # 70 N and 90 N not averaged in
    assert s["onset_s"]["n"] == 2 and s["termination_s"]["n"] == 2


def test_zero_bl_uses_all_walking_samples(tmp_path):
    tr, r, ur, _ = _one(tmp_path, [None, None], base_tension_N=4.0, force_N=0.0)
    res = V.analyse_trial(tr)
    assert res.episodes == []
    # Walk: first actual edge (resisted heel strike at 1.0 s) to the last (unresisted toe off).
    assert res.walk_start_s == pytest.approx(r[0][0]) and res.walk_end_s == pytest.approx(ur[-1][1])
    s = V.condition_summary([res], 0.0)
    n = int(round((ur[-1][1] - r[0][0]) / synth.DT)) + 1
    assert s["residual_N"] == {"mean": pytest.approx(4.0), "sd": pytest.approx(0.0, abs=1e-12), "n": n}
    assert s["force_N"] == s["residual_N"]


def test_load_cell_on_a_rig_recording_with_empty_fields(tmp_path):
    # Rig: no truth columns; the load cell reports every 16 ms (62.5 Hz), empty between.
    def lc(t, tension):
        out = np.full(len(t), np.nan)
        out[::16] = tension[::16]
        return out
    cols, r, ur, _ = synth.make([50.0, 50.0], sim=False, load_cell=lc)
    p = synth.write(str(tmp_path), 1, cols, backend="daq")
    res = V.analyse_trial(read_trial(p))
    assert res.force_source == "load_cell_N"
    assert res.event_source == "switches"    # no truth: intended events from the detected switches
    assert res.heel_strike_s == [] and res.toe_off_s == []
    assert [e.kind for e in res.episodes] == ["step", "step"]
    for e in res.episodes:
        # Sample-and-hold at 16 ms: onset late by up to 15 ms; intended onset is the
        # detected toe off, 5 ms before the actual one.
        assert ONSET + 0.005 - 1e-9 <= e.onset_delay_s <= ONSET + 0.005 + 0.016


def test_sim_prefers_truth_over_load_cell(tmp_path):
    cols, *_ = synth.make([50.0], load_cell=lambda t, x: x + 10.0)
    p = synth.write(str(tmp_path), 1, cols)
    tr = read_trial(p)
    assert V.analyse_trial(tr).force_source == "true_tension_N"
    assert V.analyse_trial(tr, force_source="load_cell").force_source == "load_cell_N"


def test_missing_force_column_is_named(tmp_path):
    cols, *_ = synth.make([50.0], sim=False, with_sensor_columns=False)
    p = synth.write(str(tmp_path), 1, cols, backend="daq")
    with pytest.raises(ValueError, match="load_cell_N"):
        V.analyse_trial(read_trial(p))


def _digest(d):
    h = hashlib.sha256()
    for root, _dirs, files in sorted(os.walk(d)):
        for f in sorted(files):
            with open(os.path.join(root, f), "rb") as fh:
                h.update(f.encode() + fh.read())
    return h.hexdigest()


def test_cli_json_has_the_documented_keys(tmp_path, run_tool):
    rec = tmp_path / "rec"
    for i, L in enumerate((28.0, 56.0), start=1):
        cols, *_ = synth.make([L, L, L], grf=synth.half_sine_grf())
        synth.write(str(rec), i, cols, force_N=L)
    before = _digest(rec)
    out = run_tool("gpt-analyze", "--json", "--plots", str(tmp_path / "plots"), str(rec))
    assert out.returncode == 0, out.stderr
    assert _digest(rec) == before, "inputs must not change"
    rep = json.loads(out.stdout)
    assert [c["name"] for c in rep["conditions"]] == ["28 N", "56 N"]
    for c, L in zip(rep["conditions"], (28.0, 56.0)):
        for k in ("name", "intended_force_N", "trials", "force_N", "onset_s", "termination_s", "residual_N",
                  "heel_strike_s", "toe_off_s", "pilot"):
            assert k in c, k
        assert c["intended_force_N"] == L and c["trials"] == 1
        assert set(c["force_N"]) == {"mean", "sd", "n"}
        assert c["force_N"]["mean"] == pytest.approx(L)
        assert c["onset_s"]["mean"] == pytest.approx(ONSET, abs=1e-9)
        assert c["termination_s"]["mean"] == pytest.approx(TERM, abs=1e-9)
        assert c["residual_N"] is None
        assert c["heel_strike_s"]["mean"] == pytest.approx(synth.HS_DELAY_S, abs=1e-9)
        assert c["toe_off_s"]["mean"] == pytest.approx(synth.TO_DELAY_S, abs=1e-9)
        assert c["force_source"] == "true_tension_N"
    plots = sorted(os.listdir(tmp_path / "plots"))
    for stem in ("fig3.9-trial-28-N", "fig3.9-trial-56-N", "fig3.11-peak-propulsion", "fig3.12-propulsion-impulse",
                 "fig3.13-asymmetry"):
        assert f"{stem}.svg" in plots and f"{stem}.png" in plots
    with open(tmp_path / "plots" / "fig3.13-asymmetry.svg", encoding="utf-8") as f:
        assert f.read().lstrip().startswith("<?xml")
    # A second run into the same directory refuses to overwrite the figures.
    again = run_tool("gpt-analyze", "--plots", str(tmp_path / "plots"), str(rec))
    assert again.returncode == 1 and "not overwriting" in again.stderr


def test_cli_text_table_names_the_force_source(tmp_path, run_tool):
    cols, *_ = synth.make([50.0, 50.0])
    synth.write(str(tmp_path), 1, cols)
    out = run_tool("gpt-analyze", str(tmp_path))
    assert out.returncode == 0, out.stderr
    assert "force from: true_tension_N" in out.stdout
    assert "50.00 ± 0.00 (1060)" in out.stdout and "0.060 ± 0.000 (2)" in out.stdout


def test_cli_errors_name_the_file(tmp_path, run_tool):
    out = run_tool("gpt-analyze", str(tmp_path / "nope"))
    assert out.returncode == 1 and "nope: no such file or directory" in out.stderr
    cols, *_ = synth.make([50.0])
    p = synth.write(str(tmp_path), 1, cols)
    os.remove(p[:-4] + ".yaml")
    out = run_tool("gpt-analyze", p)
    assert out.returncode == 1 and "trial-0001.yaml: missing" in out.stderr
    out = run_tool("gpt-analyze", "--group-by", "colour", str(tmp_path))
    assert out.returncode == 2 and "colour" in out.stderr


def test_group_by_subject_and_reference(tmp_path):
    trials = []
    for i, (L, subj) in enumerate(((0.0, 1), (56.0, 1), (56.0, 2)), start=1):
        cols, *_ = synth.make([L or None, L or None], grf=synth.half_sine_grf(prop_r_N=100 + L))
        trials.append(read_trial(synth.write(str(tmp_path), i, cols, force_N=L, subject=subj)))
    rep = analyze.analyse(trials, ["force", "subject"], 4.5, "auto", None, 999, 1, None)
    names = [c["name"] for c in rep["conditions"]]
    assert names == ["0 N / subject 1", "56 N / subject 1", "56 N / subject 2"]
    assert rep["conditions"][1]["pilot"]["vs_reference"]["reference"] == "0 N / subject 1"
    with pytest.raises(ValueError, match="no such condition"):
        analyze.analyse(trials, ["force"], 4.5, "auto", None, 999, 1, "99 N")


def test_force_display_spring_slope_and_haptic_column(tmp_path):
    # Hand away at 0.3 m/s for 5 s and back; a 40 N/m spring from Start: F = 40·x away, 0 back.
    t = np.round(np.arange(0.0, 10.0 + 1e-9, synth.DT), 6)
    v = np.where(t < 5.0, 0.3, -0.3)
    x = np.where(t < 5.0, 0.3 * t, 1.5 - 0.3 * (t - 5.0))
    F = np.where(v > 0, 40.0 * x, 0.0)
    n = len(t)
    cols = {k: np.zeros(n) for k in synth.BASE}
    cols.update({"t_s": t, "state": np.full(n, "NonResisting"), "haptic": np.full(n, 2.0),
                 "true_tension_N": F, "true_pelvis_x_m": 0.2 + x, "true_pelvis_v_m_s": v})
    synth.write(str(tmp_path), 1, cols, force_N=0.0, profile="force_display")
    rep = analyze.analyse([read_trial(str(tmp_path / "trial-0001.csv"))], ["force", "profile", "haptic"], 4.5,
                          "auto", None, 99, 1, None)
    c = rep["conditions"][0]
    assert c["name"] == "0 N / spring" and c["pilot"] is None and c["force_N"] is None
    fd = c["force_display"]
    assert fd["haptic"] == "spring"
    assert fd["force_vs_position_away"]["slope"] == pytest.approx(40.0)
    assert fd["force_vs_position_away"]["residual_sd_N"] == pytest.approx(0.0, abs=1e-9)
    assert fd["back_N"]["mean"] == pytest.approx(0.0)
    assert fd["away_max_N"] == pytest.approx(40.0 * 0.3 * 4.999, rel=1e-3)
    assert "Force display" in analyze.text_report(rep)
