"""gpt-calibrate: least-squares fits of the brake's inverse model (current from torque).

Models, both linear in their coefficients (fitted with numpy.linalg.lstsq):

- gpt_power, eq. 3.3.2 (§3.3.2, Fig. 3.3): one curve,
  i = c0 + c1 τ^1/2 + c2 τ^1/3 + c3 τ^1/4   (A, τ in N·m);
- force_display_hysteresis, eqs. 2.3.1 / 2.3.2 (§2.3.1, Fig. 2.4a): the same
  form fitted separately to the pairs taken with rising current (i_inc) and
  with falling current (i_dec).

The calibration pairs are a CSV with a header: `current_A` and either
`torque_Nm` or `force_N` (then τ = F · r with --radius-m, default the
profile's spool radius: 0.0159 m GPT §3.3.2, 0.0127 m force display §2.2.1).
For the hysteresis pair a `direction` column (`rising` / `falling`) says
which branch a pair belongs to; without it the branch follows the order of
the rows (a current higher than the previous row's is rising, lower is
falling; §2.3.1: "selected currents were applied in sequence"). Pairs with
zero or negative torque are not fitted (the model needs τ > 0).

With --from-recording the inputs are trial recordings of a calibration run
(gptd with `calibration.enabled`, config/gpt-calibration.yaml and
config/scenarios/brake-calibration.yaml; docs/analysis.md) and the pairs are
made from them as §2.3.1 made them: every stretch of constant brake current
(`brake_cmd_A` > 0, held at least --settle-s + --min-window-s) gives one
pair, the current and the mean cable force "when the shaft was rotating"
(`omega_rad_s` above --min-speed-rad-s), without the first --settle-s of the
stretch (the brake's field lag). The force is the load cell on a rig
recording, the plant's true tension in simulation (--force-source as
gpt-analyze); τ = F · r with the recording's spool radius. A level above the
previous one is rising, below falling. --branch picks the pairs the
gpt_power curve is fitted to: the GPT switches the brake on from 0 A at
every resisted step (§3.3.3), so the force it makes follows the rising
branch (default with --from-recording; `all` fits one curve through both,
as Fig. 3.3 ignores the hysteresis).

The config snippet written with --config-out holds `profile` and the
`brake` section (keys of config/gpt.yaml, daemon/config/src/config.cpp);
`gptd --check-config FILE` accepts it, and its brake section can be merged
into a full configuration.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile

import numpy as np
import pandas as pd

from . import schema as S
from . import verification as V
from .recording import RecordingError, find_trials, read_trial

COEFF_NAMES = ("c0_A", "c1_A", "c2_A", "c3_A")
# Bounds of the config reader (daemon/config/src/config.cpp, read_power).
COEFF_BOUNDS = {"c0_A": 10.0, "c1_A": 100.0, "c2_A": 100.0, "c3_A": 100.0}
RADIUS_M = {"gpt": 0.0159, "force_display": 0.0127}   # §3.3.2, §2.2.1

# The seed's printed coefficients, for comparison in the report.
SEED = {
    "gpt": (-0.05951, 0.01538, 0.2644, -0.09759),        # eq. 3.3.2
    "rising": (-0.8713, 2.844, -10.48, 8.651),           # eq. 2.3.1
    "falling": (-0.5317, 2.004, -6.792, 5.458),          # eq. 2.3.2
}


class CalibrationError(ValueError):
    pass


def basis(tau_Nm: np.ndarray) -> np.ndarray:
    t = np.asarray(tau_Nm, float)
    return np.column_stack([np.ones_like(t), t ** 0.5, t ** (1.0 / 3.0), t ** 0.25])


def current_A(coeffs, tau_Nm) -> np.ndarray:
    """The inverse model i(τ) (without the 0 A floor the controller adds)."""
    return basis(tau_Nm) @ np.asarray(coeffs, float)


def fit(tau_Nm, i_A) -> dict:
    tau = np.asarray(tau_Nm, float)
    i = np.asarray(i_A, float)
    if len(tau) < 4:
        raise CalibrationError(f"{len(tau)} pair(s): the four-coefficient model needs at least 4 with torque > 0")
    A = basis(tau)
    c, _res, rank, _sv = np.linalg.lstsq(A, i, rcond=None)
    if rank < 4:
        raise CalibrationError(f"the pairs do not determine the 4 coefficients (rank {rank}): "
                               "use at least 4 distinct torques")
    pred = A @ c
    resid = i - pred
    dof = max(1, len(i) - 4)
    return {
        "coefficients": dict(zip(COEFF_NAMES, map(float, c))),
        "n": int(len(i)),
        "rms_residual_A": float(np.sqrt(np.mean(resid ** 2))),
        "max_abs_residual_A": float(np.max(np.abs(resid))),
        "residual_sd_A": float(np.sqrt(np.sum(resid ** 2) / dof)),
        "residuals_A": [float(r) for r in resid],
        "torque_Nm": [float(x) for x in tau],
        "current_A": [float(x) for x in i],
    }


def read_pairs(path: str, radius_m: float) -> pd.DataFrame:
    try:
        df = pd.read_csv(path, comment="#", skipinitialspace=True)
    except FileNotFoundError:
        raise CalibrationError(f"{path}: no such file") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
        raise CalibrationError(f"{path}: not a CSV with a header: {e}") from None
    df.columns = [str(c).strip() for c in df.columns]
    if "current_A" not in df.columns:
        raise CalibrationError(f"{path}: missing column 'current_A' (header: {','.join(df.columns)})")
    if "torque_Nm" not in df.columns and "force_N" not in df.columns:
        raise CalibrationError(f"{path}: missing column 'torque_Nm' or 'force_N' (header: {','.join(df.columns)})")
    cols = ["current_A", "torque_Nm" if "torque_Nm" in df.columns else "force_N"]
    for c in cols:
        num = pd.to_numeric(df[c], errors="coerce")
        bad = num.isna()
        if bad.any():
            k = int(np.argmax(bad.to_numpy()))
            raise CalibrationError(f"{path}: row {k + 1} of the data: column '{c}': not a number: '{df[c].iloc[k]}'")
        df[c] = num
    df.attrs["from_force"] = "torque_Nm" not in df.columns
    if df.attrs["from_force"]:
        df["torque_Nm"] = df["force_N"] * radius_m
    if "direction" in df.columns:
        d = df["direction"].astype(str).str.strip().str.lower()
        bad = ~d.isin(["rising", "falling"])
        if bad.any():
            k = int(np.argmax(bad.to_numpy()))
            raise CalibrationError(f"{path}: row {k + 1} of the data: column 'direction': '{df['direction'].iloc[k]}' "
                                   "(expected rising or falling)")
        df["direction"] = d
    else:
        i = df["current_A"].to_numpy()
        dirs, last = [], "rising"
        for k in range(len(i)):
            if k > 0 and i[k] > i[k - 1]:
                last = "rising"
            elif k > 0 and i[k] < i[k - 1]:
                last = "falling"
            dirs.append(last)
        df["direction"] = dirs
    return df


def pairs_from_trials(trials, settle_s: float = 1.0, min_window_s: float = 0.3,
                      min_speed_rad_s: float = 1.0, force_source: str = "auto",
                      radius_m=None) -> pd.DataFrame:
    """Calibration pairs from calibration-run recordings (§2.3.1), one per
    stretch of constant brake current; see the module's documentation."""
    rows = []
    for tr in trials:
        src, force = V.force_signal(tr, force_source)
        t, cmd, omega = tr.t, tr.col(S.BRAKE_CMD_A), tr.col(S.OMEGA_RAD_S)
        r = radius_m if radius_m is not None else tr.spool_radius_m
        if r is None or not r > 0:
            raise CalibrationError(f"{tr.csv_path}: no spool radius in {tr.yaml_path or 'the trial YAML'} "
                                   f"({S.META_CONFIG}.{S.META_CONFIG_SPOOL}.{S.META_CONFIG_SPOOL_RADIUS_M}); "
                                   "give --radius-m")
        n = len(t)
        k, prev = 0, None
        while k < n:
            j = k
            while j + 1 < n and cmd[j + 1] == cmd[k]:
                j += 1
            i_A = cmd[k]
            if np.isfinite(i_A) and i_A > 0 and t[j] - t[k] + 1e-9 >= settle_s + min_window_s:
                sel = (t >= t[k] + settle_s - 1e-9) & (np.arange(n) <= j) & (np.arange(n) >= k)
                sel &= np.isfinite(omega) & (omega > min_speed_rad_s) & np.isfinite(force)
                if np.sum(sel) > 0 and t[sel][-1] - t[sel][0] + 1e-9 >= min_window_s * 0.5:
                    f = force[sel]
                    direction = "rising" if prev is None or i_A > prev else ("falling" if i_A < prev else rows[-1]["direction"])
                    rows.append({"current_A": float(i_A), "force_N": float(np.mean(f)),
                                 "force_sd_N": float(np.std(f)), "samples": int(len(f)),
                                 "t_start_s": float(t[k]), "t_end_s": float(t[j]),
                                 "torque_Nm": float(np.mean(f)) * r, "direction": direction,
                                 "trial": tr.name, "force_source": src})
                    prev = i_A
            k = j + 1
    if not rows:
        where = ", ".join(tr.csv_path for tr in trials)
        raise CalibrationError(f"{where}: no stretch of constant brake current > 0 A held for "
                               f"{settle_s + min_window_s:g} s with the shaft turning (omega_rad_s > "
                               f"{min_speed_rad_s:g}): not a calibration run")
    df = pd.DataFrame(rows)
    df.attrs["from_force"] = True
    return df


