"""Small synthetic gptd recordings with hand-chosen events, for the analysis tests.

Every number the tests expect follows from the constants here, by hand:
the tension is a step function (0 N, then the step's level from
activation + ONSET_LAG_S until release + RELEASE_LAG_S), so the detected
onset and termination fall exactly on those ticks.
"""
from __future__ import annotations

import os

import numpy as np
import yaml

DT = 0.001
HS_DELAY_S = 0.080       # detected heel strike after the actual one
TO_DELAY_S = -0.005      # detected toe off before the actual one
BRAKE_AFTER_URTO_S = 0.020   # brake on this long after the actual unresisted toe-off
BRAKE_AFTER_RTO_S = 0.030    # brake off this long after the actual resisted toe-off
ONSET_LAG_S = 0.040      # tension above the residual this long after the brake came on
RELEASE_LAG_S = 0.060    # tension below the residual this long after the brake went off

BASE = ["t_s", "state", "r_stance", "ur_stance", "switches", "link_age_s", "theta_rad", "omega_rad_s",
        "force_des_N", "brake_cmd_A", "motor_cmd_A", "faults"]
SENSORS = ["load_cell_N", "sonar_m", "encoder_counts", "walking_angle_rad", "haptic"]
TRUTH = ["true_r_contact", "true_ur_contact", "true_tension_N", "true_pelvis_x_m", "true_pelvis_v_m_s",
         "true_grf_r_N", "true_grf_ur_N", "true_brake_torque_Nm", "true_motor_torque_Nm"]


def gait(n_strides=4, t0=1.0, stride=1.0, stance=0.6):
    """Contact windows [(on, off)] per leg: resisted (r) and unresisted (ur), 10 % double support."""
    r, ur = [], []
    for k in range(n_strides):
        s = t0 + k * stride
        r.append((s, s + stance))                          # resisted stance
        ur.append((s + 0.5 * stride, s + 0.5 * stride + stance))  # unresisted, half a stride later
    return r, ur


def make(levels_N, residual_ripple_N=0.0, extra_episodes=(), grf=None, with_sensor_columns=True,
         sim=True, t_end=None, n_strides=None, load_cell=None, base_tension_N=0.0):
    """Arrays of one trial. Resisted single stance k: from the unresisted toe-off
    (ur[k-1].off) to the resisted toe-off r[k].off; brake on over it at levels_N[k-1]."""
    n_strides = n_strides or len(levels_N) + 1
    r, ur = gait(n_strides)
    T = t_end or (r[-1][1] + 1.0)
    t = np.round(np.arange(0.0, T + DT / 2, DT), 6)
    n = len(t)

    def contact(wins):
        c = np.zeros(n)
        for a, b in wins:
            c[(t >= a - 1e-9) & (t < b - 1e-9)] = 1
        return c

    cr, cur = contact(r), contact(ur)
    dr = contact([(a + HS_DELAY_S, b + TO_DELAY_S) for a, b in r])
    dur = contact([(a + HS_DELAY_S, b + TO_DELAY_S) for a, b in ur])
    brake = np.zeros(n)
    tension = np.zeros(n)
    episodes = []
    for k, F in enumerate(levels_N):
        if F is None:
            continue
        urto = ur[k][1]
        rto = r[k + 1][1]
        ton, toff = urto + BRAKE_AFTER_URTO_S, rto + BRAKE_AFTER_RTO_S
        episodes.append((ton, toff, F))
    for ton, toff, F in list(episodes) + list(extra_episodes):
        on = (t >= ton - 1e-9) & (t < toff - 1e-9)
        brake[on] = 0.1
        hi = (t >= ton + ONSET_LAG_S - 1e-9) & (t < toff + RELEASE_LAG_S - 1e-9)
        tension[hi] = F
    tension = np.where(tension > 0, tension, base_tension_N)
    if residual_ripple_N:
        # ±ripple alternating sample by sample on the resisted segments: sd known by hand.
        alt = np.where(np.arange(n) % 2 == 0, residual_ripple_N, -residual_ripple_N)
        tension = np.where(brake_or_lag(t, list(episodes) + list(extra_episodes)), tension + alt, tension)
    cols = {
        "t_s": t, "state": np.where(brake > 0, "Resisting", "NonResisting"),
        "r_stance": dr, "ur_stance": dur, "switches": dr * 0x3F + dur * 0xFC0, "link_age_s": np.full(n, 0.005),
        "theta_rad": t * 70.0, "omega_rad_s": np.full(n, 70.0), "force_des_N": brake * 500.0,
        "brake_cmd_A": brake, "motor_cmd_A": np.where(brake > 0, 0.0, 0.75), "faults": np.zeros(n),
    }
    if with_sensor_columns:
        cols["load_cell_N"] = np.full(n, np.nan) if load_cell is None else load_cell(t, tension)
        cols["sonar_m"] = np.full(n, np.nan)
        cols["encoder_counts"] = np.round(t * 70.0 / (2 * np.pi) * 4000)
        cols["walking_angle_rad"] = np.full(n, np.nan)
        cols["haptic"] = np.full(n, np.nan)
    if sim:
        g_r = np.zeros(n)
        g_ur = np.zeros(n)
        if grf is not None:
            g_r, g_ur = grf(t, r, ur)
        cols.update({
            "true_r_contact": cr, "true_ur_contact": cur, "true_tension_N": tension,
            "true_pelvis_x_m": 0.5 + 1.2 * t, "true_pelvis_v_m_s": np.full(n, 1.2),
            "true_grf_r_N": g_r, "true_grf_ur_N": g_ur, "true_brake_torque_Nm": -tension * 0.0159,
            "true_motor_torque_Nm": np.zeros(n),
        })
    return cols, r, ur, episodes


