"""gpt-analyze: device verification (§3.5.1) and pilot metrics (§3.4.2) from gptd recordings."""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from typing import Optional

import numpy as np

from . import controller as C, forcedisplay, pilot, schema as S, verification as V
from .recording import RecordingError, Trial, find_trials, read_trial

GROUP_KEYS = ("force", "subject", "profile", "haptic", "scenario", "dir", "trial")

DESCRIPTION = """\
Analyse gptd trial recordings (trial-NNNN.csv + trial-NNNN.yaml, docs/recording.md) as the thesis does:
device verification per condition (§3.5.1, Tables 3.2 and 3.3, Fig. 3.9), the pilot-study propulsion
metrics (§3.4.2, eq. 3.4.1, Figs. 3.11-3.13) and, for force-display recordings, the §2.5 force figures.

Trials are grouped into conditions by the trial YAML: force level, subject, configuration profile and,
on the force display, haptic element (or by --group-by). Force comes from the load cell (load_cell_N) on a rig recording and from the
plant's true cable tension (true_tension_N) in simulation; the output says which it used."""

EPILOG = """\
definitions:
  force (Table 3.3)   samples from detected onset to detected termination of each resisted step,
                      pooled over the condition (mean ± sd, n = samples); "σ step means" is the sd of
                      the per-step means (n = steps). At 0 N intended: all samples while walking away.
  held force          samples of each counted step from --held-after-s (0.3 s) after the brake came
                      on to its release: the force held once the onset ramp and the field lag are
                      over (what the brake calibration sets); Table 3.3 also averages rise and fall.
  onset/termination   intended (actual unresisted / resisted toe-off before brake on / off) to
                      detected (force first above / below the residual level, 4.5 N by default).
  heel strike/toe off actual contact edge (true_*_contact) to the host's detected switch edge
                      (r_stance/ur_stance, after the radio); simulation only.
  counted apart       brake episodes held without a step, released before toe-off, or outside the
                      walk are counted, not averaged in.
  controller figures  full-force steps (intended = largest force_des_N while the brake was on, >= 99 %
                      of the trial's largest): peak / intended, Σ force / Σ intended, sd of step means;
                      the delays split into command (brake on/off − intended) and force (residual
                      crossing − brake on/off). Needs truth (T = true_tension_N, v = true_pelvis_v_m_s,
                      + away): wrong-phase impulse ∫ T dt in the walk outside true resisted single
                      stance, and outside unresisted toe-off … resisted toe-off (per trial, per
                      resisted stride); positive work on the person ∫ max(0, −T·v) dt over the trial;
                      slack fraction: walk samples with T < --slack-N.
  propulsion          per stance: peak anterior AP-GRF and the time integral of its anterior part;
                      θ = (p̄r − p̄nr)/(p̄r + p̄nr) (eq. 3.4.1); one-tailed Fisher-Pitman permutation
                      tests (scipy.stats.permutation_test): resisted > unresisted within a condition,
                      and resisted leg > the reference condition's; exact when C(n1+n2, n1) <=
                      --permutations, else Monte Carlo with that many resamples and --seed.

exit status: 0 ok, 1 bad input (a missing file or column is named), 2 bad usage."""


def _fmt(st: Optional[dict], digits: int = 3, with_n: bool = True) -> str:
    if not st or st.get("n", 0) == 0 or st.get("mean") is None:
        return "—"
    sd = st.get("sd")
    s = f"{st['mean']:.{digits}f}" + (f" ± {sd:.{digits}f}" if sd is not None else "")
    return s + (f" ({st['n']})" if with_n else "")


def _group_key(tr: Trial, keys: list) -> tuple:
    vals = []
    for k in keys:
        if k == "force":
            vals.append(tr.intended_force_N)
        elif k == "subject":
            vals.append(tr.subject)
        elif k == "profile":
            vals.append(tr.profile)
        elif k == "haptic":
            vals.append(tr.haptic if tr.profile == "force_display" else None)
        elif k == "scenario":
            vals.append(tr.scenario_name)
        elif k == "dir":
            vals.append(os.path.dirname(os.path.abspath(tr.csv_path)))
        elif k == "trial":
            vals.append(tr.csv_path)
    return tuple(vals)


