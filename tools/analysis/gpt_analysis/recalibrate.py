"""gpt-recalibrate: the brake recalibration of §3.6 against the virtual plant, before and after.

One command for the whole loop the thesis recommends ("the GPT's force
output should be re-calibrated", §3.6), on the plant's GPT rig:

1. the calibration run of §2.3.1: `gptd --sim --fast` with
   config/gpt-calibration.yaml and config/scenarios/brake-calibration.yaml
   (Start steps the brake current rising then falling while the experimenter
   pulls the cable steadily), recorded in OUT/calibration;
2. the fit: gpt-calibrate's pairs from that recording (mean cable force per
   current level while the shaft turns, after the field lag) and eq. 3.3.2's
   power model through the rising branch; the snippet in
   OUT/brake-snippet.yaml;
3. the recalibrated configuration OUT/gpt-recalibrated.yaml: the base
   configuration (config/gpt-seed.yaml, the seed's §3.4.1 behaviour) with
   the fitted brake.gpt coefficients, checked by `gptd --check-config`;
4. the §3.4.1 verification scenarios (config/scenarios/verification-NNbl.yaml)
   run with the base configuration (the seed's calibration, eq. 3.3.2) and
   with the recalibrated one, recorded in OUT/seed and OUT/recalibrated;
5. gpt-analyze's figures for both: Table 3.3's force (detected onset to
   detected termination of every counted step, which averages the rise and
   the fall of the force as well) and the held force (counted steps from
   0.3 s after the brake came on to its release: the force the calibration
   sets), each with its error against the intended force.

Prints the before/after table and writes OUT/recalibration.json. Exit status:
0 when the held force's error is smaller after recalibration at every level,
1 when it is not at some level (the table says where), 2 bad usage or input,
3 gptd failed (its command and output are shown); after a failure OUT is
removed again.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys

import yaml

from . import analyze as A
from . import calibrate as C
from . import schema as S
from .install import find_executable
from .recording import RecordingError, find_trials, read_trial

LEVELS_BL = (20, 30, 40, 50, 60)     # §3.4.1: the resisted conditions of Table 3.3


class RecalibrationError(ValueError):
    pass


class GptdError(RuntimeError):
    pass


def gptd_path(explicit=None) -> str:
    """gptd beside the entry script (build/bin or <prefix>/bin), or --gptd."""
    if explicit:
        if not os.access(explicit, os.X_OK):
            raise RecalibrationError(f"--gptd {explicit}: not an executable")
        return explicit
    found, cands = find_executable("gptd")
    if found:
        return found
    raise RecalibrationError(f"gptd not found (looked at {', '.join(cands)}); give --gptd")


def run_gptd(exe: str, args: list) -> None:
    cmd = [exe] + args
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        tail = "\n".join((r.stderr or r.stdout).strip().splitlines()[-15:])
        raise GptdError(f"{' '.join(cmd)}: exit {r.returncode}\n{tail}")


def record(exe: str, config: str, scenario: str, outdir: str) -> None:
    run_gptd(exe, ["--sim", "--fast", "--no-dds", "--log-level", "warn", "--config", config,
                   "--scenario", scenario, "--record", outdir])


def recalibrated_config(base_path: str, coeffs: dict, snippet_name: str) -> str:
    """The base configuration with brake.gpt replaced (the rest unchanged)."""
    try:
        with open(base_path, encoding="utf-8") as f:
            base = yaml.safe_load(f) or {}
    except OSError as e:
        raise RecalibrationError(f"{base_path}: cannot read: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise RecalibrationError(f"{base_path}: not YAML: {e}") from None
    if not isinstance(base, dict):
        raise RecalibrationError(f"{base_path}: not a mapping")
    if isinstance(base.get("base"), str) and base["base"]:
        # A base named relative to the base file (docs/daemon.md "Configuration files")
        # must still be found from the directory the recalibrated file goes to.
        base["base"] = os.path.abspath(os.path.join(os.path.dirname(base_path), base["base"]))
    brake = base.setdefault("brake", {})
    if brake.get("model", "gpt_power") != "gpt_power":
        raise RecalibrationError(f"{base_path}: brake.model is {brake.get('model')}, the fit is gpt_power (eq. 3.3.2)")
    brake["model"] = "gpt_power"
    brake["gpt"] = {k: float(coeffs[k]) for k in C.COEFF_NAMES}
    head = (f"# {os.path.basename(base_path)} with the brake's inverse model (eq. 3.3.2) refitted by\n"
            f"# gpt-recalibrate from the calibration run of §2.3.1 ({snippet_name}); every other value\n"
            f"# is the base file's.\n")
    return head + yaml.safe_dump(base, sort_keys=False, default_flow_style=False)


def summarise(paths: list, schema) -> dict:
    """gpt-analyze's figures per intended force: {force_N: {...}}."""
    trials = [read_trial(p, schema) for p in find_trials(paths)]
    rep = A.analyse(trials, ["force"], 4.5, "auto", None, 1, 12345, None)
    out = {}
    for c in rep["conditions"]:
        f = c["intended_force_N"]
        if f is None or c.get("force_N") is None:
            continue
        out[f] = {"force_N": c["force_N"], "held_force_N": c["held_force_N"], "steps": c["steps"],
                  "force_step_means_N": c["force_step_means_N"], "held_step_means_N": c["held_step_means_N"]}
    return out


