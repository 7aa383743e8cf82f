"""Device verification of §3.4.1 / §3.5.1 (Tables 3.2, 3.3, Fig. 3.9) on one trial.

Definitions (the caption of Fig. 3.9 and §3.5.1; the same as the C++
validation in tests/integration/plant/analysis.hpp):

- brake episode: from the tick the brake command rises above 0 A
  (activation) to the first tick it is back at 0 A (release);
- detected force onset: the first sample from activation on whose force
  exceeds the residual level (4.5 N, the 0 % BL row of Table 3.3); detected
  force termination: the first sample from release on whose force is below it;
- intended onset: the actual unresisted toe-off nearest to activation, from
  0.3 s before it to 0.1 s after it (the brake is meant to act from URoff,
  Fig. 3.6; the toe switches open slightly before the actual toe-off,
  §3.5.1, so the brake may come on a few ms early); intended termination:
  the actual resisted toe-off nearest to release in the same window;
- force over a resisted step (Table 3.3): the samples from detected onset to
  detected termination ("the segments between the blue and red circles");
- held force (ours, not the seed's): the samples of a counted step from
  HELD_AFTER_S (0.3 s) after activation to release — the force the brake
  holds once the onset ramp (t_r = 60 ms, §3.3.3) and the field lag are
  over, i.e. what the brake calibration of §2.3.1 / Fig. 3.3 sets; Table 3.3's
  figure also averages the rise and the fall;
- heel-strike / toe-off delay (Table 3.2): from an actual contact edge to the
  nearest detected switch edge of the same direction within −0.1 … +0.3 s;
- only data while the person walks count (gait initiation to the end of the
  last step); at 0 % BL (no brake episodes) Table 3.3 uses all force samples
  while walking away.

"Actual" events come from the plant's truth columns (true_*_contact); a rig
recording has no truth, so intended events then come from the detected
switches and heel-strike/toe-off delays are not computed. "Detected" switch
edges are those the host received (r_stance / ur_stance: after the radio);
the C++ validation uses the wearable's mask before the radio, so its
heel-strike and toe-off delays are shorter by the radio's sampling and
latency (about 1/(2·radio_rate) + radio_latency_s, ≈ 13 ms at 100 Hz, 8 ms).

An episode without an unresisted toe-off in its window ("held without a
step"), or whose release has no resisted toe-off in its window ("released
before toe-off"), or that is not inside the walk, is counted apart and not
averaged into the force or delay statistics.

The C++ validation pools every brake episode inside the walk and takes the
intended events as the latest toe-off at most 0.3 s before activation or
release (an episode whose brake came on before the actual toe-off then has
no onset delay). :func:`condition_summary` reports those figures too, under
``all_walking_episodes``, so the two can be compared number for number.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from . import schema as S
from .recording import RecordingError, Trial

RESIDUAL_N = 4.5           # Table 3.3, 0 % BL: average residual force level (Fig. 3.9 caption)
INTENDED_BEFORE_S = 0.3    # intended event from this long before activation / release ...
INTENDED_AFTER_S = 0.1     # ... to this long after it
MATCH_BEFORE_S = 0.1       # detected edge searched from 0.1 s before ...
MATCH_AFTER_S = 0.3        # ... to 0.3 s after the actual edge
HELD_AFTER_S = 0.3         # held force: from this long after activation to release


@dataclass
class Episode:
    t_activate_s: float
    t_release_s: float
    t_onset_s: Optional[float]        # detected onset (None: force never exceeded the residual)
    t_termination_s: float            # detected termination
    t_intended_onset_s: Optional[float]
    t_intended_termination_s: Optional[float]
    kind: str                         # step | held_without_step | released_before_toe_off | not_walking
    mean_force_N: Optional[float]
    samples_N: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    # The C++ validation's intended events: latest toe-off at most 0.3 s before.
    t_latest_urto_s: Optional[float] = None
    t_latest_rto_s: Optional[float] = None
    held_N: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))

    @property
    def onset_delay_s(self) -> Optional[float]:
        if self.t_onset_s is None or self.t_intended_onset_s is None:
            return None
        return self.t_onset_s - self.t_intended_onset_s

    @property
    def termination_delay_s(self) -> Optional[float]:
        if self.t_intended_termination_s is None:
            return None
        return self.t_termination_s - self.t_intended_termination_s


@dataclass
class TrialVerification:
    trial: str
    force_source: str
    event_source: str                 # "truth" or "switches"
    walk_start_s: Optional[float]
    walk_end_s: Optional[float]
    walk_force_N: np.ndarray
    episodes: list
    heel_strike_s: list
    toe_off_s: list
    # actual (or, without truth, detected) edges, for plots
    actual_edges: dict
    detected_edges: dict


def force_signal(trial: Trial, source: str = "auto") -> tuple[str, np.ndarray]:
    """The cable force to analyse and the column it came from.

    auto: the load cell on a rig recording when the column has data, the
    plant's true tension in simulation (else the load cell if that is all
    there is)."""
    lc, tt = S.LOAD_CELL_N, S.TRUE_TENSION_N
    if source == "load_cell":
        order = [lc]
    elif source == "truth":
        order = [tt]
    elif source == "auto":
        order = [tt, lc] if trial.is_sim else [lc, tt]
    else:
        raise ValueError(f"unknown force source '{source}'")
    for c in order:
        if trial.has(c):
            f = trial.col(c)
            # Sensor columns may be empty between readings: hold the last value.
            if np.isnan(f).any():
                f = _hold(f)
            return c.name, f
    names = " or ".join(f"'{c.name}'" for c in order)
    raise RecordingError(f"{trial.csv_path}: no force column: needs {names} with data")


def _hold(x: np.ndarray) -> np.ndarray:
    """Sample-and-hold over empty fields (leading ones stay NaN)."""
    idx = np.where(~np.isnan(x), np.arange(len(x)), -1)
    np.maximum.accumulate(idx, out=idx)
    out = np.where(idx >= 0, x[np.maximum(idx, 0)], np.nan)
    return out


def edges(t: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rising (off→on) and falling (on→off) edges: time of the first sample in the new state."""
    b = np.nan_to_num(c, nan=0.0) > 0.5
    d = np.diff(b.astype(np.int8))
    k = np.nonzero(d)[0] + 1
    return t[k[d[k - 1] > 0]], t[k[d[k - 1] < 0]]


