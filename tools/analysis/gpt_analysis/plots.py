"""Figures of gpt-analyze, each as SVG and PNG: a Fig. 3.9-style trial view per
gait condition, Figs. 3.11–3.13-style box plots and bars of the propulsion
metrics, and Figs. 2.6–2.8-style force plots of force-display conditions."""
from __future__ import annotations

import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import schema as S  # noqa: E402
from .forcedisplay import MOVING_M_S, kinematics  # noqa: E402
from .verification import force_signal  # noqa: E402

plt.rcParams["svg.hashsalt"] = "gpt-analyze"  # identical inputs give identical SVG files


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9.]+", "-", name).strip("-") or "all"


def _save(fig, outdir: str, stem: str, written: list) -> None:
    for ext, meta in (("svg", {"Date": None}), ("png", {"Software": None})):
        path = os.path.join(outdir, f"{stem}.{ext}")
        if os.path.exists(path):
            plt.close(fig)
            raise FileExistsError(f"{path}: exists; not overwriting (choose an empty --plots directory)")
        fig.savefig(path, format=ext, metadata=meta, dpi=120)
        written.append(path)
    plt.close(fig)


def trial_view(trial, res, title: str):
    """Fig. 3.9: switch states per side with actual and detected events, and the force."""
    t = trial.t
    t0 = res.walk_start_s if res.walk_start_s is not None else t[0]
    t1 = min(t0 + 4.5, t[-1])   # a few strides, as in the figure
    sel = (t >= t0 - 0.3) & (t <= t1)
    fig, ax = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for i, (side, det_col, act_col, key) in enumerate((("resisted", S.R_STANCE, S.TRUE_R_CONTACT, "r"),
                                                       ("unresisted", S.UR_STANCE, S.TRUE_UR_CONTACT, "ur"))):
        a = ax[i]
        if trial.has(det_col):
            a.step(t[sel], trial.col(det_col)[sel], where="post", color="k", lw=1.2,
                   label=f"detected ({det_col.name})")
        if trial.has(act_col):
            a.step(t[sel], trial.col(act_col)[sel] * 0.9, where="post", color="0.6", lw=1.0,
                   label=f"actual ({act_col.name}, ×0.9)")

        def mark(ts, y, **kw):
            ts = np.asarray([x for x in ts if t0 - 0.3 <= x <= t1])
            if len(ts):
                a.plot(ts, np.full(len(ts), y), ls="none", **kw)
        if res.event_source == "truth":
            mark(res.actual_edges.get(f"{key}_on", []), 1.1, marker="s", color="C0", label="actual heel strike")
            mark(res.actual_edges.get(f"{key}_off", []), 1.1, marker="^", color="C3", label="actual toe off")
        mark(res.detected_edges.get(f"{key}_on", []), 1.2, marker="s", mfc="none", color="C0",
             label="detected heel strike")
        mark(res.detected_edges.get(f"{key}_off", []), 1.2, marker="^", mfc="none", color="C3",
             label="detected toe off")
        a.set_ylim(-0.1, 1.35)
        a.set_yticks([0, 1])
        a.set_yticklabels([f"{key.upper()}off", f"{key.upper()}on"])
        a.set_title(f"{side} leg", fontsize=9, loc="left")
        a.legend(fontsize=6, loc="upper right", ncol=3)
    src, f = force_signal(trial)
    a = ax[2]
    a.plot(t[sel], f[sel], color="k", lw=1.0, label=f"force ({src})")
    if trial.has(S.FORCE_DES_N):
        a.plot(t[sel], trial.col(S.FORCE_DES_N)[sel], color="0.6", lw=0.8, ls="--", label="force_des_N")
    for e in res.episodes:
        if not (t0 - 0.3 <= e.t_activate_s <= t1):
            continue
        if e.t_intended_onset_s is not None:
            a.plot([e.t_intended_onset_s], [0], marker="^", color="C0", ls="none")
        if e.t_onset_s is not None:
            a.plot([e.t_onset_s], [np.interp(e.t_onset_s, t, f)], marker="o", mfc="none", color="C0", ls="none")
        if e.t_intended_termination_s is not None:
            a.plot([e.t_intended_termination_s], [0], marker="^", color="C3", ls="none")
        a.plot([e.t_termination_s], [np.interp(e.t_termination_s, t, f)], marker="o", mfc="none", color="C3",
               ls="none")
    a.plot([], [], marker="^", color="C0", ls="none", label="intended onset")
    a.plot([], [], marker="o", mfc="none", color="C0", ls="none", label="detected onset")
    a.plot([], [], marker="^", color="C3", ls="none", label="intended termination")
    a.plot([], [], marker="o", mfc="none", color="C3", ls="none", label="detected termination")
    a.set_ylabel("force (N)")
    a.set_xlabel("time (s)")
    a.legend(fontsize=6, loc="upper right", ncol=3)
    fig.suptitle(f"{title}: {trial.name}", fontsize=10)
    fig.tight_layout()
    return fig


