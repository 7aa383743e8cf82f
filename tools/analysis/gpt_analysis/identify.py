"""gpt-identify: the adaptive identification of the motor's inertia and damping
(thesis §2.3.2, eqs. 2.3.3–2.3.6, Fig. 2.5) against the virtual plant.

For each shaft — the motor alone (Fig. 2.5a) and the motor with its shaft
coupler (Fig. 2.5b) — it runs gpt-identify-run (C++: the core's
AdaptiveIdentifier at 100 Hz, θ_des = 25 sin t + 25 sin √2 t, against the
plant's shaft model and quantised encoder), reads the per-tick CSV and
reports, as §2.3.2 does, the final estimate as the mean of the last 5000
points, whether those points stay inside ±5 % of that mean (Fig. 2.5's dotted
lines), and how far the mean lies from the plant's true value.

Writes into --out DIR (which must not hold these files already):
ident-<shaft>.csv (the runner's rows), ident.json (the summary) and, with
--plots, ident-fig2.5.svg/.png. Exit status: 0 converged within ±5 %, 1 not
converged, 2 bad input, 3 the runner failed.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd

from .install import find_executable

SHAFTS = ("motor", "motor_coupler")
TITLES = {"motor": "(a) motor only", "motor_coupler": "(b) motor with shaft coupler"}
LAST_POINTS = 5000   # §2.3.2: "the mean of the last 5000 data points as the final estimation"
BAND = 0.05          # Fig. 2.5: ±5 % of the mean; §2.3.2 convergence criterion
EXIT_OK, EXIT_NOT_CONVERGED, EXIT_BAD_INPUT, EXIT_RUNNER = 0, 1, 2, 3


class IdentifyError(Exception):
    pass


def runner_path() -> str:
    """gpt-identify-run in <prefix>/bin: beside the entry script, or four levels
    above this package (<prefix>/share/gptd/python/gpt_analysis)."""
    found, cands = find_executable("gpt-identify-run")
    if found:
        return found
    raise IdentifyError(f"gpt-identify-run not found (looked at {', '.join(cands)}; build the project: "
                        "it lands in build/bin/)")


def read_run(path: str) -> tuple[dict, pd.DataFrame]:
    """The runner's CSV: a '# gpt-identify-run k=v ...' line, then a header."""
    try:
        with open(path, encoding="utf-8") as f:
            first = f.readline()
    except OSError as e:
        raise IdentifyError(f"{path}: {e.strerror}") from None
    if not first.startswith("# gpt-identify-run "):
        raise IdentifyError(f"{path}: not a gpt-identify-run CSV (first line: {first.strip()[:60]!r})")
    meta = {}
    for kv in first[len("# gpt-identify-run "):].split():
        k, _, v = kv.partition("=")
        try:
            meta[k] = float(v)
        except ValueError:
            meta[k] = v
    df = pd.read_csv(path, comment="#")
    need = ["t_s", "J_hat_kgm2", "b_hat_Nms", "error_rad"]
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise IdentifyError(f"{path}: missing column(s) {', '.join(missing)}")
    return meta, df


def summarise(meta: dict, df: pd.DataFrame) -> dict:
    if len(df) < LAST_POINTS:
        raise IdentifyError(f"{len(df)} rows: the final estimate needs the last {LAST_POINTS} (§2.3.2); "
                            "run longer (--duration-s)")
    tail = df.iloc[-LAST_POINTS:]
    out = {"shaft": meta.get("plant"), "rows": int(len(df)), "rate_Hz": meta.get("rate_Hz"),
           "velocity": meta.get("velocity"),
           "window_s": [float(tail["t_s"].iloc[0]), float(tail["t_s"].iloc[-1])]}
    converged = True
    for key, col, true_key in (("J", "J_hat_kgm2", "J_true_kgm2"), ("b", "b_hat_Nms", "b_true_Nms")):
        v = tail[col].to_numpy(float)
        mean = float(v.mean())
        true = float(meta[true_key])
        lo, hi = float(v.min()), float(v.max())
        in_band = bool(lo >= (1 - BAND) * mean and hi <= (1 + BAND) * mean)
        err = (mean - true) / true
        ok = in_band and abs(err) <= BAND
        converged &= ok
        out[key] = {"estimate": mean, "true": true, "error_percent": 100 * err, "min": lo, "max": hi,
                    "within_5_percent_of_mean": in_band, "converged": ok, "unit": col.split("_")[-1]}
    e = tail["error_rad"].to_numpy(float)
    out["tracking_error_rms_rad"] = float(np.sqrt(np.mean(e ** 2)))
    out["converged"] = bool(converged)
    return out


