"""Controller figures (gpt_analysis.controller) on synthetic recordings with hand-computed answers.

synth.make's gait: resisted stance [s, s + 0.6), unresisted [s + 0.5, s + 1.1) for
strides s = 1, 2, ...; resisted single stance k runs from the unresisted toe-off
(urto) to the resisted toe-off (rto), 0.5 s; the tension is the step's level from
urto + 0.06 to rto + 0.09 (530 samples). Single stance ends at the unresisted
heel strike, 0.1 s before rto (terminal double support), so 0.19 s of each step's
tension falls outside resisted single stance, and the 0.09 s after rto outside the
state machine's window (urto … rto)."""
import json
import math

import numpy as np
import pytest

import synth
from gpt_analysis import analyze, controller as C, evidence as E, verification as V
from gpt_analysis.recording import read_trial

AFTER_RTO_S = synth.BRAKE_AFTER_RTO_S + synth.RELEASE_LAG_S     # 0.09 s of tension after each resisted toe-off
OUTSIDE_SINGLE_S = 0.1 + AFTER_RTO_S                              # + the terminal double support
SEG = 530


def _figs(tmp_path, levels, edit=None, sim=True, **kw):
    cols, r, ur, ep = synth.make(levels, sim=sim, **kw)
    if edit:
        edit(cols, r, ur, ep)
    p = synth.write(str(tmp_path), 1, cols, backend="sim" if sim else "rig")
    tr = read_trial(p)
    ver = V.analyse_trial(tr)
    _src, force = V.force_signal(tr)
    return C.trial_figures(tr, ver, force, V.RESIDUAL_N), r, ur, ep


def test_peak_and_mean_over_intended_of_full_force_steps(tmp_path):
    # force_des_N = 500 × 0.1 A = 50 N while the brake is on: intended 50 N for every step.
    f, *_ = _figs(tmp_path, [40.0, 50.0, 60.0])
    assert f["full_force_steps"] == 3
    s = C.condition_figures([f])
    assert s["peak_over_intended"]["max"] == pytest.approx(1.2)
    assert s["peak_over_intended"]["mean"] == pytest.approx(1.0)
    assert s["mean_over_intended"] == pytest.approx((40 + 50 + 60) / 150)
    assert s["step_means_N"]["sd"] == pytest.approx(10.0)
    assert s["intended_N"]["mean"] == pytest.approx(50.0)


def test_gentle_start_steps_are_left_out(tmp_path):
    def gentle(cols, r, ur, ep):
        ton, toff, _F = ep[0]
        m = (cols["t_s"] >= ton - 1e-9) & (cols["t_s"] < toff - 1e-9)
        cols["force_des_N"] = np.where(m, 50.0 / 3, cols["force_des_N"])    # first step: 1/3 of the force
    f, *_ = _figs(tmp_path, [20.0, 50.0, 60.0], edit=gentle)
    assert f["full_force_steps"] == 2
    s = C.condition_figures([f])
    assert s["peak_over_intended"]["max"] == pytest.approx(1.2)
    assert s["peak_over_intended"]["mean"] == pytest.approx(1.1)
    assert s["mean_over_intended"] == pytest.approx(110 / 100)


def test_wrong_phase_impulse_per_trial_and_stride(tmp_path):
    levels = [40.0, 50.0, 60.0]
    f, r, ur, _ = _figs(tmp_path, levels)
    # Each step's level for 0.19 s outside resisted single stance (100 samples of terminal double
    # support, 90 after the resisted toe-off); nothing else carries tension.
    assert f["wrong_phase_impulse_Ns"] == pytest.approx(sum(OUTSIDE_SINGLE_S * F for F in levels), abs=1e-9)
    assert f["wrong_phase_above_residual_Ns"] == pytest.approx(
        sum(OUTSIDE_SINGLE_S * (F - V.RESIDUAL_N) for F in levels), abs=1e-9)
    assert f["outside_window_impulse_Ns"] == pytest.approx(sum(AFTER_RTO_S * F for F in levels), abs=1e-9)
    assert f["resisted_strides"] == len(r) == 4
    s = C.condition_figures([f, f])
    assert s["wrong_phase_per_stride_Ns"] == pytest.approx(sum(OUTSIDE_SINGLE_S * F for F in levels) / 4, abs=1e-9)
    assert s["outside_window_per_stride_Ns"] == pytest.approx(sum(AFTER_RTO_S * F for F in levels) / 4, abs=1e-9)
    assert s["wrong_phase_impulse_Ns"]["n"] == 2


