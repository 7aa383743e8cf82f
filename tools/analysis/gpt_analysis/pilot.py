"""Pilot-study metrics of §3.4.2 (Figs. 3.11–3.13): peak propulsion and
propulsion impulse per step per leg, the asymmetry θ of eq. 3.4.1, and the
one-tailed Fisher–Pitman permutation test (scipy.stats.permutation_test).

Per-leg AP-GRF (+ = anterior, propulsion; − = braking, Fig. 3.8) comes from
the plant's truth columns (true_grf_r_N, true_grf_ur_N) or from a rig's
force-plate file next to the trial (trial-NNNN-plate.csv; columns in
gpt_analysis.schema.PLATE). A step is one stance: with truth, heel strike to
toe off of true_*_contact, both inside the recording; from force plates, a
stretch where |AP-GRF| exceeds PLATE_THRESHOLD_N (gaps shorter than
PLATE_GAP_S joined, the zero crossing between braking and propulsion) that
does not touch either end of the file. Peak propulsion is the largest
anterior AP-GRF of the step; the propulsion impulse p is the time integral of
its anterior part (the shaded area of Fig. 3.8). A step without propulsion
(peak below MIN_PEAK_N: a stopping step) is counted apart.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy import integrate, stats

from . import schema as S
from .recording import Trial, read_force_plate

G_M_S2 = 9.80665
PLATE_THRESHOLD_N = 2.0
PLATE_GAP_S = 0.05
MIN_PEAK_N = 1.0


@dataclass
class Step:
    leg: str            # "resisted" | "unresisted"
    t_on_s: float
    t_off_s: float
    peak_N: float
    impulse_Ns: float


def _windows_from_contact(t, c):
    b = np.nan_to_num(c, nan=0.0) > 0.5
    d = np.diff(b.astype(np.int8))
    ons = np.nonzero(d > 0)[0] + 1
    offs = np.nonzero(d < 0)[0] + 1
    out = []
    for k0 in ons:
        later = offs[offs > k0]
        if len(later):
            out.append((int(k0), int(later[0])))
    return out


def _windows_from_grf(t, g):
    a = np.abs(np.nan_to_num(g, nan=0.0)) > PLATE_THRESHOLD_N
    idx = np.nonzero(a)[0]
    if not len(idx):
        return []
    runs = []
    start = prev = idx[0]
    for k in idx[1:]:
        if t[k] - t[prev] > PLATE_GAP_S:
            runs.append((start, prev + 1))
            start = k
        prev = k
    runs.append((start, prev + 1))
    return [(int(a0), int(a1)) for a0, a1 in runs if a0 > 0 and a1 < len(t)]


def steps_of(t, grf, windows, leg) -> tuple[list, int]:
    out, apart = [], 0
    for k0, k1 in windows:
        seg_t, seg_g = t[k0:k1 + 1], np.nan_to_num(grf[k0:k1 + 1], nan=0.0)
        ant = np.clip(seg_g, 0.0, None)
        peak = float(ant.max()) if len(ant) else 0.0
        if peak < MIN_PEAK_N:
            apart += 1
            continue
        out.append(Step(leg, float(t[k0]), float(t[k1]), peak, float(integrate.trapezoid(ant, seg_t))))
    return out, apart


def trial_steps(trial: Trial) -> tuple[str, list, int]:
    """(source, steps, steps without propulsion) of one trial; source None if no AP-GRF."""
    plate = read_force_plate(trial.csv_path)
    if plate is not None:
        t = plate[S.PLATE_T_S.name].to_numpy(float)
        steps, apart = [], 0
        for leg, col in (("resisted", S.PLATE_GRF_R_N), ("unresisted", S.PLATE_GRF_UR_N)):
            g = plate[col.name].to_numpy(float)
            s, a = steps_of(t, g, _windows_from_grf(t, g), leg)
            steps += s
            apart += a
        return "force_plate", steps, apart
    if trial.has(S.TRUE_GRF_R_N) and trial.has(S.TRUE_GRF_UR_N):
        t = trial.t
        steps, apart = [], 0
        for leg, gcol, ccol in (("resisted", S.TRUE_GRF_R_N, S.TRUE_R_CONTACT),
                                ("unresisted", S.TRUE_GRF_UR_N, S.TRUE_UR_CONTACT)):
            g = trial.col(gcol)
            win = _windows_from_contact(t, trial.col(ccol)) if trial.has(ccol) else _windows_from_grf(t, g)
            s, a = steps_of(t, g, win, leg)
            steps += s
            apart += a
        return "truth", steps, apart
    return None, [], 0


def asymmetry(p_r: float, p_nr: float) -> float:
    """Eq. 3.4.1: θ = (p̄r − p̄nr) / (p̄r + p̄nr)."""
    return (p_r - p_nr) / (p_r + p_nr)


def asymmetry_sd(p_r: float, sd_r: float, p_nr: float, sd_nr: float) -> float:
    """± 1 propagated standard deviation of eq. 3.4.1 (Fig. 3.13's error bars):
    ∂θ/∂p̄r = 2 p̄nr / (p̄r + p̄nr)², ∂θ/∂p̄nr = −2 p̄r / (p̄r + p̄nr)²."""
    s = (p_r + p_nr) ** 2
    return math.hypot(2.0 * p_nr * sd_r, 2.0 * p_r * sd_nr) / s


def _mean_diff(x, y, axis=-1):
    return np.mean(x, axis=axis) - np.mean(y, axis=axis)


def permutation_greater(x, y, n_resamples: int = 9999, seed: int = 12345) -> dict:
    """One-tailed Fisher–Pitman permutation test for independent samples
    (H1: mean of x > mean of y) with scipy.stats.permutation_test; exact when
    the number of distinct splits C(nx+ny, nx) is at most n_resamples, Monte
    Carlo with n_resamples and the seed beyond."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    if len(x) < 1 or len(y) < 1:
        return {"p": None, "method": None, "nx": int(len(x)), "ny": int(len(y))}
    splits = math.comb(len(x) + len(y), len(x))
    exact = splits <= n_resamples
    res = stats.permutation_test((x, y), _mean_diff, permutation_type="independent", vectorized=True,
                                 n_resamples=n_resamples, alternative="greater",
                                 random_state=np.random.default_rng(seed))
    out = {"p": float(res.pvalue), "statistic_mean_diff": float(res.statistic), "nx": int(len(x)),
           "ny": int(len(y)), "method": "exact" if exact else "monte_carlo"}
    if exact:
        out["permutations"] = splits
    else:
        out["n_resamples"] = n_resamples
        out["seed"] = seed
    return out


def _stat(v):
    v = np.asarray(v, float)
    n = int(len(v))
    return {"mean": float(v.mean()) if n else None, "sd": float(v.std(ddof=1)) if n > 1 else None, "n": n}


def condition_pilot(trials: list, body_mass_kg: Optional[float], n_resamples: int, seed: int) -> Optional[dict]:
    """Pilot metrics of one condition, or None without AP-GRF data."""
    steps, apart, sources = [], 0, set()
    for tr in trials:
        src, s, a = trial_steps(tr)
        if src is None:
            continue
        sources.add(src)
        steps += s
        apart += a
    if not sources:
        return None
    bw = body_mass_kg * G_M_S2 if body_mass_kg else None
    legs = {}
    for leg in ("resisted", "unresisted"):
        ss = [s for s in steps if s.leg == leg]
        pk = [s.peak_N for s in ss]
        im = [s.impulse_Ns for s in ss]
        legs[leg] = {
            "peak_propulsion_N": _stat(pk),
            "impulse_Ns": _stat(im),
            "peak_propulsion_bw": _stat(np.asarray(pk) / bw) if bw else None,
            "impulse_bw_s": _stat(np.asarray(im) / bw) if bw else None,
            "_peak": pk,
            "_impulse": im,
        }
    r, u = legs["resisted"], legs["unresisted"]
    theta = theta_sd = None
    if r["impulse_Ns"]["n"] and u["impulse_Ns"]["n"]:
        pr, pu = r["impulse_Ns"]["mean"], u["impulse_Ns"]["mean"]
        if pr + pu > 0:
            theta = asymmetry(pr, pu)
            if r["impulse_Ns"]["sd"] is not None and u["impulse_Ns"]["sd"] is not None:
                theta_sd = asymmetry_sd(pr, r["impulse_Ns"]["sd"], pu, u["impulse_Ns"]["sd"])
    out = {
        "grf_source": "+".join(sorted(sources)),
        "body_weight_N": bw,
        "resisted": {k: v for k, v in r.items() if not k.startswith("_")},
        "unresisted": {k: v for k, v in u.items() if not k.startswith("_")},
        "steps_without_propulsion": apart,
        "asymmetry_theta": theta,
        "asymmetry_theta_sd": theta_sd,
        "peak_resisted_gt_unresisted": permutation_greater(r["_peak"], u["_peak"], n_resamples, seed),
        "impulse_resisted_gt_unresisted": permutation_greater(r["_impulse"], u["_impulse"], n_resamples, seed),
        "_raw": {"resisted": (r["_peak"], r["_impulse"]), "unresisted": (u["_peak"], u["_impulse"])},
    }
    return out
