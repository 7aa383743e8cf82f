"""Controller evidence: the seed's controller (config/gpt.yaml, §3.3.3) against ours
(config/gpt-plus.yaml) on the same plant, walkers and scenarios, measured the way a
researcher would: ``gptd --sim --fast --record`` then ``gpt-analyze --json`` on the
recordings (docs/performance.md, figure 7; docs/analysis.md).

Walkers (scenarios generated at run time from the shipped files, PyYAML load →
change the keys → dump, each checked by ``gptd --check-config``):

- ``healthy``: ``config/scenarios/verification-<L>bl.yaml`` (§3.4.1);
- ``fast``: the same files with ``subject.cadence_steps_min: 132`` and
  ``subject.speed_m_s: 1.5`` (double support shorter than the heel switch's
  82 ms delay, Table 3.2);
- ``hemiparetic``: ``config/scenarios/hemiparetic-example.yaml`` (0.5 m/s,
  paretic share 0.36) with a longer paretic stance (``paretic_stance_scale``
  1.2) and a more irregular stride (``stride_variability`` 0.08, twice the
  example's), at the percent-BL levels of the others.

The script of every variant repeats the shipped file's first trial (start,
stop, reel at the same offsets) ``trials`` times at the file's own trial
period; ``end_time_s`` moves by the same periods.

This module needs only the standard library and PyYAML: gpt-analyze runs as a
program, so the numbers are exactly those of its own JSON.
"""
from __future__ import annotations

import copy
import json
import math
import os
import subprocess
from typing import Callable, Optional

import yaml

CONFIGS = (("seed", "gpt.yaml"), ("ours", "gpt-plus.yaml"))


def default_ours() -> str:
    """The configuration measured as "ours" unless another is given, as the table names it."""
    return "config/" + dict(CONFIGS)["ours"]
WALKERS = ("healthy", "fast", "hemiparetic")
LEVELS = (0, 20, 40, 60)
BASELINE_N = 140.0      # §3.4.1: the verification test's baseline

FAST_SUBJECT = {"cadence_steps_min": 132, "speed_m_s": 1.5}
HEMIPARETIC_SUBJECT = {"paretic_stance_scale": 1.2, "stride_variability": 0.08}

# The thesis' own figures for the seed's rig (Tables 3.2 and 3.3).
THESIS_ONSET_S = 0.051
THESIS_TERMINATION_S = 0.113
THESIS_RESIDUAL_N = 4.5


class EvidenceError(RuntimeError):
    """A variant scenario was refused, gptd failed or gpt-analyze failed; the message says which and why."""


def base_scenario(src_dir: str, walker: str, level: int) -> str:
    if walker == "hemiparetic":
        return os.path.join(src_dir, "config", "scenarios", "hemiparetic-example.yaml")
    if walker in ("healthy", "fast"):
        return os.path.join(src_dir, "config", "scenarios", f"verification-{level}bl.yaml")
    raise EvidenceError(f"unknown walker '{walker}' (choose from {', '.join(WALKERS)})")


def _repeat_first_trial(doc: dict, trials: int, level: int, path: str) -> None:
    """Script: the file's first trial (first start up to the next start) `trials` times."""
    script = doc.get("script") or []
    starts = [i for i, c in enumerate(script) if isinstance(c, dict) and c.get("command") == "start"]
    if len(starts) < 2:
        raise EvidenceError(f"{path}: needs at least two trials in its script to take the trial period from")
    first = script[starts[0]:starts[1]]
    t0 = float(script[starts[0]]["t_s"])
    period = float(script[starts[1]]["t_s"]) - t0
    out = []
    for k in range(trials):
        for c in first:
            c = copy.deepcopy(c)
            c["t_s"] = round(float(c["t_s"]) + k * period, 6)
            if c.get("command") == "start":
                c.pop("force_N", None)
                c["percent_bl"] = level
                c["baseline_N"] = BASELINE_N
            out.append(c)
    doc["script"] = out
    doc["end_time_s"] = round(float(doc["end_time_s"]) + (trials - len(starts)) * period, 6)