def _sort_key(v):
    return tuple((0, x) if isinstance(x, (int, float)) else (1, str(x)) for x in v)


def _name(keys: list, vals: tuple, varying: set) -> str:
    parts = []
    for k, v in zip(keys, vals):
        if (k not in varying and len(keys) > 1 and k not in ("force", "haptic")) or v is None:
            continue
        if k == "force":
            parts.append(f"{v:g} N")
        elif k == "subject":
            parts.append(f"subject {v}")
        elif k in ("dir", "trial"):
            parts.append(os.path.basename(str(v)))
        else:
            parts.append(str(v))
    return " / ".join(parts) if parts else "all"


def group(trials: list, keys: list) -> list:
    groups: dict = {}
    for tr in trials:
        groups.setdefault(_group_key(tr, keys), []).append(tr)
    varying = {k for i, k in enumerate(keys) if len({g[i] for g in groups}) > 1}
    return [(_name(keys, k, varying), groups[k]) for k in sorted(groups, key=_sort_key)]


def analyse(trials: list, keys: list, residual_N: float, force_source: str, body_mass_kg: Optional[float],
            n_resamples: int, seed: int, reference: Optional[str], held_after_s: float = V.HELD_AFTER_S,
            slack_N: float = C.SLACK_N) -> dict:
    conditions = []
    per_trial = {}
    for name, trs in group(trials, keys):
        forces = {t.intended_force_N for t in trs}
        intended = forces.pop() if len(forces) == 1 else None
        profiles = {t.profile for t in trs}
        cond = {"name": name, "intended_force_N": intended, "trials": len(trs),
                "trial_files": [t.csv_path for t in trs], "profile": "+".join(sorted(profiles)),
                "subject": (lambda s: s.pop() if len(s) == 1 else None)({t.subject for t in trs})}
        gait = [t for t in trs if t.profile == "gpt"]
        fd = [t for t in trs if t.profile == "force_display"]
        if gait:
            results = [V.analyse_trial(t, residual_N, force_source, held_after_s) for t in gait]
            for t, r in zip(gait, results):
                per_trial[t.csv_path] = r
            cond["force_source"] = "+".join(sorted({r.force_source for r in results}))
            cond["event_source"] = "+".join(sorted({r.event_source for r in results}))
            cond.update(V.condition_summary(results, intended))
            figs = [C.trial_figures(t, r, V.force_signal(t, force_source)[1], residual_N, slack_N)
                    for t, r in zip(gait, results)]
            cond["controller"] = C.condition_figures(figs, slack_N)
            masses = {t.body_mass_kg for t in gait}
            mass = body_mass_kg if body_mass_kg is not None else (masses.pop() if len(masses) == 1 else None)
            cond["pilot"] = pilot.condition_pilot(gait, mass, n_resamples, seed)
        else:
            for k in ("force_N", "onset_s", "termination_s", "heel_strike_s", "toe_off_s"):
                cond[k] = None
            cond["residual_N"] = None
            cond["pilot"] = None
            cond["controller"] = None
        cond["force_display"] = forcedisplay.condition_force_display(fd, force_source) if fd else None
        conditions.append(cond)
    _between_conditions(conditions, reference, n_resamples, seed)
    # Keys starting with "_" (raw per-step values, per-trial results) are for
    # the plots and are not part of the JSON output.
    return {"format": "gpt-analyze/1", "residual_level_N": residual_N, "held_after_s": held_after_s,
            "slack_level_N": slack_N,
            "conditions": conditions,
            "_per_trial": per_trial}


def _between_conditions(conditions: list, reference: Optional[str], n_resamples: int, seed: int) -> None:
    """Resisted leg of each condition against the reference condition (one-tailed, greater)."""
    withp = [c for c in conditions if c.get("pilot")]
    if len(withp) < 2:
        return
    if reference is not None:
        ref = next((c for c in withp if c["name"] == reference), None)
        if ref is None:
            raise RecordingError(f"--reference '{reference}': no such condition "
                                 f"(have: {', '.join(c['name'] for c in withp)})")
    else:
        ref = min(withp, key=lambda c: (c["intended_force_N"] is None, c["intended_force_N"] or 0.0))
    rp, ri = ref["pilot"]["_raw"]["resisted"]
    for c in withp:
        if c is ref:
            continue
        p, i = c["pilot"]["_raw"]["resisted"]
        c["pilot"]["vs_reference"] = {
            "reference": ref["name"],
            "peak_resisted_gt_reference": pilot.permutation_greater(p, rp, n_resamples, seed),
            "impulse_resisted_gt_reference": pilot.permutation_greater(i, ri, n_resamples, seed),
        }