def plot(runs: dict, outdir: str) -> list:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams["svg.hashsalt"] = "gpt-identify"
    fig, ax = plt.subplots(2, len(runs), figsize=(5.2 * len(runs), 6), sharex=True, squeeze=False)
    for j, (name, (df, s)) in enumerate(runs.items()):
        for i, (key, col, label) in enumerate((("J", "J_hat_kgm2", "estimated J (kg·m²)"),
                                               ("b", "b_hat_Nms", "estimated b (N·m·s)"))):
            a = ax[i][j]
            a.plot(df["t_s"], df[col], color="k", lw=0.9, label="estimate")
            m = s[key]["estimate"]
            for f in (1 - BAND, 1 + BAND):
                a.axhline(f * m, color="0.4", ls=":", lw=1.0)
            a.axhline(s[key]["true"], color="C3", ls="--", lw=0.9, label=f"plant's true value {s[key]['true']:.3g}")
            a.set_ylabel(label)
            a.set_title(f"{TITLES.get(name, name)}: {key} = {m:.3g} ({s[key]['error_percent']:+.1f} % from true)",
                        fontsize=9)
            a.legend(fontsize=7, loc="lower right")
            a.set_ylim(0, 1.6 * max(m, s[key]["true"]))
        ax[1][j].set_xlabel("time (s)")
    fig.suptitle("Adaptive parameter estimation (Fig. 2.5); dotted: ±5 % of the mean of the last 5000 points",
                 fontsize=9)
    fig.tight_layout()
    written = []
    for ext, meta in (("svg", {"Date": None}), ("png", {"Software": None})):
        path = os.path.join(outdir, f"ident-fig2.5.{ext}")
        fig.savefig(path, format=ext, metadata=meta, dpi=120)
        written.append(path)
    plt.close(fig)
    return written


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="gpt-identify",
        description=__doc__.split("\n\n")[0] + " Runs build/bin/gpt-identify-run for each shaft.",
        epilog="Example: gpt-identify --out /tmp/ident --plots  (then open /tmp/ident/ident-fig2.5.png)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="directory for ident-<shaft>.csv, ident.json and the plots (created if missing; "
                        "existing files of these names are not overwritten)")
    p.add_argument("--shaft", choices=SHAFTS + ("both",), default="both",
                   help="motor (Fig. 2.5a), motor_coupler (Fig. 2.5b) or both (default)")
    p.add_argument("--config", metavar="FILE", help="daemon configuration whose ident: section is used")
    p.add_argument("--duration-s", type=float, default=400.0, help="identification time per shaft (default 400 s)")
    p.add_argument("--rate-Hz", type=float, default=100.0, help="controller rate (default 100 Hz, §2.3.2)")
    p.add_argument("--velocity", choices=("tachometer", "encoder"), default="tachometer",
                   help="θ̇ from the shaft's speed (default) or from encoder differences (lags half a period; "
                        "b̂ comes out ≈ 30 %% high at 100 Hz)")
    p.add_argument("--plots", action="store_true", help="write ident-fig2.5.svg and .png")
    p.add_argument("--json", action="store_true", help="print the summary as JSON instead of a table")
    return p


def main(argv=None) -> int:
    a = _parser().parse_args(argv)
    shafts = SHAFTS if a.shaft == "both" else (a.shaft,)
    try:
        os.makedirs(a.out, exist_ok=True)
        targets = [os.path.join(a.out, f"ident-{s}.csv") for s in shafts] + [os.path.join(a.out, "ident.json")]
        if a.plots:
            targets += [os.path.join(a.out, f"ident-fig2.5.{e}") for e in ("svg", "png")]
        for t in targets:
            if os.path.exists(t):
                raise IdentifyError(f"{t}: exists; not overwriting (choose another --out)")
        exe = runner_path()
    except (IdentifyError, OSError) as e:
        print(f"gpt-identify: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    runs, summary = {}, {"shafts": [], "criterion": "mean of the last 5000 points within ±5 % of the true value, "
                                                     "and those points within ±5 % of their mean (§2.3.2, Fig. 2.5)"}
    for s in shafts:
        csv = os.path.join(a.out, f"ident-{s}.csv")
        cmd = [exe, "--plant", s, "--csv", csv, "--duration-s", repr(a.duration_s), "--rate-Hz", repr(a.rate_Hz),
               "--velocity", a.velocity]
        if a.config:
            cmd += ["--config", a.config]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            print(f"gpt-identify: {r.stderr.strip() or f'gpt-identify-run exited {r.returncode}'}", file=sys.stderr)
            return EXIT_RUNNER if r.returncode == 3 else EXIT_BAD_INPUT
        try:
            meta, df = read_run(csv)
            res = summarise(meta, df)
        except IdentifyError as e:
            print(f"gpt-identify: {e}", file=sys.stderr)
            return EXIT_BAD_INPUT
        res["csv"] = csv
        runs[s] = (df, res)
        summary["shafts"].append(res)
    summary["converged"] = all(x["converged"] for x in summary["shafts"])
    if a.plots:
        summary["plots"] = plot(runs, a.out)
    with open(os.path.join(a.out, "ident.json"), "x", encoding="utf-8") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")
    if a.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"{'shaft':<14} {'J_hat kg·m²':>12} {'true':>10} {'err %':>7} {'±5 %':>5}   "
              f"{'b_hat N·m·s':>12} {'true':>10} {'err %':>7} {'±5 %':>5}")
        for x in summary["shafts"]:
            J, b = x["J"], x["b"]
            print(f"{x['shaft']:<14} {J['estimate']:>12.4g} {J['true']:>10.4g} {J['error_percent']:>+7.2f} "
                  f"{'yes' if J['within_5_percent_of_mean'] else 'no':>5}   {b['estimate']:>12.4g} {b['true']:>10.4g} "
                  f"{b['error_percent']:>+7.2f} {'yes' if b['within_5_percent_of_mean'] else 'no':>5}")
        print(f"final estimate: mean of the last {LAST_POINTS} points; "
              f"{'converged' if summary['converged'] else 'NOT converged'} within ±5 %")
        print(f"written: {a.out}")
    return EXIT_OK if summary["converged"] else EXIT_NOT_CONVERGED
