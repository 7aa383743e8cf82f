"""gpt-calibrate: least-squares fits of eq. 3.3.2 and eqs. 2.3.1/2.3.2, the config snippet."""
import os
import subprocess

import numpy as np
import pytest
import yaml

from conftest import tool
from gpt_analysis import calibrate as C

R_GPT = 0.0159
R_FD = 0.0127


def _write_pairs(path, rows, header="current_A,force_N"):
    with open(path, "w") as f:
        f.write(header + "\n")
        for r in rows:
            f.write(",".join(f"{x:.9g}" if isinstance(x, float) else str(x) for x in r) + "\n")
    return str(path)


def test_power_model_recovers_the_seed_curve(tmp_path):
    F = np.linspace(6.0, 110.0, 27)
    i = C.current_A(C.SEED["gpt"], F * R_GPT)
    res = C.calibrate(C.read_pairs(_write_pairs(tmp_path / "p.csv", zip(i, F)), R_GPT), "gpt_power")
    f = res["fits"]["gpt"]
    assert f["n"] == 27 and f["rms_residual_A"] < 1e-8
    # Reference values of eq. 3.3.2 (computed from the printed coefficients).
    for F_N, i_A in ((28, 0.0729), (42, 0.0959), (56, 0.1146), (70, 0.1305), (84, 0.1445)):
        assert C.current_A(list(f["coefficients"].values()), [F_N * R_GPT])[0] == pytest.approx(i_A, abs=6e-5)


def test_noisy_pairs_give_residuals_of_the_noise(tmp_path):
    rng = np.random.default_rng(3)
    F = np.repeat(np.linspace(6.0, 110.0, 12), 5)
    i = C.current_A(C.SEED["gpt"], F * R_GPT) + rng.normal(0.0, 0.002, len(F))
    f = C.calibrate(C.read_pairs(_write_pairs(tmp_path / "p.csv", zip(i, F)), R_GPT), "gpt_power")["fits"]["gpt"]
    assert 0.0012 < f["residual_sd_A"] < 0.0028
    assert np.mean(f["residuals_A"]) == pytest.approx(0.0, abs=1e-9)   # least squares with an intercept
    fit_56 = C.current_A(list(f["coefficients"].values()), [56 * R_GPT])[0]
    assert fit_56 == pytest.approx(0.1146, abs=0.002)


def test_hysteresis_branches_from_the_order_of_the_rows(tmp_path):
    # §2.3.1: currents stepped up, then down; torques from the two seed branches.
    F = np.concatenate([np.linspace(10, 110, 11), np.linspace(100, 10, 10)])
    rising = np.arange(len(F)) <= 10
    i = np.where(rising, C.current_A(C.SEED["rising"], F * R_FD), C.current_A(C.SEED["falling"], F * R_FD))
    p = _write_pairs(tmp_path / "h.csv", zip(i, F))
    df = C.read_pairs(p, R_FD)
    assert list(df["direction"]) == ["rising"] * 11 + ["falling"] * 10
    fits = C.calibrate(df, "force_display_hysteresis")["fits"]
    ri = C.current_A(list(fits["rising"]["coefficients"].values()), [60 * R_FD])[0]
    fa = C.current_A(list(fits["falling"]["coefficients"].values()), [60 * R_FD])[0]
    assert ri == pytest.approx(0.1217, abs=2e-4) and fa == pytest.approx(0.1134, abs=2e-4)


def test_direction_column_and_torque_pairs(tmp_path):
    tau = np.linspace(0.1, 1.4, 8)
    rows = [(float(C.current_A(C.SEED["rising"], [t])[0]), float(t), "rising") for t in tau] + \
           [(float(C.current_A(C.SEED["falling"], [t])[0]), float(t), "falling") for t in tau]
    p = _write_pairs(tmp_path / "d.csv", rows, header="current_A,torque_Nm,direction")
    fits = C.calibrate(C.read_pairs(p, R_FD), "force_display_hysteresis")["fits"]
    for k in ("rising", "falling"):
        assert np.allclose(list(fits[k]["coefficients"].values()), C.SEED[k], rtol=1e-4, atol=1e-6)