def test_drag_outside_stance_counts_as_wrong_phase(tmp_path):
    # A 2 N drag everywhere but the resisted segments. By hand, 3 strides: r [1, 1.6), [2, 2.6),
    # [3, 3.6); ur [1.5, 2.1), [2.5, 3.1), [3.5, 4.1); the walk 1.0 … 4.1 s (3.101 s of samples).
    # Resisted single stance [1.0, 1.5), [2.1, 2.5), [3.1, 3.5): 1.3 s, so 1.801 s outside, of
    # which the steps' tension [2.5, 2.69) and [3.5, 3.69) covers 0.38 s: drag over 1.421 s.
    # The window urto … rto: [2.1, 2.6), [3.1, 3.6) (the first stance follows no unresisted
    # toe-off): 2.101 s outside, 0.18 s of it under a step's tension: drag over 1.921 s.
    f0, r, ur, _ = _figs(tmp_path / "a", [50.0, 50.0])
    f1, *_ = _figs(tmp_path / "b", [50.0, 50.0], base_tension_N=2.0)
    assert f1["wrong_phase_impulse_Ns"] - f0["wrong_phase_impulse_Ns"] == pytest.approx(2.0 * 1.421, abs=1e-6)
    assert f1["outside_window_impulse_Ns"] - f0["outside_window_impulse_Ns"] == pytest.approx(2.0 * 1.921, abs=1e-6)
    assert f1["wrong_phase_above_residual_Ns"] == pytest.approx(f0["wrong_phase_above_residual_Ns"], abs=1e-9)


def test_positive_work_only_toward_the_device_under_tension(tmp_path):
    f, r, ur, ep = _figs(tmp_path / "a", [50.0, 50.0, 50.0])
    assert f["positive_work_J"] == 0.0            # walking away (+1.2 m/s): the cable only takes energy
    assert f["negative_work_J"] == pytest.approx(-3 * SEG * synth.DT * 50.0 * 1.2, rel=1e-9)

    def step_back(cols, r, ur, ep):
        rto = r[1][1]
        m = (cols["t_s"] >= rto - 1e-9) & (cols["t_s"] < rto + 0.05 - 1e-9)   # 50 samples, under 50 N
        cols["true_pelvis_v_m_s"] = np.where(m, -0.5, cols["true_pelvis_v_m_s"])
    g, *_ = _figs(tmp_path / "b", [50.0, 50.0, 50.0], edit=step_back)
    assert g["positive_work_J"] == pytest.approx(50 * synth.DT * 50.0 * 0.5, rel=1e-9)
    s = C.condition_figures([f, g])
    assert s["positive_work_max_J"] == pytest.approx(g["positive_work_J"])


def test_slack_fraction_of_the_walk(tmp_path):
    f, r, ur, _ = _figs(tmp_path, [50.0, 50.0, 50.0])
    walk = int(round((ur[-1][1] - r[0][0]) / synth.DT)) + 1
    assert f["walk_samples"] == walk
    assert f["slack_samples"] == walk - 3 * SEG      # zero tension everywhere but the resisted segments
    s = C.condition_figures([f])
    assert s["slack_fraction"] == pytest.approx((walk - 3 * SEG) / walk)
    assert s["slack_level_N"] == C.SLACK_N == 0.05


def test_delay_split_adds_up_to_onset_and_termination(tmp_path):
    f, *_ = _figs(tmp_path, [50.0, 50.0])
    s = C.condition_figures([f])["delay_split_s"]
    assert s["onset_command_s"]["mean"] == pytest.approx(synth.BRAKE_AFTER_URTO_S)
    assert s["onset_force_s"]["mean"] == pytest.approx(synth.ONSET_LAG_S)
    assert s["termination_command_s"]["mean"] == pytest.approx(synth.BRAKE_AFTER_RTO_S)
    assert s["termination_force_s"]["mean"] == pytest.approx(synth.RELEASE_LAG_S)


