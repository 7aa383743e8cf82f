"""Force-display recordings (chapter 2, §2.5, Figs. 2.6–2.8): force felt while
the hand moves away from and back to the device, and the slopes of force
against position (virtual spring) and velocity (virtual damper).

Position is the hand's distance from where it was at Start (the core
measures eq. 2.4.1's x from there): true_pelvis_x_m in simulation, else
sonar_m, else theta_rad × spool radius. Velocity: true_pelvis_v_m_s, else
omega_rad_s × spool radius. Moving means |velocity| above MOVING_M_S.

Each trial's moves away are the runs of samples moving away. Besides the
statistics over every moving sample (away_N, back_N, the fits), per
condition:
- away_steady_N: the force while moving away without the first
  SETTLE_S of each move away and its last END_S (the hand at speed; §2.5.1's
  "force felt when moving away", Fig. 2.6, and the tracked constant force
  of Fig. 2.7);
- taut_peak_N: the largest force within TAUT_S of each move away becoming
  taut (force first above TAUT_N), mean and max over moves: the spikes of
  Fig. 2.6b "when the cable first became taut";
- back_max_N: the largest force while moving back (reeling the slack in must
  not yank the hand, §2.4.2);
- the fits again over the steady samples only (force_vs_position_steady,
  force_vs_velocity_steady).
"""
from __future__ import annotations

from typing import Optional

import numpy as np
from scipy import stats

from . import schema as S
from .recording import RecordingError, Trial
from .verification import _hold, force_signal

MOVING_M_S = 0.05
SETTLE_S = 0.5
END_S = 0.2
TAUT_N = 0.5
TAUT_S = 0.3


def _runs(mask: np.ndarray) -> list:
    """[start, stop) index pairs of the True runs of mask."""
    m = np.concatenate([[False], mask.astype(bool), [False]])
    d = np.flatnonzero(np.diff(m.astype(np.int8)))
    return list(zip(d[0::2], d[1::2]))


def kinematics(trial: Trial) -> tuple[str, np.ndarray, str, np.ndarray]:
    """(position source, x_m from Start, velocity source, v_m_s)."""
    r = trial.spool_radius_m
    if trial.has(S.TRUE_PELVIS_X_M):
        xs, x = S.TRUE_PELVIS_X_M.name, trial.col(S.TRUE_PELVIS_X_M)
    elif trial.has(S.SONAR_M):
        xs, x = S.SONAR_M.name, _hold(trial.col(S.SONAR_M))
    elif trial.has(S.THETA_RAD) and r:
        xs, x = S.THETA_RAD.name, trial.col(S.THETA_RAD) * r
    else:
        raise RecordingError(f"{trial.csv_path}: no position: needs '{S.TRUE_PELVIS_X_M.name}', "
                             f"'{S.SONAR_M.name}' or '{S.THETA_RAD.name}' (with config spool.radius_m)")
    finite = x[~np.isnan(x)]
    x = x - (finite[0] if len(finite) else 0.0)
    if trial.has(S.TRUE_PELVIS_V_M_S):
        vs, v = S.TRUE_PELVIS_V_M_S.name, trial.col(S.TRUE_PELVIS_V_M_S)
    elif trial.has(S.OMEGA_RAD_S) and r:
        vs, v = S.OMEGA_RAD_S.name, trial.col(S.OMEGA_RAD_S) * r
    else:
        raise RecordingError(f"{trial.csv_path}: no velocity: needs '{S.TRUE_PELVIS_V_M_S.name}' or "
                             f"'{S.OMEGA_RAD_S.name}' (with config spool.radius_m)")
    return xs, x, vs, v


def _stat(v) -> dict:
    v = np.asarray(v, float)
    v = v[~np.isnan(v)]
    n = int(len(v))
    return {"mean": float(v.mean()) if n else None, "sd": float(v.std(ddof=1)) if n > 1 else None, "n": n}


def _fit(x, y) -> Optional[dict]:
    ok = ~(np.isnan(x) | np.isnan(y))
    if ok.sum() < 3 or np.ptp(x[ok]) == 0:
        return None
    res = stats.linregress(x[ok], y[ok])
    resid = y[ok] - (res.intercept + res.slope * x[ok])
    return {"slope": float(res.slope), "intercept_N": float(res.intercept), "r": float(res.rvalue),
            "residual_sd_N": float(np.std(resid, ddof=2)), "n": int(ok.sum())}