def calibrate(df: pd.DataFrame, model: str, branch: str = "all") -> dict:
    pos = df[df["torque_Nm"] > 0]
    if model == "gpt_power" and branch != "all":
        pos = pos[pos["direction"] == branch]
    out = {"model": model, "pairs": int(len(df)),
           "pairs_not_fitted_torque_le_0": int(len(df[df["torque_Nm"] <= 0])), "branch": branch}
    if model == "gpt_power":
        out["fits"] = {"gpt": fit(pos["torque_Nm"], pos["current_A"])}
    else:
        out["fits"] = {}
        for branch in ("rising", "falling"):
            b = pos[pos["direction"] == branch]
            try:
                out["fits"][branch] = fit(b["torque_Nm"], b["current_A"])
            except CalibrationError as e:
                raise CalibrationError(f"{branch} branch: {e}") from None
    for name, f in out["fits"].items():
        for k, v in f["coefficients"].items():
            if abs(v) > COEFF_BOUNDS[k]:
                raise CalibrationError(f"{name}: fitted {k} = {v:.6g} is outside the configuration's bounds "
                                       f"±{COEFF_BOUNDS[k]:g} (daemon/config/src/config.cpp); check the pairs' units")
    return out


def _g(v: float) -> str:
    s = f"{v:.10g}"
    return s if any(ch in s for ch in ".en") else s + ".0"