def test_half_force_times_of_a_step(tmp_path):
    # The step tension is at its level (≥ half of the 50 N asked) from brake on + ONSET_LAG_S to
    # brake off + RELEASE_LAG_S, as it is above the residual.
    f, *_ = _figs(tmp_path, [40.0, 50.0, 60.0])
    s = C.condition_figures([f])["delay_split_s"]
    assert s["onset_half_force_s"]["n"] == 3 and s["termination_half_force_s"]["n"] == 3
    assert s["onset_half_force_s"]["mean"] == pytest.approx(synth.BRAKE_AFTER_URTO_S + synth.ONSET_LAG_S)
    assert s["termination_half_force_s"]["mean"] == pytest.approx(synth.BRAKE_AFTER_RTO_S + synth.RELEASE_LAG_S)


def test_half_force_times_do_not_depend_on_the_drag(tmp_path):
    # A 5 N drag (above the 4.5 N residual level) from 50 ms before each brake command to the
    # tension's rise: the residual-level onset now falls on the brake command, 40 ms early; the
    # half-force onset stays where the force really rose.
    def drag(cols, r, ur, ep):
        t = cols["t_s"]
        for ton, _toff, _F in ep:
            m = (t >= ton - 0.05 - 1e-9) & (t < ton + synth.ONSET_LAG_S - 1e-9)
            cols["true_tension_N"] = np.where(m, 5.0, cols["true_tension_N"])
    f, *_ = _figs(tmp_path, [50.0, 50.0], edit=drag)
    s = C.condition_figures([f])["delay_split_s"]
    assert s["onset_force_s"]["mean"] == pytest.approx(0.0, abs=1e-9)
    assert s["onset_half_force_s"]["mean"] == pytest.approx(synth.BRAKE_AFTER_URTO_S + synth.ONSET_LAG_S)
    assert s["termination_half_force_s"]["mean"] == pytest.approx(synth.BRAKE_AFTER_RTO_S + synth.RELEASE_LAG_S)


def test_without_truth_only_the_step_figures(tmp_path):
    f, *_ = _figs(tmp_path, [40.0, 50.0, 60.0], sim=False, load_cell=lambda t, T: T)
    assert f["truth"] is False and f["full_force_steps"] == 3
    s = C.condition_figures([f])
    assert s["truth"] is False
    assert s["peak_over_intended"]["max"] == pytest.approx(1.2)
    for k in ("wrong_phase_impulse_Ns", "wrong_phase_per_stride_Ns", "positive_work_J", "slack_fraction"):
        assert s[k] is None