def condition_force_display(trials: list, force_source: str = "auto") -> dict:
    away, back, xs_all, vs_all, f_all, hap = [], [], [], [], [], set()
    steady_f, steady_x, steady_v, peaks, back_max = [], [], [], [], []
    src = set()
    for tr in trials:
        fs, f = force_signal(tr, force_source)
        xs, x, vs, v = kinematics(tr)
        src.add((fs, xs, vs))
        hap.add(tr.haptic)
        away.append(f[v > MOVING_M_S])
        back.append(f[v < -MOVING_M_S])
        if (v < -MOVING_M_S).any():
            back_max.append(float(np.nanmax(f[v < -MOVING_M_S])))
        t = tr.t
        for a, b in _runs(v > MOVING_M_S):
            sel = (t >= t[a] + SETTLE_S) & (t <= t[b - 1] - END_S)
            sel[:a] = False
            sel[b:] = False
            steady_f.append(f[sel])
            steady_x.append(x[sel])
            steady_v.append(v[sel])
            taut = np.flatnonzero(f[a:b] > TAUT_N)
            if len(taut):
                t0 = t[a + taut[0]]
                w = (t >= t0) & (t <= t0 + TAUT_S)
                peaks.append(float(np.nanmax(f[w])))
        m = v > MOVING_M_S
        xs_all.append(x[m])
        vs_all.append(v[m])
        f_all.append(f[m])
    cat = (lambda L: np.concatenate(L) if L else np.zeros(0))
    fa, xa, va = cat(f_all), cat(xs_all), cat(vs_all)
    out = {
        "haptic": "+".join(sorted(str(h) for h in hap)),
        "sources": {"force": "+".join(sorted({s[0] for s in src})), "position": "+".join(sorted({s[1] for s in src})),
                    "velocity": "+".join(sorted({s[2] for s in src}))},
        "away_N": _stat(cat(away)),
        "back_N": _stat(cat(back)),
        "away_max_N": float(np.nanmax(fa)) if len(fa) else None,
        "force_vs_position_away": _fit(xa, fa),
        "force_vs_velocity_away": _fit(va, fa),
        "away_steady_N": _stat(cat(steady_f)),
        "taut_peak_N": ({"mean": float(np.mean(peaks)), "max": float(np.max(peaks)), "n": len(peaks)}
                        if peaks else None),
        "back_max_N": float(np.max(back_max)) if back_max else None,
        "force_vs_position_steady": _fit(cat(steady_x), cat(steady_f)),
        "force_vs_velocity_steady": _fit(cat(steady_v), cat(steady_f)),
    }
    return out


def text_report(conds: list) -> list:
    out = ["Force display (§2.5): force while moving away / back (|v| > %.2f m/s)" % MOVING_M_S]
    hdr = ["condition", "haptic", "away N", "steady away N", "back N", "max back N", "taut peak N",
           "max away N", "slope vs x N/m", "slope vs v N·s/m", "resid sd vs x", "resid sd vs v"]
    rows = []
    for c in conds:
        fd = c["force_display"]

        def f(st):
            return "—" if not st or st["mean"] is None else (
                f"{st['mean']:.2f} ± {st['sd']:.2f} ({st['n']})" if st["sd"] is not None else f"{st['mean']:.2f}")
        px, pv = fd["force_vs_position_away"], fd["force_vs_velocity_away"]
        tp = fd.get("taut_peak_N")
        rows.append([c["name"], fd["haptic"], f(fd["away_N"]), f(fd.get("away_steady_N")), f(fd["back_N"]),
                     "—" if fd.get("back_max_N") is None else f"{fd['back_max_N']:.2f}",
                     "—" if not tp else f"{tp['mean']:.1f} (max {tp['max']:.1f}, {tp['n']})",
                     "—" if fd["away_max_N"] is None else f"{fd['away_max_N']:.2f}",
                     "—" if not px else f"{px['slope']:.2f}", "—" if not pv else f"{pv['slope']:.2f}",
                     "—" if not px else f"{px['residual_sd_N']:.2f}", "—" if not pv else f"{pv['residual_sd_N']:.2f}"])
    w = [max(len(str(r[i])) for r in [hdr] + rows) for i in range(len(hdr))]
    out.append("  " + "  ".join(h.ljust(w[i]) for i, h in enumerate(hdr)).rstrip())
    for r in rows:
        out.append("  " + "  ".join(str(x).ljust(w[i]) for i, x in enumerate(r)).rstrip())
    return out