def _latest_before(ev: np.ndarray, t: float, win: float) -> Optional[float]:
    sel = ev[(ev <= t) & (t - ev <= win)]
    return float(sel[-1]) if len(sel) else None


def _nearest_in(ev: np.ndarray, t: float, before: float, after: float) -> Optional[float]:
    sel = ev[(ev >= t - before) & (ev <= t + after)]
    return float(sel[np.argmin(np.abs(sel - t))]) if len(sel) else None


def _match(actual: np.ndarray, detected: np.ndarray) -> list:
    out = []
    for a in actual:
        cand = detected[(detected >= a - MATCH_BEFORE_S) & (detected <= a + MATCH_AFTER_S)]
        if len(cand):
            d = cand - a
            out.append(float(d[np.argmin(np.abs(d))]))
    return out


def analyse_trial(trial: Trial, residual_N: float = RESIDUAL_N, force_source: str = "auto",
                  held_after_s: float = HELD_AFTER_S) -> TrialVerification:
    t = trial.t
    src, force = force_signal(trial, force_source)
    brake = np.nan_to_num(trial.col(S.BRAKE_CMD_A), nan=0.0)
    have_truth = trial.has(S.TRUE_R_CONTACT) and trial.has(S.TRUE_UR_CONTACT)
    have_switches = trial.has(S.R_STANCE) and trial.has(S.UR_STANCE)
    det = {}
    if have_switches:
        det["r_on"], det["r_off"] = edges(t, trial.col(S.R_STANCE))
        det["ur_on"], det["ur_off"] = edges(t, trial.col(S.UR_STANCE))
    act = {}
    if have_truth:
        act["r_on"], act["r_off"] = edges(t, trial.col(S.TRUE_R_CONTACT))
        act["ur_on"], act["ur_off"] = edges(t, trial.col(S.TRUE_UR_CONTACT))
        event_source = "truth"
    elif have_switches:
        act = dict(det)
        event_source = "switches"
    else:
        raise RecordingError(f"{trial.csv_path}: no gait events: needs 'true_r_contact'/'true_ur_contact' "
                             f"or 'r_stance'/'ur_stance' with data")

    # The walk: from the first gait event to the end of the last step (the
    # last contact edge, or the last non-zero AP-GRF sample in simulation).
    all_edges = np.concatenate([act[k] for k in ("r_on", "r_off", "ur_on", "ur_off")])
    if len(all_edges):
        walk0, walk1 = float(all_edges.min()), float(all_edges.max())
        if have_truth and trial.has(S.TRUE_GRF_R_N) and trial.has(S.TRUE_GRF_UR_N):
            g = (np.abs(np.nan_to_num(trial.col(S.TRUE_GRF_R_N))) > 0) | (
                np.abs(np.nan_to_num(trial.col(S.TRUE_GRF_UR_N))) > 0)
            if g.any():
                walk1 = max(walk1, float(t[np.nonzero(g)[0][-1]]))
    else:
        walk0 = walk1 = None

    def walking(k: int) -> bool:
        return walk0 is not None and walk0 <= t[k] <= walk1

    walk_force = force[(t >= walk0) & (t <= walk1)] if walk0 is not None else np.zeros(0)
    walk_force = walk_force[~np.isnan(walk_force)]

    hs, to = [], []
    if have_truth and have_switches:
        hs = _match(act["r_on"], det["r_on"]) + _match(act["ur_on"], det["ur_on"])
        to = _match(act["r_off"], det["r_off"]) + _match(act["ur_off"], det["ur_off"])

    episodes = []
    n = len(t)
    on = brake > 0.0
    k = 1
    while k < n:
        if not (not on[k - 1] and on[k]):
            k += 1
            continue
        ka = k
        kr = ka
        while kr < n and on[kr]:
            kr += 1
        if kr >= n:
            break                      # still braking at the end of the recording
        kon = ka
        while kon < kr and not force[kon] > residual_N:
            kon += 1
        koff = kr
        while koff < n and not force[koff] < residual_N:
            koff += 1
        if koff >= n:
            break                      # force never fell below the residual level
        io = _nearest_in(act["ur_off"], t[ka], INTENDED_BEFORE_S, INTENDED_AFTER_S)
        it = _nearest_in(act["r_off"], t[kr], INTENDED_BEFORE_S, INTENDED_AFTER_S)
        if not (walking(ka) and walking(koff)):
            kind = "not_walking"
        elif io is None:
            kind = "held_without_step"
        elif it is None:
            kind = "released_before_toe_off"
        else:
            kind = "step"
        seg = force[kon:koff] if kon < kr else np.zeros(0)
        held = force[ka:kr][t[ka:kr] >= t[ka] + held_after_s - 1e-9]
        episodes.append(Episode(float(t[ka]), float(t[kr]), float(t[kon]) if kon < kr else None, float(t[koff]),
                                io, it, kind, float(np.mean(seg)) if len(seg) else None, seg,
                                _latest_before(act["ur_off"], t[ka], 0.3), _latest_before(act["r_off"], t[kr], 0.3),
                                held[~np.isnan(held)]))
        k = koff + 1
    return TrialVerification(trial.name, src, event_source, walk0, walk1, walk_force, episodes, hs, to, act, det)