def half_sine_grf(brake_N=40.0, prop_r_N=120.0, prop_ur_N=100.0):
    """AP-GRF per stance: braking half-sine then propulsion half-sine (Fig. 3.8)."""
    def f(t, r, ur):
        out = []
        for wins, P in ((r, prop_r_N), (ur, prop_ur_N)):
            g = np.zeros(len(t))
            for a, b in wins:
                m = (t >= a) & (t < b)
                ph = (t[m] - a) / (b - a)
                s = np.sin(2 * np.pi * ph)
                g[m] = np.where(ph < 0.5, -brake_N * s, -P * s)
            out.append(g)
        return out
    return f


def brake_or_lag(t, episodes):
    """Samples of the resisted segments (activation + onset lag to release + release lag)."""
    m = np.zeros(len(t), bool)
    for ton, toff, _F in episodes:
        m |= (t >= ton + ONSET_LAG_S - 1e-9) & (t < toff + RELEASE_LAG_S - 1e-9)
    return m


def _fmt(v):
    if isinstance(v, str):
        return v
    if np.isnan(v):
        return ""
    return f"{v:.6f}"


def write(dirpath, number, cols, force_N=56.0, subject=0, backend="sim", profile="gpt", mass_kg=70.0,
          order=None, extra_meta=None, truncate_last=False):
    """Write trial-NNNN.csv / .yaml as gptd does (header, %.6f, integers as decimal)."""
    os.makedirs(dirpath, exist_ok=True)
    names = order or list(cols.keys())
    ints = {"r_stance", "ur_stance", "switches", "faults", "true_r_contact", "true_ur_contact", "encoder_counts",
            "haptic"}
    stem = os.path.join(dirpath, f"trial-{number:04d}")
    n = len(cols["t_s"])
    with open(stem + ".csv", "w", encoding="utf-8") as f:
        f.write(",".join(names) + "\n")
        for i in range(n):
            row = []
            for c in names:
                v = cols[c][i]
                if c in ints and not (isinstance(v, float) and np.isnan(v)):
                    row.append(str(int(v)))
                else:
                    row.append(_fmt(v))
            line = ",".join(row)
            if truncate_last and i == n - 1:
                f.write(line[: len(line) // 2])
            else:
                f.write(line + "\n")
    meta = {
        "format": "gptd-trial/1", "status": "complete", "trial": number, "csv": f"trial-{number:04d}.csv",
        "backend": backend, "time_base": "virtual", "control_period_s": DT,
        "operator": {"subject": subject, "force_N": force_N},
        "start": {"t_s": 0.0, "tick": 0},
        "config": {"profile": profile, "spool": {"radius_m": 0.0159}},
        "scenario_name": "synthetic",
        "scenario": {"subject": {"mass_kg": mass_kg}},
    }
    if extra_meta:
        meta.update(extra_meta)
    with open(stem + ".yaml", "w", encoding="utf-8") as f:
        yaml.safe_dump(meta, f, sort_keys=False)
    return stem + ".csv"