def text_report(rep: dict) -> str:
    out = []
    conds = rep["conditions"]
    gait = [c for c in conds if c.get("force_N") is not None]
    if gait:
        srcs = sorted({c["force_source"] for c in gait})
        evs = sorted({c["event_source"] for c in gait})
        out.append("Device verification (§3.5.1): force (Table 3.3), delays in s (Table 3.2)")
        out.append(f"  force from: {', '.join(srcs)}; actual events from: "
                   f"{', '.join('true_*_contact' if e == 'truth' else 'r_stance/ur_stance' for e in evs)}; "
                   f"detected switch edges: r_stance/ur_stance; residual level {rep['residual_level_N']:g} N")
        out.append("  force N: mean ± sd over samples (n samples); σ step: sd of per-step means (n steps)")
        hdr = ["condition", "intended N", "trials", "force N", "σ step", "residual N", "onset s",
               "termination s", "heel strike s", "toe off s", "apart"]
        rows = []
        for c in gait:
            sm = c["force_step_means_N"]
            apart = ", ".join(f"{k} {v}" for k, v in sorted(c["counted_apart"].items())) or "0"
            rows.append([c["name"], "—" if c["intended_force_N"] is None else f"{c['intended_force_N']:g}",
                         str(c["trials"]), _fmt(c["force_N"], 2), _fmt(sm, 2) if sm["n"] == 0 else
                         (f"{sm['sd']:.2f} ({sm['n']})" if sm["sd"] is not None else f"— ({sm['n']})"),
                         _fmt(c["residual_N"], 2), _fmt(c["onset_s"]), _fmt(c["termination_s"]),
                         _fmt(c["heel_strike_s"]), _fmt(c["toe_off_s"]), apart])
        out += _table(hdr, rows)
        out.append("")
        out.append("  Cross-check: every brake episode in the walk, intended events = latest toe-off <= 0.3 s before "
                   "(tests/integration/plant/analysis.hpp)")
        rows = []
        for c in gait:
            a = c["all_walking_episodes"]
            rows.append([c["name"], str(a["episodes"]), _fmt(a["force_N"], 2), _fmt(a["onset_s"]),
                         _fmt(a["termination_s"])])
        out += _table(["condition", "episodes", "force N", "onset s", "termination s"], rows)
        held = [c for c in gait if c.get("held_force_N") and c["held_force_N"]["n"]]
        if held:
            out.append("")
            out.append(f"  Held force: counted steps from {rep.get('held_after_s', V.HELD_AFTER_S):g} s after the brake "
                       "came on to its release (after the onset ramp and the field lag)")
            rows = []
            for c in held:
                h, sm = c["held_force_N"], c["held_step_means_N"]
                err = (f"{h['mean'] - c['intended_force_N']:+.2f}" if c["intended_force_N"] is not None else "—")
                rows.append([c["name"], "—" if c["intended_force_N"] is None else f"{c['intended_force_N']:g}",
                             _fmt(h, 2), f"{sm['sd']:.2f} ({sm['n']})" if sm["sd"] is not None else f"— ({sm['n']})",
                             err])
            out += _table(["condition", "intended N", "held N", "σ step", "error N"], rows)
        ctl = [c for c in gait if c.get("controller")]
        if ctl:
            out.append("")
            out += _controller_table(ctl, rep)
        pil = [c for c in gait if c.get("pilot")]
        if pil:
            out.append("")
            out.append("Pilot metrics (§3.4.2): per stance, resisted (R) and unresisted (UR) leg; "
                       f"AP-GRF from {', '.join(sorted({c['pilot']['grf_source'] for c in pil}))}")
            out.append("  θ = (p̄r − p̄nr)/(p̄r + p̄nr) (eq. 3.4.1, ± propagated sd); "
                       "p: one-tailed Fisher-Pitman permutation test")
            hdr = ["condition", "leg", "peak N", "peak / BW", "impulse N·s", "impulse / BW s", "θ",
                   "p R>UR peak", "p R>UR impulse", "p R>ref peak", "p R>ref impulse"]
            rows = []
            for c in pil:
                p = c["pilot"]
                vr = p.get("vs_reference") or {}
                for leg in ("resisted", "unresisted"):
                    L = p[leg]
                    first = leg == "resisted"
                    rows.append([
                        c["name"] if first else "", "R" if first else "UR", _fmt(L["peak_propulsion_N"], 1),
                        _fmt(L["peak_propulsion_bw"], 3, False), _fmt(L["impulse_Ns"], 2),
                        _fmt(L["impulse_bw_s"], 4, False),
                        (_theta(p) if first else ""),
                        _p(p["peak_resisted_gt_unresisted"]) if first else "",
                        _p(p["impulse_resisted_gt_unresisted"]) if first else "",
                        _p(vr.get("peak_resisted_gt_reference")) if first else "",
                        _p(vr.get("impulse_resisted_gt_reference")) if first else ""])
            out += _table(hdr, rows)
            refs = {c["pilot"]["vs_reference"]["reference"] for c in pil if c["pilot"].get("vs_reference")}
            if refs:
                out.append(f"  reference condition: {', '.join(sorted(refs))}")
            mc = [c["pilot"]["impulse_resisted_gt_unresisted"] for c in pil]
            mc = [m for m in mc if m.get("method") == "monte_carlo"]
            if mc:
                out.append(f"  Monte Carlo tests: {mc[0]['n_resamples']} resamples, seed {mc[0]['seed']}")
    fds = [c for c in conds if c.get("force_display")]
    if fds:
        if out:
            out.append("")
        out += forcedisplay.text_report(fds)
    return "\n".join(out) + "\n"