def _err(x, f):
    return None if x is None or x["mean"] is None else x["mean"] - f


def table(rows: list) -> str:
    """Intended force; Table 3.3 force and held force, seed then recalibrated, each with its error."""
    hdr = ("intended N", "seed Table 3.3 N", "err N", "recal Table 3.3 N", "err N",
           "seed held N", "err N", "recal held N", "err N")
    body = []
    for r in rows:
        f = r["intended_N"]
        cells = [f"{f:g}"]
        for key in ("force_N", "held_force_N"):
            for k in ("seed", "recalibrated"):
                v = r[k][key]
                ok = v["mean"] is not None
                cells.append(f"{v['mean']:.2f} ± {v['sd']:.2f}" if ok and v["sd"] is not None else "—")
                cells.append(f"{v['mean'] - f:+.2f}" if ok else "—")
        body.append(cells)
    w = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(hdr)]
    return "\n".join("  " + "  ".join(c.rjust(w[i]) for i, c in enumerate(line)) for line in [list(hdr)] + body)


def _discard(out: str) -> None:
    """A run that failed leaves nothing half-written behind (the directory was ours: it did not exist)."""
    if os.path.isdir(out):
        shutil.rmtree(out, ignore_errors=True)


def build_parser():
    ap = argparse.ArgumentParser(prog="gpt-recalibrate", formatter_class=argparse.RawDescriptionHelpFormatter,
                                 description=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--out", required=True, metavar="DIR", help="output directory (must not exist)")
    ap.add_argument("--config-dir", default="config", metavar="DIR",
                    help="the checkout's config/ (gpt-calibration.yaml, gpt-seed.yaml, scenarios/; default ./config)")
    ap.add_argument("--base-config", metavar="FILE",
                    help="configuration to recalibrate and compare against (default CONFIG_DIR/gpt-seed.yaml)")
    ap.add_argument("--levels", default=",".join(map(str, LEVELS_BL)), metavar="BL,...",
                    help="verification levels in %% BL (default 20,30,40,50,60)")
    ap.add_argument("--gptd", metavar="PATH", help="gptd to run (default: beside this script)")
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    a = ap.parse_args(argv)
    try:
        levels = [int(x) for x in a.levels.split(",") if x.strip()]
    except ValueError:
        ap.error(f"--levels {a.levels}: expected comma-separated integers (e.g. 20,40)")
    if not levels:
        ap.error("--levels: none given")
    cfg = a.config_dir
    cal_cfg = os.path.join(cfg, "gpt-calibration.yaml")
    cal_scn = os.path.join(cfg, "scenarios", "brake-calibration.yaml")
    base = a.base_config or os.path.join(cfg, "gpt-seed.yaml")
    scenarios = {b: os.path.join(cfg, "scenarios", f"verification-{b}bl.yaml") for b in levels}
    for p in [cal_cfg, cal_scn, base] + list(scenarios.values()):
        if not os.path.isfile(p):
            print(f"gpt-recalibrate: {p}: no such file (--config-dir names the checkout's config/)", file=sys.stderr)
            return 2
    if os.path.exists(a.out):
        print(f"gpt-recalibrate: {a.out}: exists; not overwriting it", file=sys.stderr)
        return 2
    try:
        exe = gptd_path(a.gptd)
    except RecalibrationError as e:
        print(f"gpt-recalibrate: {e}", file=sys.stderr)
        return 2
    try:
        schema_path = S.default_schema_path()
        schema = S.load_schema_file(schema_path) if schema_path else None
        os.makedirs(a.out)
        # 1. the calibration run
        cal_dir = os.path.join(a.out, "calibration")
        record(exe, cal_cfg, cal_scn, cal_dir)
        # 2. the fit (rising branch, eq. 3.3.2)
        trials = [read_trial(p, schema) for p in find_trials([cal_dir])]
        pairs = C.pairs_from_trials(trials)
        fit = C.calibrate(pairs, "gpt_power", "rising")
        fit["source"] = cal_dir
        snippet_path = os.path.join(a.out, "brake-snippet.yaml")
        C.write_new(snippet_path, C.config_snippet(fit, os.path.join(cal_dir, trials[0].name)), [])
        # 3. the recalibrated configuration
        new_cfg = os.path.join(a.out, "gpt-recalibrated.yaml")
        C.write_new(new_cfg, recalibrated_config(base, fit["fits"]["gpt"]["coefficients"],
                                                 os.path.basename(snippet_path)), [base])
        run_gptd(exe, ["--check-config", "--config", new_cfg])
        # 4. verification with both
        for b, scn in scenarios.items():
            record(exe, base, scn, os.path.join(a.out, "seed", f"v{b}"))
            record(exe, new_cfg, scn, os.path.join(a.out, "recalibrated", f"v{b}"))
        # 5. gpt-analyze's figures
        before = summarise([os.path.join(a.out, "seed", f"v{b}") for b in levels], schema)
        after = summarise([os.path.join(a.out, "recalibrated", f"v{b}") for b in levels], schema)
    except GptdError as e:
        _discard(a.out)
        print(f"gpt-recalibrate: gptd failed: {e}", file=sys.stderr)
        return 3
    except (RecalibrationError, C.CalibrationError, RecordingError, S.SchemaError) as e:
        _discard(a.out)
        print(f"gpt-recalibrate: {e}", file=sys.stderr)
        return 2
    rows, worse = [], []
    for f in sorted(set(before) & set(after)):
        r = {"intended_N": f, "seed": before[f], "recalibrated": after[f]}
        es, er = _err(before[f]["held_force_N"], f), _err(after[f]["held_force_N"], f)
        r["held_error_shrank"] = es is not None and er is not None and abs(er) < abs(es)
        if not r["held_error_shrank"]:
            worse.append(f)
        rows.append(r)
    if len(rows) != len(levels):
        print(f"gpt-recalibrate: {len(rows)} conditions analysed for {len(levels)} levels", file=sys.stderr)
        return 2
    g = fit["fits"]["gpt"]
    result = {"format": "gpt-recalibrate/1", "out": a.out, "base_config": base, "recalibrated_config": new_cfg,
              "calibration_recording": cal_dir, "snippet": snippet_path,
              "fit": {"coefficients": g["coefficients"], "pairs": g["n"], "rms_residual_A": g["rms_residual_A"],
                      "branch": "rising"},
              "calibration_pairs": pairs.to_dict(orient="records"), "levels_bl": levels, "rows": rows,
              "held_error_shrank_everywhere": not worse}
    with open(os.path.join(a.out, "recalibration.json"), "w", encoding="utf-8") as fh:
        json.dump(A._jsonable(result), fh, indent=2)
    if a.json:
        json.dump(A._jsonable(result), sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        c = g["coefficients"]
        print(f"calibration run: {cal_dir} ({len(pairs)} current levels, {g['n']} rising fitted, "
              f"rms residual {g['rms_residual_A'] * 1e3:.2f} mA)")
        print(f"fitted eq. 3.3.2: i = {c['c0_A']:+.5g} {c['c1_A']:+.5g} τ^1/2 {c['c2_A']:+.5g} τ^1/3 "
              f"{c['c3_A']:+.5g} τ^1/4  -> {new_cfg}")
        print("verification (§3.4.1; gpt-analyze): mean ± sd over samples; err = mean − intended")
        print("  Table 3.3: detected onset to detected termination (rise and fall included); "
              "held: from 0.3 s after the brake came on to its release")
        print(table(rows))
        if worse:
            print(f"held-force error NOT smaller at {', '.join(f'{f:g} N' for f in worse)}")
        else:
            print("held-force error smaller at every level")
    return 1 if worse else 0


if __name__ == "__main__":
    sys.exit(main())
