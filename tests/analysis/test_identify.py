"""gpt-identify (tools/analysis/gpt_analysis/identify.py + build/bin/gpt-identify-run):
the summary on hand-made rows, and end to end against the virtual plant's shafts
(§2.3.2, Fig. 2.5: converged within ±5 % of the plant's true J and b)."""
import json
import os

import numpy as np
import pandas as pd
import pytest

from gpt_analysis import identify as I


def _frame(n, J, b):
    t = np.arange(n) * 0.01
    return pd.DataFrame({"t_s": t, "J_hat_kgm2": J, "b_hat_Nms": b, "error_rad": np.full(n, 0.02)})


def test_summary_is_the_mean_of_the_last_5000_points():
    n = 6000
    J = np.concatenate([np.full(1000, 9e-5), np.full(5000, 5.7e-5)])   # the first 1000 are not counted
    b = np.concatenate([np.full(1000, 1e-5), np.linspace(7.3e-5, 7.5e-5, 5000)])
    s = I.summarise({"plant": "motor", "J_true_kgm2": 5.6e-5, "b_true_Nms": 7.45e-5, "rate_Hz": 100.0},
                    _frame(n, J, b))
    assert s["J"]["estimate"] == pytest.approx(5.7e-5)
    assert s["b"]["estimate"] == pytest.approx(7.4e-5)
    assert s["J"]["error_percent"] == pytest.approx(100 * (5.7 / 5.6 - 1))
    assert s["J"]["within_5_percent_of_mean"] and s["b"]["within_5_percent_of_mean"]
    assert s["converged"]
    assert s["tracking_error_rms_rad"] == pytest.approx(0.02)
    assert s["window_s"] == [pytest.approx(10.0), pytest.approx(59.99)]


def test_summary_not_converged_outside_the_band_or_far_from_truth():
    n = 5000
    wobble = np.where(np.arange(n) % 2, 1.08, 0.92) * 5.6e-5     # ±8 % about the mean
    s = I.summarise({"plant": "motor", "J_true_kgm2": 5.6e-5, "b_true_Nms": 7.45e-5}, _frame(n, wobble, 7.45e-5))
    assert not s["J"]["within_5_percent_of_mean"] and not s["converged"]
    s = I.summarise({"plant": "motor", "J_true_kgm2": 5.6e-5, "b_true_Nms": 7.45e-5}, _frame(n, 6.0e-5, 7.45e-5))
    assert s["J"]["within_5_percent_of_mean"] and not s["J"]["converged"]   # +7 % from the truth


def test_summary_needs_5000_rows():
    with pytest.raises(I.IdentifyError, match="5000"):
        I.summarise({"plant": "motor", "J_true_kgm2": 5.6e-5, "b_true_Nms": 7.45e-5}, _frame(100, 5.6e-5, 7.45e-5))


def test_read_run_names_a_foreign_file(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("t_s,J_hat_kgm2\n0,1\n")
    with pytest.raises(I.IdentifyError, match="not a gpt-identify-run CSV"):
        I.read_run(str(p))


@pytest.mark.integration
def test_end_to_end_both_shafts_converge(run_tool, tmp_path):
    out = tmp_path / "ident"
    r = run_tool("gpt-identify", "--out", str(out), "--plots", "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["converged"]
    by = {x["shaft"]: x for x in s["shafts"]}
    assert set(by) == {"motor", "motor_coupler"}
    assert by["motor"]["J"]["true"] == pytest.approx(5.60e-5) and by["motor_coupler"]["J"]["true"] == pytest.approx(5.98e-5)
    for x in by.values():
        for k in ("J", "b"):
            assert abs(x[k]["error_percent"]) < 5.0, (x["shaft"], k, x[k])
            assert x[k]["within_5_percent_of_mean"]
    # The coupler's inertia is seen (Fig. 2.5b vs 2.5a).
    assert by["motor_coupler"]["J"]["estimate"] > by["motor"]["J"]["estimate"]
    for f in ("ident-motor.csv", "ident-motor_coupler.csv", "ident.json", "ident-fig2.5.svg", "ident-fig2.5.png"):
        assert (out / f).stat().st_size > 0, f
    assert json.loads((out / "ident.json").read_text()) == s
    # Never overwrites what it wrote.
    r2 = run_tool("gpt-identify", "--out", str(out), "--shaft", "motor")
    assert r2.returncode == 2 and "not overwriting" in r2.stderr


@pytest.mark.integration
def test_encoder_velocity_is_biased_and_reported_not_converged(run_tool, tmp_path):
    r = run_tool("gpt-identify", "--out", str(tmp_path / "e"), "--shaft", "motor", "--velocity", "encoder", "--json")
    assert r.returncode == 1, r.stderr       # not converged within ±5 % of the truth
    s = json.loads(r.stdout)
    assert s["shafts"][0]["velocity"] == "encoder"
    assert s["shafts"][0]["b"]["error_percent"] > 10.0


@pytest.mark.integration
def test_bad_config_is_named(run_tool, tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("ident:\n  gamma_J: -1\n")
    r = run_tool("gpt-identify", "--out", str(tmp_path / "o"), "--shaft", "motor", "--config", str(cfg))
    assert r.returncode == 2
    assert "bad.yaml" in r.stderr and "gamma_J" in r.stderr