def _num(v, digits: int = 3) -> str:
    return "—" if v is None else f"{v:.{digits}f}"


def _controller_table(ctl: list, rep: dict) -> list:
    out = ["  Controller figures: full-force steps (intended = largest force_des_N while the brake was on, "
           ">= 99 % of the trial's largest)",
           "  peak/int: largest sample / intended (max, mean); mean/int: Σ force / Σ intended; "
           "σ step: sd of step means",
           "  from truth: wrong phase = ∫ T dt in the walk outside true resisted single stance (per trial; "
           "per resisted stride; above the residual level per stride); outside R window: ∫ T dt in the walk "
           "outside unresisted toe-off … resisted toe-off; W+ = ∫ max(0, −T·v) dt "
           f"(max over trials); slack = walk samples with T < {rep.get('slack_level_N', C.SLACK_N):g} N"]
    rows = []
    for c in ctl:
        g = c["controller"]
        pk = g["peak_over_intended"]
        wp = g["wrong_phase_impulse_Ns"]
        rows.append([c["name"], str(g["full_force_steps"]), _num(pk["max"]), _num(pk["mean"]),
                     _num(g["mean_over_intended"], 4),
                     "—" if g["step_means_N"]["sd"] is None else f"{g['step_means_N']['sd']:.2f}",
                     _fmt(wp, 2, False) if wp else "—", _num(g["wrong_phase_per_stride_Ns"]),
                     _num(g["wrong_phase_above_residual_per_stride_Ns"]), _num(g["outside_window_per_stride_Ns"]),
                     _num(g["positive_work_max_J"], 4),
                     _num(None if g["slack_fraction"] is None else 100 * g["slack_fraction"], 2)])
    out += _table(["condition", "steps", "peak/int max", "peak/int mean", "mean/int", "σ step N",
                   "wrong phase N·s/trial", "N·s/stride", "above res. N·s/stride",
                   "outside R window N·s/stride", "W+ J", "slack %"], rows)
    if any(not c["controller"]["truth"] for c in ctl):
        out.append("  (wrong phase, W+ and slack need the plant's truth columns: — on a rig recording)")
    return out


def _theta(p: dict) -> str:
    if p["asymmetry_theta"] is None:
        return "—"
    s = f"{p['asymmetry_theta']:.4f}"
    if p["asymmetry_theta_sd"] is not None:
        s += f" ± {p['asymmetry_theta_sd']:.4f}"
    return s


def _p(t: Optional[dict]) -> str:
    if not t or t.get("p") is None:
        return "—"
    return f"{t['p']:.4f}" + ("" if t["method"] == "exact" else "*")


