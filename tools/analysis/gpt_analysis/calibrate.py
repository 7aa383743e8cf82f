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


def calibrate(df: pd.DataFrame, model: str) -> dict:
    pos = df[df["torque_Nm"] > 0]
    out = {"model": model, "pairs": int(len(df)), "pairs_not_fitted_torque_le_0": int(len(df) - len(pos))}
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
              if res["pairs_not_fitted_torque_le_0"] else "")]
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
    ap.add_argument("pairs", metavar="PAIRS.csv", help="calibration pairs (current_A, torque_Nm or force_N)")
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
    try:
        df = read_pairs(a.pairs, radius)
        res = calibrate(df, a.model)
        res["source"] = a.pairs
        res["radius_m"] = radius if df.attrs["from_force"] else None
        snippet = config_snippet(res, a.pairs)
        if a.config_out:
            write_new(a.config_out, snippet, [a.pairs])
            res["config_out"] = a.config_out
        if a.plots:
            res["plots"] = plot(res, a.plots)
    except CalibrationError as e:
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