def config_snippet(res: dict, source: str) -> str:
    prof = "gpt" if res["model"] == "gpt_power" else "force_display"
    lines = [f"# Brake inverse model fitted by gpt-calibrate from {os.path.basename(source)}",
             "# (merge the brake section into the device configuration; validate with gptd --check-config FILE)"]
    for name, f in res["fits"].items():
        eq = {"gpt": "eq. 3.3.2", "rising": "eq. 2.3.1", "falling": "eq. 2.3.2"}[name]
        lines.append(f"# {name} ({eq}): {f['n']} pairs, rms residual {f['rms_residual_A']:.4g} A")
    lines += [f"profile: {prof}", "brake:", f"  model: {res['model']}"]
    for name, f in res["fits"].items():
        c = f["coefficients"]
        lines.append(f"  {name}: {{" + ", ".join(f"{k}: {_g(c[k])}" for k in COEFF_NAMES) + "}")
    return "\n".join(lines) + "\n"


def write_new(path: str, text: str, inputs: list) -> None:
    """Write text to a new file atomically; never overwrite (an input or anything else)."""
    ap = os.path.realpath(path)
    if any(os.path.realpath(i) == ap for i in inputs):
        raise CalibrationError(f"{path}: is an input; not overwriting it")
    if os.path.exists(path):
        raise CalibrationError(f"{path}: exists; not overwriting it")
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".gpt-calibrate-", dir=d)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.link(tmp, path)    # fails if path appeared meanwhile
    finally:
        os.unlink(tmp)