def stat(values) -> dict:
    """{mean, sd, n}: sd with n − 1 (as the seed's μ ± σ); null where undefined."""
    v = np.asarray([x for x in values if x is not None], dtype=float)
    v = v[~np.isnan(v)]
    n = int(len(v))
    return {"mean": float(np.mean(v)) if n else None, "sd": float(np.std(v, ddof=1)) if n > 1 else None, "n": n}


def condition_summary(results: list, intended_force_N: Optional[float]) -> dict:
    """Pool the trials of one condition into the Table 3.2 / 3.3 figures."""
    steps = [e for r in results for e in r.episodes if e.kind == "step"]
    apart = {}
    for r in results:
        for e in r.episodes:
            if e.kind != "step":
                apart[e.kind] = apart.get(e.kind, 0) + 1
    walk = np.concatenate([r.walk_force_N for r in results]) if results else np.zeros(0)
    zero = intended_force_N is not None and intended_force_N == 0.0
    samples = np.concatenate([e.samples_N for e in steps]) if steps else np.zeros(0)
    held = [e.held_N for e in steps if len(e.held_N)]
    out = {
        "held_force_N": stat(np.concatenate(held) if held else np.zeros(0)),
        "held_step_means_N": stat([float(np.mean(h)) for h in held]),
        "force_N": stat(walk) if zero and not steps else stat(samples),
        "force_step_means_N": stat([e.mean_force_N for e in steps]),
        "onset_s": stat([e.onset_delay_s for e in steps]),
        "termination_s": stat([e.termination_delay_s for e in steps]),
        "residual_N": stat(walk) if zero else None,
        "heel_strike_s": stat([d for r in results for d in r.heel_strike_s]),
        "toe_off_s": stat([d for r in results for d in r.toe_off_s]),
        "steps": len(steps),
        "counted_apart": apart,
        "all_walking_episodes": _all_walking(results),
    }
    return out


def _all_walking(results: list) -> dict:
    """The figures as tests/integration/plant/analysis.hpp defines them: every
    brake episode inside the walk pooled; onset from the latest unresisted
    toe-off ≤ 0.3 s before activation (when the force rose before release),
    termination from the latest resisted toe-off ≤ 0.3 s before release."""
    eps = [e for r in results for e in r.episodes if e.kind != "not_walking"]
    on = [e.t_onset_s - e.t_latest_urto_s for e in eps if e.t_onset_s is not None and e.t_latest_urto_s is not None]
    off = [e.t_termination_s - e.t_latest_rto_s for e in eps if e.t_latest_rto_s is not None]
    samples = np.concatenate([e.samples_N for e in eps]) if eps else np.zeros(0)
    return {"episodes": len(eps), "force_N": stat(samples), "onset_s": stat(on), "termination_s": stat(off)}