def make_scenario(src_dir: str, walker: str, level: int, trials: int) -> dict:
    """The variant scenario of one walker and level with `trials` trials, as a YAML document."""
    path = base_scenario(src_dir, walker, level)
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f)
    except OSError as e:
        raise EvidenceError(f"{path}: cannot read: {e.strerror}") from None
    subj = doc.setdefault("subject", {})
    if walker == "fast":
        subj.update(FAST_SUBJECT)
    elif walker == "hemiparetic":
        subj.update(HEMIPARETIC_SUBJECT)
    _repeat_first_trial(doc, trials, level, path)
    doc["name"] = f"evidence-{walker}-{level}bl"
    doc["description"] = (f"{walker} walker at {level} % of {BASELINE_N:g} N, {trials} trials, generated from "
                          f"{os.path.relpath(path, src_dir)} (gpt_analysis.evidence)")
    return doc


def write_scenario(doc: dict, path: str) -> str:
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        yaml.safe_dump(doc, f, sort_keys=False, allow_unicode=True)
    return path


def check_scenario(gptd: str, config: str, scenario: str) -> None:
    """gptd's own strict check of the configuration and the scenario; its error (file:line:col) is raised."""
    p = subprocess.run([gptd, "--check-config", config, "--scenario", scenario], capture_output=True, text=True)
    if p.returncode != 0:
        msg = (p.stderr or p.stdout).strip()
        raise EvidenceError(f"gptd --check-config {config} --scenario {scenario} exited {p.returncode}: {msg}")


def _run_gptd(gptd: str, config: str, scenario: str, rec: str, log_path: str) -> None:
    with open(log_path, "w") as log:
        p = subprocess.run([gptd, "--sim", "--fast", "--no-dds", "--log-level", "warn", "--config", config,
                            "--scenario", scenario, "--record", rec], stdout=log, stderr=subprocess.STDOUT)
    if p.returncode != 0:
        raise EvidenceError(f"gptd exited {p.returncode} on {scenario} with {config} (log {log_path})")


def _run_analyze(analyze: str, rec: str) -> dict:
    p = subprocess.run([analyze, "--json", rec], capture_output=True, text=True)
    if p.returncode != 0:
        raise EvidenceError(f"gpt-analyze {rec} exited {p.returncode}: {p.stderr.strip()}")
    doc = json.loads(p.stdout)
    conds = doc.get("conditions") or []
    if len(conds) != 1:
        raise EvidenceError(f"gpt-analyze {rec}: expected one condition, got {len(conds)}")
    return conds[0]


def run(gptd: str, analyze: str, src_dir: str, out_dir: str, walkers=WALKERS, levels=LEVELS, trials: int = 5,
        log: Callable[[str], None] = lambda m: None, ours_config: Optional[str] = None) -> dict:
    """Record and analyse every walker × level × configuration; returns
    {walker: {level: {"scenario": path, "seed"|"ours": gpt-analyze's condition}}}.
    ``ours_config``: the configuration file of "ours" (default: default_ours())."""
    if trials < 1:
        raise EvidenceError("trials must be at least 1")
    if ours_config is not None and not os.path.isfile(ours_config):
        raise EvidenceError(f"{ours_config}: no such configuration file")
    res: dict = {}
    for w in walkers:
        for L in levels:
            scen = write_scenario(make_scenario(src_dir, w, L, trials),
                                  os.path.join(out_dir, "scenarios", f"{w}-{L}bl.yaml"))
            cell = {"scenario": scen}
            for tag, cfg_name in CONFIGS:
                cfg = os.path.join(src_dir, "config", cfg_name)
                if tag == "ours" and ours_config is not None:
                    cfg, cfg_name = os.path.abspath(ours_config), os.path.basename(ours_config)
                check_scenario(gptd, cfg, scen)
                rec = os.path.join(out_dir, "rec", w, f"{L}bl", tag)
                if os.path.exists(rec) and os.listdir(rec):
                    raise EvidenceError(f"{rec}: not empty (use a new output directory)")
                log(f"{w} {L} % BL, {cfg_name}")
                _run_gptd(gptd, cfg, scen, rec, os.path.join(out_dir, f"gptd-{w}-{L}bl-{tag}.log"))
                cell[tag] = _run_analyze(analyze, rec)
                cell[tag]["recording"] = rec
            res.setdefault(w, {})[L] = cell
    return res