def plot(res: dict, outdir: str) -> list:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams["svg.hashsalt"] = "gpt-calibrate"
    os.makedirs(outdir, exist_ok=True)
    fig, (ax, axr) = plt.subplots(2, 1, figsize=(6, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    for k, (name, f) in enumerate(res["fits"].items()):
        tau = np.asarray(f["torque_Nm"])
        i = np.asarray(f["current_A"])
        col = f"C{k}"
        ax.plot(i, tau, "o", color=col, ms=4, label=f"pairs ({name})")
        tt = np.linspace(max(1e-6, tau.min()), tau.max(), 200)
        ax.plot(current_A(list(f["coefficients"].values()), tt), tt, "-", color=col, label=f"fit ({name})")
        if name in SEED:
            ax.plot(current_A(SEED[name], tt), tt, ":", color=col, label=f"seed ({name})")
        axr.plot(i, np.asarray(f["residuals_A"]) * 1e3, "o", color=col, ms=3)
    ax.set_ylabel("torque (N·m)")
    ax.set_title("brake inverse model: " + ("eq. 3.3.2" if res["model"] == "gpt_power" else "eqs. 2.3.1/2.3.2"),
                 fontsize=10)
    ax.legend(fontsize=7)
    axr.axhline(0, color="k", lw=0.5)
    axr.set_xlabel("current (A)")
    axr.set_ylabel("residual (mA)")
    fig.tight_layout()
    written = []
    for ext, meta in (("svg", {"Date": None}), ("png", {"Software": None})):
        p = os.path.join(outdir, f"brake-calibration.{ext}")
        if os.path.exists(p):
            plt.close(fig)
            raise CalibrationError(f"{p}: exists; not overwriting it")
        fig.savefig(p, format=ext, metadata=meta, dpi=120)
        written.append(p)
    plt.close(fig)
    return written


def text_report(res: dict) -> str:
    out = [f"brake inverse model {res['model']}: {res['pairs']} pairs"
           + (f" ({res['pairs_not_fitted_torque_le_0']} with torque <= 0 not fitted)"
              if res["pairs_not_fitted_torque_le_0"] else "")
           + (f"; fitted: the {res['branch']} branch" if res.get("branch", "all") != "all"
              and res["model"] == "gpt_power" else "")]
    if res.get("recording_pairs"):
        rp = res["recording_pairs"]
        out.append(f"  pairs from the recording ({rp[0]['force_source']}, mean while the shaft turns, "
                   "after the settle time):")
        out.append("    level  direction  current A  force N  sd N   samples  from s    to s")
        for k, q in enumerate(rp):
            out.append(f"    {k + 1:5d}  {q['direction']:9s}  {q['current_A']:9.5f}  {q['force_N']:7.2f}  "
                       f"{q['force_sd_N']:5.2f}  {q['samples']:7d}  {q['t_start_s']:7.3f}  {q['t_end_s']:7.3f}")
    for name, f in res["fits"].items():
        c = f["coefficients"]
        out.append(f"  {name}: i = {c['c0_A']:+.5g} {c['c1_A']:+.5g} τ^1/2 {c['c2_A']:+.5g} τ^1/3 "
                   f"{c['c3_A']:+.5g} τ^1/4  (A, τ in N·m)")
        out.append(f"    n {f['n']}, rms residual {f['rms_residual_A'] * 1e3:.3f} mA, max |residual| "
                   f"{f['max_abs_residual_A'] * 1e3:.3f} mA, residual sd {f['residual_sd_A'] * 1e3:.3f} mA")
        if name in SEED:
            s = SEED[name]
            out.append("    seed:  " + ", ".join(f"{k} {v:+.5g}" for k, v in zip(COEFF_NAMES, s)))
        out.append("    pairs: torque N·m, current A, residual mA")
        for t, i, r in zip(f["torque_Nm"], f["current_A"], f["residuals_A"]):
            out.append(f"      {t:9.5f}  {i:9.5f}  {r * 1e3:+8.3f}")
    return "\n".join(out) + "\n"


def build_parser():
    ap = argparse.ArgumentParser(
        prog="gpt-calibrate", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Least-squares fit of the brake's inverse model (current from torque) from calibration pairs.\n\n"
        + __doc__.split("\n\n", 1)[1].split("The config snippet")[0].strip() + "\n",
        epilog="exit status: 0 ok, 1 bad input (the file, row and column are named), 2 bad usage.")
    ap.add_argument("pairs", metavar="PAIRS.csv", nargs="+",
                    help="calibration pairs (current_A, torque_Nm or force_N); with --from-recording: trial "
                         "CSVs or directories of trial-*.csv of a calibration run")
    ap.add_argument("--from-recording", action="store_true",
                    help="make the pairs from calibration-run recordings (§2.3.1)")
    ap.add_argument("--branch", choices=("all", "rising", "falling"),
                    help="gpt_power: fit the pairs of this branch (default: rising with --from-recording, "
                         "else all)")
    ap.add_argument("--settle-s", type=float, default=1.0,
                    help="--from-recording: skip this much of each current level (field lag; default 1.0)")
    ap.add_argument("--min-window-s", type=float, default=0.3,
                    help="--from-recording: a level must be held settle + this long (default 0.3)")
    ap.add_argument("--min-speed-rad-s", type=float, default=1.0,
                    help="--from-recording: samples count while the shaft turns faster (default 1.0)")
    ap.add_argument("--force-source", choices=("auto", "load_cell", "truth"), default="auto",
                    help="--from-recording: force column as gpt-analyze (default auto)")
    ap.add_argument("--model", choices=("gpt_power", "force_display_hysteresis"), default="gpt_power",
                    help="gpt_power: eq. 3.3.2; force_display_hysteresis: eqs. 2.3.1/2.3.2 (default gpt_power)")
    ap.add_argument("--radius-m", type=float, help="spool radius for force_N pairs (default: 0.0159 m for "
                                                   "gpt_power, 0.0127 m for force_display_hysteresis)")
    ap.add_argument("--config-out", metavar="FILE", help="write the config snippet to FILE (must not exist)")
    ap.add_argument("--plots", metavar="DIR", help="write brake-calibration.svg and .png into DIR")
    ap.add_argument("--json", action="store_true", help="print the fit as JSON")
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    a = ap.parse_args(argv)
    prof = "gpt" if a.model == "gpt_power" else "force_display"
    radius = a.radius_m if a.radius_m is not None else RADIUS_M[prof]
    if not radius > 0:
        ap.error("--radius-m must be > 0")
    branch = a.branch or ("rising" if a.from_recording else "all")
    if not a.from_recording and len(a.pairs) != 1:
        ap.error("exactly one PAIRS.csv (several inputs only with --from-recording)")
    if a.settle_s < 0 or a.min_window_s <= 0 or a.min_speed_rad_s < 0:
        ap.error("--settle-s and --min-speed-rad-s must be >= 0, --min-window-s > 0")
    try:
        if a.from_recording:
            _, schema = S.installed_schema()
            paths = find_trials(a.pairs)
            trials = [read_trial(p, schema) for p in paths]
            df = pairs_from_trials(trials, a.settle_s, a.min_window_s, a.min_speed_rad_s, a.force_source,
                                   a.radius_m)
            radius = float(df["torque_Nm"].iloc[0] / df["force_N"].iloc[0]) if df["force_N"].iloc[0] else radius
        else:
            paths = a.pairs
            df = read_pairs(a.pairs[0], radius)
        res = calibrate(df, a.model, branch if a.model == "gpt_power" else "all")
        res["source"] = paths[0] if len(paths) == 1 else os.path.dirname(paths[0])
        res["radius_m"] = radius if df.attrs["from_force"] else None
        if a.from_recording:
            res["recording_pairs"] = df.to_dict(orient="records")
        snippet = config_snippet(res, res["source"])
        if a.config_out:
            write_new(a.config_out, snippet, paths)
            res["config_out"] = a.config_out
        if a.plots:
            res["plots"] = plot(res, a.plots)
    except (CalibrationError, RecordingError, S.SchemaError) as e:
        print(f"gpt-calibrate: {e}", file=sys.stderr)
        return 1
    if a.json:
        res["config_snippet"] = snippet
        json.dump(res, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(text_report(res))
        sys.stdout.write("\nconfig snippet" + (f" (written to {a.config_out})" if a.config_out else "") + ":\n")
        sys.stdout.write(snippet)
    return 0


if __name__ == "__main__":
    sys.exit(main())