def test_bad_inputs_are_named(tmp_path):
    with pytest.raises(C.CalibrationError, match="missing column 'current_A'"):
        C.read_pairs(_write_pairs(tmp_path / "a.csv", [(1, 2)], header="amps,force_N"), R_GPT)
    with pytest.raises(C.CalibrationError, match="missing column 'torque_Nm' or 'force_N'"):
        C.read_pairs(_write_pairs(tmp_path / "b.csv", [(1, 2)], header="current_A,N"), R_GPT)
    with pytest.raises(C.CalibrationError, match="row 2 of the data: column 'force_N': not a number: 'x'"):
        C.read_pairs(_write_pairs(tmp_path / "c.csv", [(0.1, 10.0), (0.2, "x")]), R_GPT)
    df = C.read_pairs(_write_pairs(tmp_path / "d.csv", [(0.1, 10.0), (0.2, 20.0), (0.3, 30.0)]), R_GPT)
    with pytest.raises(C.CalibrationError, match="needs at least 4"):
        C.calibrate(df, "gpt_power")
    with pytest.raises(C.CalibrationError, match="no such file"):
        C.read_pairs(str(tmp_path / "none.csv"), R_GPT)


def _snippet_cli(run_tool, tmp_path, model, rows, radius):
    p = _write_pairs(tmp_path / f"{model}.csv", rows)
    out_cfg = tmp_path / f"{model}.yaml"
    r = run_tool("gpt-calibrate", "--model", model, "--config-out", str(out_cfg), "--plots", str(tmp_path / model), p)
    assert r.returncode == 0, r.stderr
    return p, out_cfg, r


@pytest.mark.parametrize("model", ["gpt_power", "force_display_hysteresis"])
def test_config_snippet_is_accepted_by_gptd(model, tmp_path, run_tool):
    gptd = tool("gptd")
    if not os.access(gptd, os.X_OK):
        pytest.skip(f"{gptd} not built")
    if model == "gpt_power":
        F = np.linspace(6.0, 110.0, 20)
        rows = list(zip(C.current_A(C.SEED["gpt"], F * R_GPT), F))
    else:
        F = np.concatenate([np.linspace(10, 110, 11), np.linspace(100, 10, 10)])
        rows = list(zip(np.concatenate([C.current_A(C.SEED["rising"], F[:11] * R_FD),
                                        C.current_A(C.SEED["falling"], F[11:] * R_FD)]), F))
    p, cfg, r = _snippet_cli(run_tool, tmp_path, model, rows, None)
    doc = yaml.safe_load(cfg.read_text())
    assert doc["brake"]["model"] == model
    keys = ["gpt"] if model == "gpt_power" else ["rising", "falling"]
    for k in keys:
        assert set(doc["brake"][k]) == {"c0_A", "c1_A", "c2_A", "c3_A"}
    chk = subprocess.run([gptd, "--check-config", str(cfg)], capture_output=True, text=True)
    assert chk.returncode == 0, chk.stderr + chk.stdout
    assert {f"brake-calibration.{e}" for e in ("svg", "png")} <= set(os.listdir(tmp_path / model))
    # Never overwrite: the snippet, an input, or the figures.
    before = cfg.read_text()
    again = run_tool("gpt-calibrate", "--model", model, "--config-out", str(cfg), p)
    assert again.returncode == 1 and "exists; not overwriting" in again.stderr and cfg.read_text() == before
    same = run_tool("gpt-calibrate", "--model", model, "--config-out", p, p)
    assert same.returncode == 1 and "is an input" in same.stderr


def test_a_corrupted_snippet_is_rejected_by_gptd(tmp_path, run_tool):
    """The check above could pass with any file gptd ignores: show it does not."""
    gptd = tool("gptd")
    if not os.access(gptd, os.X_OK):
        pytest.skip(f"{gptd} not built")
    F = np.linspace(6.0, 110.0, 20)
    _, cfg, _ = _snippet_cli(run_tool, tmp_path, "gpt_power", list(zip(C.current_A(C.SEED["gpt"], F * R_GPT), F)),
                             None)
    bad = tmp_path / "bad.yaml"
    bad.write_text(cfg.read_text().replace("c3_A", "c4_A"))
    chk = subprocess.run([gptd, "--check-config", str(bad)], capture_output=True, text=True)
    assert chk.returncode != 0 and "c4_A" in chk.stderr