# ------------------------------------------------------------------ the table

def _mean(st: Optional[dict]) -> Optional[float]:
    return None if not st or st.get("mean") is None else float(st["mean"])


def _ms(v: Optional[float]) -> Optional[float]:
    return None if v is None else 1e3 * v


def _err_pct(c: dict) -> Optional[float]:
    g = c.get("controller") or {}
    r = g.get("mean_over_intended")
    return None if r is None else 100.0 * abs(r - 1.0)


def _ctl(c: dict, *keys) -> Optional[float]:
    node = c.get("controller") or {}
    for k in keys:
        if not isinstance(node, dict) or node.get(k) is None:
            return None
        node = node[k]
    return float(node)


# (key, label, unit, value of a gpt-analyze condition, target text, met(ours, seed) or None, resisted levels only)
METRICS = [
    ("onset_ms", "onset delay, mean", "ms", lambda c: _ms(_mean(c.get("onset_s"))),
     f"≤ 25 ms (thesis seed {THESIS_ONSET_S * 1e3:.0f})", lambda o, s: o <= 25.0, True),
    ("termination_ms", "termination delay, mean", "ms", lambda c: _ms(_mean(c.get("termination_s"))),
     f"≤ 50 ms (thesis seed {THESIS_TERMINATION_S * 1e3:.0f})", lambda o, s: o <= 50.0, True),
    ("mean_error_pct", "mean force error, abs(mean − intended) / intended", "%", _err_pct, "≤ 2 %", lambda o, s: o <= 2.0, True),
    ("peak_ratio", "peak / intended, max over steps", "", lambda c: _ctl(c, "peak_over_intended", "max"),
     "≤ 1.10", lambda o, s: o <= 1.10, True),
    ("sigma_N", "σ of step means", "N", lambda c: _ctl(c, "step_means_N", "sd"), "≤ seed",
     lambda o, s: s is not None and o <= s, True),
    ("residual_N", "residual while walking (0 % BL)", "N", lambda c: _mean(c.get("residual_N")),
     f"≤ 2.5 N (thesis seed {THESIS_RESIDUAL_N:g})", lambda o, s: o <= 2.5, False),
    ("slack_pct", "slack fraction of the walk (T < 0.05 N)", "%",
     lambda c: None if _ctl(c, "slack_fraction") is None else 100.0 * _ctl(c, "slack_fraction"), "—", None, None),
    ("wrong_phase_Ns", "wrong-phase impulse (outside resisted single stance) per resisted stride", "N·s",
     lambda c: _ctl(c, "wrong_phase_per_stride_Ns"), "< seed", lambda o, s: s is not None and o < s, None),
    ("outside_window_Ns", "impulse outside UR toe-off … R toe-off, per resisted stride", "N·s",
     lambda c: _ctl(c, "outside_window_per_stride_Ns"), "< seed", lambda o, s: s is not None and o < s, None),
    ("positive_work_J", "positive work on the person, max over trials", "J",
     lambda c: _ctl(c, "positive_work_max_J"), "0 J (< 1 mJ)", lambda o, s: o < 1e-3, None),
    # Where the delays go (no targets): gait detection, then the force's rise or fall.
    ("onset_detect_ms", "onset: brake command on − intended onset", "ms",
     lambda c: _ms(_ctl(c, "delay_split_s", "onset_command_s", "mean")), "—", None, True),
    ("onset_force_ms", "onset: force above residual − command on", "ms",
     lambda c: _ms(_ctl(c, "delay_split_s", "onset_force_s", "mean")), "—", None, True),
    ("termination_detect_ms", "termination: brake command off − intended termination", "ms",
     lambda c: _ms(_ctl(c, "delay_split_s", "termination_command_s", "mean")), "—", None, True),
    ("termination_force_ms", "termination: force below residual − command off", "ms",
     lambda c: _ms(_ctl(c, "delay_split_s", "termination_force_s", "mean")), "—", None, True),
    # The same without the residual level, which a low-drag controller reaches later (controller.py).
    ("onset_half_ms", "onset: force at half the set force − intended onset", "ms",
     lambda c: _ms(_ctl(c, "delay_split_s", "onset_half_force_s", "mean")), "—", None, True),
    ("termination_half_ms", "termination: force below half the set force − intended termination", "ms",
     lambda c: _ms(_ctl(c, "delay_split_s", "termination_half_force_s", "mean")), "—", None, True),
]