def test_json_and_text_carry_the_figures(tmp_path, capsys):
    cols, *_ = synth.make([40.0, 50.0, 60.0])
    synth.write(str(tmp_path), 1, cols, force_N=50.0)
    synth.write(str(tmp_path), 2, cols, force_N=50.0)
    assert analyze.main(["--json", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    c = doc["conditions"][0]["controller"]
    assert doc["slack_level_N"] == 0.05
    assert c["full_force_steps"] == 6 and len(c["per_trial"]) == 2
    assert c["peak_over_intended"]["max"] == pytest.approx(1.2)
    assert c["wrong_phase_per_stride_Ns"] == pytest.approx(OUTSIDE_SINGLE_S * 150 / 4, abs=1e-9)
    assert c["outside_window_per_stride_Ns"] == pytest.approx(AFTER_RTO_S * 150 / 4, abs=1e-9)
    assert analyze.main([str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "Controller figures" in text and "1.200" in text


def test_slack_level_option(tmp_path, capsys):
    cols, *_ = synth.make([50.0, 50.0], base_tension_N=0.3)
    synth.write(str(tmp_path), 1, cols, force_N=50.0)
    assert analyze.main(["--json", str(tmp_path)]) == 0
    low = json.loads(capsys.readouterr().out)["conditions"][0]["controller"]
    assert analyze.main(["--json", "--slack-N", "0.5", str(tmp_path)]) == 0
    high = json.loads(capsys.readouterr().out)["conditions"][0]["controller"]
    assert low["slack_samples"] == 0                  # 0.3 N is taut at 0.05 N ...
    assert high["slack_samples"] == high["walk_samples"] - 2 * SEG   # ... and slack at 0.5 N
    with pytest.raises(SystemExit):
        analyze.main(["--slack-N", "0", str(tmp_path)])


# ---------------------------------------------------------------- evidence machinery, without gptd

def test_variant_scenarios(tmp_path):
    src = synth.__file__.rsplit("/tests/", 1)[0]
    h = E.make_scenario(src, "healthy", 40, 2)
    starts = [c for c in h["script"] if c["command"] == "start"]
    assert [c["t_s"] for c in starts] == [1.0, 61.0]
    assert all(c["percent_bl"] == 40 and c["baseline_N"] == 140.0 for c in starts)
    assert len(h["script"]) == 6 and h["end_time_s"] == 300 - 3 * 60
    f = E.make_scenario(src, "fast", 20, 5)
    assert f["subject"]["cadence_steps_min"] == 132 and f["subject"]["speed_m_s"] == 1.5
    assert f["end_time_s"] == 300 and len(f["script"]) == 15
    p = E.make_scenario(src, "hemiparetic", 60, 5)
    assert p["subject"]["paretic_stance_scale"] == 1.2 and p["subject"]["stride_variability"] == 0.08
    assert p["subject"]["speed_m_s"] == 0.5
    assert [c["t_s"] for c in p["script"] if c["command"] == "start"] == [1.0, 96.0, 191.0, 286.0, 381.0]
    assert p["end_time_s"] == 190 + 3 * 95
    with pytest.raises(E.EvidenceError, match="unknown walker"):
        E.make_scenario(src, "runner", 40, 2)


def _cond(onset, term, ratio, peak, sd, residual=None, slack=0.01, wp=3.0, w=0.0):
    return {"intended_force_N": 56.0, "trials": 2, "onset_s": {"mean": onset}, "termination_s": {"mean": term},
            "residual_N": None if residual is None else {"mean": residual},
            "controller": {"mean_over_intended": ratio, "peak_over_intended": {"max": peak},
                           "step_means_N": {"sd": sd}, "slack_fraction": slack, "wrong_phase_per_stride_Ns": wp,
                           "outside_window_per_stride_Ns": wp / 2,
                           "positive_work_max_J": w,
                           "delay_split_s": {k: {"mean": 0.01} for k in ("onset_command_s", "onset_force_s",
                                                                         "termination_command_s",
                                                                         "termination_force_s")}}}


def test_cells_and_markdown():
    res = {"healthy": {
        0: {"seed": _cond(None, None, None, None, None, residual=4.9), "ours": _cond(None, None, None, None, None,
                                                                                    residual=2.4, wp=1.0)},
        40: {"seed": _cond(0.036, 0.103, 1.149, 1.53, 2.3, wp=14.0, w=1.5),
             "ours": _cond(0.045, 0.048, 0.988, 1.36, 2.4, wp=10.0, w=0.0)}}}
    rows = E.cells(res)
    by = {(r["level_pct"], r["metric"]): r for r in rows}
    assert by[(0, "residual_N")]["met"] is True and (40, "residual_N") not in by
    assert (0, "onset_ms") not in by
    assert by[(40, "onset_ms")]["ours"] == pytest.approx(45.0) and by[(40, "onset_ms")]["met"] is False
    assert by[(40, "termination_ms")]["met"] is True
    assert by[(40, "mean_error_pct")]["seed"] == pytest.approx(14.9)
    assert by[(40, "mean_error_pct")]["ours"] == pytest.approx(1.2) and by[(40, "mean_error_pct")]["met"] is True
    assert by[(40, "peak_ratio")]["met"] is False
    assert by[(40, "sigma_N")]["met"] is False                # 2.4 N > the seed's 2.3 N
    assert by[(40, "wrong_phase_Ns")]["met"] is True
    assert by[(40, "positive_work_J")]["met"] is True and by[(40, "slack_pct")]["met"] is None
    md = E.markdown(rows)
    lines = md.splitlines()
    assert lines[0].startswith("**healthy**")
    assert lines[2] == "| metric | target | 0 % BL (56 N) | 40 % BL (56 N) |"
    assert all(line.count("|") == lines[2].count("|") for line in lines[2:] if line.startswith("|"))
    assert "36.0 → 45.0 **no**" in md and "4.90 → 2.40 yes" in md
    assert not any(isinstance(r["ours"], float) and not math.isfinite(r["ours"]) for r in rows)