def _table(hdr: list, rows: list) -> list:
    w = [max(len(str(r[i])) for r in [hdr] + rows) for i in range(len(hdr))]
    lines = ["  " + "  ".join(str(h).ljust(w[i]) for i, h in enumerate(hdr)).rstrip()]
    for r in rows:
        lines.append("  " + "  ".join(str(x).ljust(w[i]) for i, x in enumerate(r)).rstrip())
    return lines


def _jsonable(o):
    if isinstance(o, dict):
        return {k: _jsonable(v) for k, v in o.items() if not str(k).startswith("_")}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, (np.floating, float)):
        return None if not math.isfinite(float(o)) else float(o)
    if isinstance(o, np.integer):
        return int(o)
    return o


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="gpt-analyze", description=DESCRIPTION, epilog=EPILOG,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("paths", nargs="+", metavar="PATH", help="trial CSV files or directories of them")
    ap.add_argument("--json", action="store_true", help="print one JSON object instead of the text tables")
    ap.add_argument("--plots", metavar="DIR", help="write SVG and PNG figures into DIR (created if missing; "
                                                   "refuses to overwrite existing figure files)")
    ap.add_argument("--group-by", default="force,subject,profile,haptic", metavar="KEYS",
                    help=f"comma-separated condition keys from {', '.join(GROUP_KEYS)} "
                         "(default: force,subject,profile,haptic)")
    ap.add_argument("--force-source", choices=("auto", "load_cell", "truth"), default="auto",
                    help="auto: load_cell_N on a rig recording, true_tension_N in simulation")
    ap.add_argument("--residual-N", type=float, default=V.RESIDUAL_N,
                    help="residual force level for onset/termination (default 4.5 N, Table 3.3 0 %% BL)")
    ap.add_argument("--held-after-s", type=float, default=V.HELD_AFTER_S,
                    help="held force: from this long after the brake comes on to its release (default 0.3 s)")
    ap.add_argument("--slack-N", type=float, default=C.SLACK_N,
                    help="slack fraction: true tension below this while walking (default 0.05 N)")
    ap.add_argument("--body-mass-kg", type=float, help="body mass for normalisation "
                                                       "(default: the scenario's subject.mass_kg, if any)")
    ap.add_argument("--reference", metavar="NAME", help="reference condition of the between-condition tests "
                                                        "(default: the lowest intended force)")
    ap.add_argument("--permutations", type=int, default=9999, metavar="N",
                    help="exact test up to N distinct splits, else N Monte Carlo resamples (default 9999)")
    ap.add_argument("--seed", type=int, default=12345, help="seed of the Monte Carlo tests (default 12345)")
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    a = ap.parse_args(argv)
    keys = [k.strip() for k in a.group_by.split(",") if k.strip()]
    bad = [k for k in keys if k not in GROUP_KEYS]
    if bad or not keys:
        ap.error(f"--group-by: unknown key(s) {', '.join(bad) or '(none)'}; choose from {', '.join(GROUP_KEYS)}")
    if not a.held_after_s >= 0:
        ap.error("--held-after-s must be >= 0")
    if not a.slack_N > 0:
        ap.error("--slack-N must be > 0")
    if a.permutations < 1:
        ap.error("--permutations must be at least 1")
    try:
        schema_path, schema = S.installed_schema()
        trials = [read_trial(p, schema) for p in find_trials(a.paths)]
        rep = analyse(trials, keys, a.residual_N, a.force_source, a.body_mass_kg, a.permutations, a.seed,
                      a.reference, a.held_after_s, a.slack_N)
        rep["schema"] = schema_path
        if a.plots:
            from . import plots
            written = plots.write_all(rep, trials, a.plots)
            rep["plots"] = written
    except (RecordingError, S.SchemaError, FileExistsError) as e:
        print(f"gpt-analyze: {e}", file=sys.stderr)
        return 1
    if a.json:
        json.dump(_jsonable(rep), sys.stdout, indent=2, ensure_ascii=False)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(text_report(rep))
        for t in trials:
            for n in t.notes:
                print(f"note: {t.csv_path}: {n}", file=sys.stderr)
        if a.plots:
            print(f"plots: {len(rep['plots'])} files in {a.plots}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