def cells(results: dict) -> list:
    """One row per walker, level and metric: seed, ours, target, met (None: no target or no value)."""
    rows = []
    for w, by_level in results.items():
        for L, cell in sorted(by_level.items()):
            for key, label, unit, get, target, met, resisted in METRICS:
                if resisted is True and L == 0 or resisted is False and L != 0:
                    continue
                s, o = get(cell["seed"]), get(cell["ours"])
                m = None
                if met is not None and o is not None and math.isfinite(o):
                    m = bool(met(o, s))
                rows.append({"walker": w, "level_pct": L, "intended_N": cell["ours"].get("intended_force_N"),
                             "metric": key, "label": label, "unit": unit, "seed": s, "ours": o, "target": target,
                             "met": m, "trials": [cell["seed"].get("trials"), cell["ours"].get("trials")]})
    return rows


def fmt(v: Optional[float], unit: str) -> str:
    if v is None or not math.isfinite(v):
        return "—"
    if unit in ("ms", "%"):
        return f"{v:.1f}"
    if unit == "J":
        return f"{v:.3f}"
    return f"{v:.2f}" if abs(v) < 100 else f"{v:.0f}"


def markdown(rows: list, ours: Optional[str] = None) -> str:
    """Per walker: one line per metric, one column per level, cells 'seed → ours ✓/✗'."""
    ours = ours or default_ours()
    out = []
    walkers = list(dict.fromkeys(r["walker"] for r in rows))
    for w in walkers:
        wr = [r for r in rows if r["walker"] == w]
        levels = sorted({r["level_pct"] for r in wr})
        names = {L: next((f"{r['intended_N']:g} N" for r in wr if r["level_pct"] == L
                          and r["intended_N"] is not None), "") for L in levels}
        out.append(f"**{w}** (seed = config/gpt.yaml → ours = {ours}; met: ours against the target)")
        out.append("")
        out.append("| metric | target | " + " | ".join(f"{L} % BL ({names[L]})" for L in levels) + " |")
        out.append("|---|---|" + "---|" * len(levels))
        for key, label, unit, *_ in METRICS:
            mr = {r["level_pct"]: r for r in wr if r["metric"] == key}
            if not mr:
                continue
            tgt = next(iter(mr.values()))["target"]
            cols = []
            for L in levels:
                r = mr.get(L)
                if r is None:
                    cols.append("")
                    continue
                met = {True: "yes", False: "**no**", None: "—"}[r["met"]]
                cols.append(f"{fmt(r['seed'], unit)} → {fmt(r['ours'], unit)} {met}")
            u = f" ({unit})" if unit else ""
            out.append(f"| {label}{u} | {tgt} | " + " | ".join(cols) + " |")
        out.append("")
    return "\n".join(out).rstrip() + "\n"