def _boxes(conds, key, ylabel, title):
    fig, ax = plt.subplots(figsize=(max(5, 1.4 * len(conds) + 2), 4))
    data, pos, labels, colors = [], [], [], []
    for i, c in enumerate(conds):
        raw = c["pilot"]["_raw"]
        bw = c["pilot"]["body_weight_N"]
        for j, leg in enumerate(("resisted", "unresisted")):
            v = np.asarray(raw[leg][0 if key == "peak" else 1], float)
            if bw:
                v = v / bw
            data.append(v)
            pos.append(3 * i + j)
            labels.append(f"{'R' if j == 0 else 'UR'}\n{c['name']}")
            colors.append("C3" if j == 0 else "C0")
    bp = ax.boxplot(data, positions=pos, widths=0.7, patch_artist=True, showfliers=True)
    for patch, col in zip(bp["boxes"], colors):
        patch.set_facecolor(col)
        patch.set_alpha(0.35)
    ax.set_xticks(pos)
    ax.set_xticklabels(labels, fontsize=7)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    # Star under the pair where R > UR is significant (p < 0.05), as in Fig. 3.11.
    test = "peak_resisted_gt_unresisted" if key == "peak" else "impulse_resisted_gt_unresisted"
    lo = min((float(np.min(d)) for d in data if len(d)), default=0.0)
    for i, c in enumerate(conds):
        p = c["pilot"][test].get("p")
        if p is not None and p < 0.05:
            ax.plot([3 * i, 3 * i + 1], [lo * 0.97] * 2, color="k", lw=1)
            ax.text(3 * i + 0.5, lo * 0.95, "*", ha="center", va="top")
    fig.tight_layout()
    return fig


def _theta_bars(conds):
    fig, ax = plt.subplots(figsize=(max(5, 1.0 * len(conds) + 2), 4))
    th = [c["pilot"]["asymmetry_theta"] or 0.0 for c in conds]
    sd = [c["pilot"]["asymmetry_theta_sd"] or 0.0 for c in conds]
    ax.bar(range(len(conds)), th, yerr=sd, capsize=4, color="C2", alpha=0.7)
    ax.set_xticks(range(len(conds)))
    ax.set_xticklabels([c["name"] for c in conds], fontsize=7)
    ax.set_ylabel("propulsion impulse asymmetry θ (eq. 3.4.1)")
    ax.set_title("Fig. 3.13-style: θ per condition (± propagated sd)", fontsize=10)
    ax.axhline(0, color="k", lw=0.5)
    fig.tight_layout()
    return fig


def _force_display(cond, trials):
    figs = []
    names = ("force-time", "force-position", "force-velocity")
    fts = [plt.subplots(figsize=(6, 4)) for _ in names]
    for tr in trials:
        src, f = force_signal(tr)
        xs, x, vs, v = kinematics(tr)
        t = tr.t - tr.t[0]
        fts[0][1].plot(t, f, lw=0.8, label=tr.name)
        m = np.abs(v) > MOVING_M_S
        fts[1][1].plot(x[m], f[m], ".", ms=1.5, label=tr.name)
        fts[2][1].plot(v[m], f[m], ".", ms=1.5, label=tr.name)
    hap = cond["force_display"]["haptic"]
    src = cond["force_display"]["sources"]
    labels = (("time since Start (s)", "Fig. 2.6-style"), (f"position from Start (m, {src['position']})",
              "Fig. 2.7-style"), (f"velocity (m/s, {src['velocity']})", "Fig. 2.8-style"))
    for (fig, ax), (xl, fig_no), n in zip(fts, labels, names):
        ax.set_xlabel(xl)
        ax.set_ylabel(f"force (N, {src['force']})")
        ax.set_title(f"{fig_no}: {cond['name']} ({hap})", fontsize=10)
        ax.legend(fontsize=6)
        fig.tight_layout()
        figs.append((n, fig))
    return figs


def write_all(rep: dict, trials: list, outdir: str) -> list:
    os.makedirs(outdir, exist_ok=True)
    by_path = {t.csv_path: t for t in trials}
    written: list = []
    per_trial = rep.get("_per_trial", {})
    gait = [c for c in rep["conditions"] if c.get("force_N") is not None]
    for c in gait:
        first = next((p for p in c["trial_files"] if p in per_trial), None)
        if first is not None:
            _save(trial_view(by_path[first], per_trial[first], c["name"]), outdir,
                  f"fig3.9-trial-{_slug(c['name'])}", written)
    pil = [c for c in gait if c.get("pilot")]
    if pil:
        norm = all(c["pilot"]["body_weight_N"] for c in pil)
        _save(_boxes(pil, "peak", "peak propulsion / body weight" if norm else "peak propulsion (N)",
                     "Fig. 3.11-style: peak propulsion per stance"), outdir, "fig3.11-peak-propulsion", written)
        _save(_boxes(pil, "impulse", "propulsion impulse / body weight (s)" if norm else "propulsion impulse (N·s)",
                     "Fig. 3.12-style: propulsion impulse per stance"), outdir, "fig3.12-propulsion-impulse",
              written)
        _save(_theta_bars(pil), outdir, "fig3.13-asymmetry", written)
    for c in rep["conditions"]:
        if c.get("force_display"):
            trs = [by_path[p] for p in c["trial_files"] if by_path[p].profile == "force_display"]
            for n, fig in _force_display(c, trs):
                _save(fig, outdir, f"fd-{_slug(c['name'])}-{n}", written)
    return written
