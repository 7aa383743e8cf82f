"""Controller figures: how well the force follows the command and what the cable does outside it.

Computed per trial from gptd's recording (docs/recording.md) and pooled per
condition; documented in docs/analysis.md ("Controller figures").

Per resisted step (the counted steps of :mod:`verification`: from detected
onset to detected termination of the tension, Fig. 3.9):

- intended force of a step: the largest ``force_des_N`` while its brake was on
  (what the core asked after the ramp). Only **full-force steps** count: those
  whose intended force is at least 99 % of the largest the trial asked, so the
  gentle start's k/N steps (``supervisor.gentle_start_steps``) are left out,
  as in ``tests/integration/plant/test_control_options.cpp``;
- peak / intended: the largest force sample of the step over its intended force
  (max and mean over the steps);
- mean / intended: Σ force / Σ intended over every sample of the steps (the C++
  test's ``mean_ratio``);
- σ: the sd of the per-step mean forces (N, step to step).

From the plant's truth (``true_r_contact``, ``true_ur_contact``,
``true_tension_N``, ``true_pelvis_v_m_s``; a rig recording has none, and these
figures are then null):

- wrong-phase impulse: ∫ T dt over the walk outside true resisted single-limb
  stance (``true_r_contact = 1`` and ``true_ur_contact = 0``), per trial and
  per resisted stride (true resisted heel strikes in the walk); also the part
  above the residual level, ∫ max(0, T − residual) dt, which leaves out the
  drag every tethered walk has. Single-limb stance ends at the unresisted heel
  strike, while the seed's state machine resists until the resisted toe-off
  (Fig. 3.6: Ron·URoff → Resisting … Roff), through the terminal double support
  of the push-off; so also the impulse outside that window — the resisted
  foot down after the unresisted toe-off that followed its heel strike — per
  trial and per stride (``outside_window_*``): what comes after the resisted
  toe-off and before the unresisted one;
- positive work on the person: the cable pulls the pelvis toward the device
  with T ≥ 0 and the pelvis moves at v (+ away), so the power the cable puts
  into the person is P = −T·v; W+ = ∫ max(0, −T·v) dt over the whole trial
  (positive only while the person moves toward the device under tension),
  W− = ∫ min(0, −T·v) dt the energy the device takes out;
- slack fraction: the share of the walk's samples with T below the slack level
  (0.05 N, as the C++ test's ``slack_ticks``).

The walk is :mod:`verification`'s: first gait event to the end of the last step.

Where the delays go (every counted step, as gpt-analyze's onset and
termination): onset = (brake command on − intended onset) + (force above the
residual − brake command on); termination = (brake command off − intended
termination) + (force below the residual − brake command off). The first part
is the gait detection (switch delay, radio, the core's decision), the second
the current ramp, the brake's field and the cable.

The residual level is Table 3.3's drag (4.5 N), so a controller whose drag is
at or above it "crosses" it as soon as anything adds to the drag, and one with
less drag crosses it later for the same rise. The half-force times do not
depend on the drag: per counted step, from the intended onset to the first
sample (from the brake command on) with the force at or above half the step's
intended force (``onset_half_force_s``), and from the intended termination to
the sample after the last one at or above it, up to the detected termination
(``termination_half_force_s``).
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from . import schema as S
from .recording import Trial
from .verification import TrialVerification, stat

FULL_FORCE_SHARE = 0.99    # a full-force step asks at least this share of the trial's largest force
SLACK_N = 0.05             # tests/integration/plant/test_control_options.cpp: slack below 0.05 N
TRUTH_COLUMNS = (S.TRUE_R_CONTACT, S.TRUE_UR_CONTACT, S.TRUE_TENSION_N, S.TRUE_PELVIS_V_M_S)


def _dt(t: np.ndarray) -> np.ndarray:
    """Time step of each sample (to the next one; the last repeats the one before)."""
    if len(t) < 2:
        return np.zeros(len(t))
    d = np.diff(t)
    return np.append(d, d[-1])


def _last_edge(t: np.ndarray, ev: np.ndarray) -> np.ndarray:
    """Per sample, the time of the latest edge at or before it (−inf before the first)."""
    ev = np.sort(np.asarray(ev, dtype=float))
    k = np.searchsorted(ev, t + 1e-9, side="right") - 1
    return np.where(k >= 0, ev[np.maximum(k, 0)] if len(ev) else -np.inf, -np.inf)


def _intended_N(t: np.ndarray, des: np.ndarray, e) -> float:
    """The intended force of an episode: the largest ``force_des_N`` while its brake was on."""
    on = (t >= e.t_activate_s - 1e-9) & (t < e.t_release_s - 1e-9)
    return float(des[on].max()) if on.any() else 0.0


def _half_force_times(t: np.ndarray, des: np.ndarray, force: np.ndarray, counted: list) -> dict:
    """Per counted step: intended onset → force at half the intended force, and intended
    termination → force below it for good (the module's docstring)."""
    rise, fall = [], []
    for e in counted:
        intended = _intended_N(t, des, e)
        if not intended > 0.0:
            continue
        seg = (t >= e.t_activate_s - 1e-9) & (t <= e.t_termination_s + 1e-9)
        above = np.flatnonzero(seg & (force >= 0.5 * intended))
        if len(above) == 0:
            continue
        if e.t_intended_onset_s is not None:
            rise.append(float(t[above[0]]) - e.t_intended_onset_s)
        if e.t_intended_termination_s is not None and above[-1] + 1 < len(t):
            fall.append(float(t[above[-1] + 1]) - e.t_intended_termination_s)
    return {"onset_half_force_s": rise, "termination_half_force_s": fall}


def trial_figures(trial: Trial, ver: TrialVerification, force: np.ndarray, residual_N: float,
                  slack_N: float = SLACK_N) -> dict:
    """The controller figures of one trial (``ver`` and ``force`` from verification.analyse_trial /
    force_signal of the same trial)."""
    t = trial.t
    des = np.nan_to_num(trial.col(S.FORCE_DES_N), nan=0.0) if trial.has(S.FORCE_DES_N) else np.zeros(len(t))
    run_max = float(des.max()) if len(des) else 0.0
    steps = []
    for e in ver.episodes:
        if e.kind != "step" or len(e.samples_N) == 0:
            continue
        intended = _intended_N(t, des, e)
        if run_max <= 0 or intended < FULL_FORCE_SHARE * run_max:
            continue
        seg = e.samples_N[~np.isnan(e.samples_N)]
        if len(seg) == 0:
            continue
        steps.append({"t_activate_s": e.t_activate_s, "intended_N": intended, "peak_N": float(seg.max()),
                      "mean_N": float(seg.mean()), "sum_N": float(seg.sum()), "samples": int(len(seg))})
    out = {"trial": trial.name, "full_force_steps": len(steps), "steps": steps}
    # Where the delays go, per counted step (all of them, as gpt-analyze's onset and termination).
    counted = [e for e in ver.episodes if e.kind == "step"]
    out["split"] = {
        "onset_command_s": [e.t_activate_s - e.t_intended_onset_s for e in counted
                            if e.t_intended_onset_s is not None and e.t_onset_s is not None],
        "onset_force_s": [e.t_onset_s - e.t_activate_s for e in counted
                          if e.t_intended_onset_s is not None and e.t_onset_s is not None],
        "termination_command_s": [e.t_release_s - e.t_intended_termination_s for e in counted
                                  if e.t_intended_termination_s is not None],
        "termination_force_s": [e.t_termination_s - e.t_release_s for e in counted
                                if e.t_intended_termination_s is not None],
        **_half_force_times(t, des, force, counted),
    }

    have_truth = all(trial.has(c) for c in TRUTH_COLUMNS)
    out["truth"] = have_truth
    if not have_truth:
        out.update({"wrong_phase_impulse_Ns": None, "wrong_phase_above_residual_Ns": None,
                    "outside_window_impulse_Ns": None, "resisted_strides": None,
                    "positive_work_J": None, "negative_work_J": None, "walk_samples": None, "slack_samples": None})
        return out
    T = np.nan_to_num(trial.col(S.TRUE_TENSION_N), nan=0.0)
    v = np.nan_to_num(trial.col(S.TRUE_PELVIS_V_M_S), nan=0.0)
    rc = np.nan_to_num(trial.col(S.TRUE_R_CONTACT), nan=0.0) > 0.5
    urc = np.nan_to_num(trial.col(S.TRUE_UR_CONTACT), nan=0.0) > 0.5
    dt = _dt(t)
    if ver.walk_start_s is not None:
        walk = (t >= ver.walk_start_s) & (t <= ver.walk_end_s)
    else:
        walk = np.zeros(len(t), bool)
    wrong = walk & ~(rc & ~urc)
    # The state machine's window (Fig. 3.6: Ron·URoff → Resisting … Roff): the
    # resisted foot down and the unresisted foot's last toe-off after the
    # resisted foot's last heel strike (single stance and the terminal double support).
    last_urto = _last_edge(t, ver.actual_edges.get("ur_off", np.zeros(0)))
    last_rhs = _last_edge(t, ver.actual_edges.get("r_on", np.zeros(0)))
    window = rc & (last_urto > last_rhs)
    late = walk & ~window
    r_on = ver.actual_edges.get("r_on", np.zeros(0))
    strides = int(np.sum((r_on >= ver.walk_start_s) & (r_on <= ver.walk_end_s))) if walk.any() else 0
    p = -T * v
    out.update({
        "wrong_phase_impulse_Ns": float(np.sum(T[wrong] * dt[wrong])),
        "wrong_phase_above_residual_Ns": float(np.sum(np.maximum(0.0, T[wrong] - residual_N) * dt[wrong])),
        "outside_window_impulse_Ns": float(np.sum(T[late] * dt[late])),
        "resisted_strides": strides,
        "positive_work_J": float(np.sum(np.maximum(0.0, p) * dt)),
        "negative_work_J": float(np.sum(np.minimum(0.0, p) * dt)),
        "walk_samples": int(walk.sum()),
        "slack_samples": int(np.sum(walk & (T < slack_N))),
    })
    return out


def _ratio(a: float, b: float) -> Optional[float]:
    return a / b if b else None


def condition_figures(per_trial: list, slack_N: float = SLACK_N) -> dict:
    """Pool the trials' figures of one condition."""
    steps = [s for f in per_trial for s in f["steps"]]
    peak = [s["peak_N"] / s["intended_N"] for s in steps]
    out = {
        "full_force_steps": len(steps),
        "peak_over_intended": {"max": max(peak) if peak else None, **stat(peak)},
        "mean_over_intended": _ratio(sum(s["sum_N"] for s in steps),
                                     sum(s["intended_N"] * s["samples"] for s in steps)) if steps else None,
        "step_means_N": stat([s["mean_N"] for s in steps]),
        "intended_N": stat([s["intended_N"] for s in steps]),
        "slack_level_N": slack_N,
        "delay_split_s": {k: stat([x for f in per_trial for x in f["split"][k]])
                          for k in ("onset_command_s", "onset_force_s", "termination_command_s",
                                    "termination_force_s", "onset_half_force_s", "termination_half_force_s")},
    }
    truth = [f for f in per_trial if f["truth"]]
    out["truth"] = bool(truth) and len(truth) == len(per_trial)
    if not out["truth"]:
        for k in ("wrong_phase_impulse_Ns", "wrong_phase_above_residual_Ns", "outside_window_impulse_Ns",
                  "positive_work_J", "negative_work_J"):
            out[k] = None
        out.update({"wrong_phase_per_stride_Ns": None, "wrong_phase_above_residual_per_stride_Ns": None,
                    "outside_window_per_stride_Ns": None,
                    "resisted_strides": None, "positive_work_max_J": None, "slack_fraction": None,
                    "walk_samples": None, "slack_samples": None})
    else:
        strides = sum(f["resisted_strides"] for f in truth)
        walk = sum(f["walk_samples"] for f in truth)
        slack = sum(f["slack_samples"] for f in truth)
        out.update({
            "wrong_phase_impulse_Ns": stat([f["wrong_phase_impulse_Ns"] for f in truth]),
            "wrong_phase_above_residual_Ns": stat([f["wrong_phase_above_residual_Ns"] for f in truth]),
            "wrong_phase_per_stride_Ns": _ratio(sum(f["wrong_phase_impulse_Ns"] for f in truth), strides),
            "wrong_phase_above_residual_per_stride_Ns": _ratio(
                sum(f["wrong_phase_above_residual_Ns"] for f in truth), strides),
            "outside_window_impulse_Ns": stat([f["outside_window_impulse_Ns"] for f in truth]),
            "outside_window_per_stride_Ns": _ratio(sum(f["outside_window_impulse_Ns"] for f in truth), strides),
            "resisted_strides": strides,
            "positive_work_J": stat([f["positive_work_J"] for f in truth]),
            "positive_work_max_J": max(f["positive_work_J"] for f in truth),
            "negative_work_J": stat([f["negative_work_J"] for f in truth]),
            "walk_samples": walk,
            "slack_samples": slack,
            "slack_fraction": _ratio(slack, walk),
        })
    out["per_trial"] = [{k: v for k, v in f.items() if k not in ("steps", "split")} for f in per_trial]
    return out
