"""gpt-recalibrate end to end (§2.3.1, §3.6): the calibration run against the
virtual plant, the fit, and two verification levels (§3.4.1) with the seed's
calibration and with the new one."""
import json
import os

import pytest

from conftest import SOURCE_DIR


@pytest.mark.integration
def test_recalibration_shrinks_the_held_force_error(run_tool, tmp_path):
    out = tmp_path / "recal"
    p = run_tool("gpt-recalibrate", "--out", str(out), "--config-dir", os.path.join(SOURCE_DIR, "config"),
                 "--levels", "20,40", "--json")
    assert p.returncode == 0, p.stdout + p.stderr
    res = json.loads(p.stdout)
    # The calibration run: 8 rising + 7 falling levels, the falling branch above the rising one
    # at equal current (the plant brake's hysteresis, §2.3.1 Fig. 2.4a).
    pairs = res["calibration_pairs"]
    assert len(pairs) == 15
    rising = {round(q["current_A"], 6): q["force_N"] for q in pairs if q["direction"] == "rising"}
    falling = {round(q["current_A"], 6): q["force_N"] for q in pairs if q["direction"] == "falling"}
    assert all(falling[i] > rising[i] for i in falling)
    assert res["fit"]["pairs"] == 8 and res["fit"]["rms_residual_A"] < 0.005
    rows = {r["intended_N"]: r for r in res["rows"]}
    assert sorted(rows) == [28.0, 56.0]
    for f, r in rows.items():
        seed = r["seed"]["held_force_N"]["mean"] - f
        new = r["recalibrated"]["held_force_N"]["mean"] - f
        assert abs(new) < abs(seed), (f, seed, new)
        assert abs(new) < 0.05 * f, (f, new)            # within 5 % of the intended force
        assert r["recalibrated"]["steps"] >= 40
        # Table 3.3's figure averages the rise and the fall too, so with the brake calibrated
        # statically it lies below the held force.
        assert r["recalibrated"]["force_N"]["mean"] < r["recalibrated"]["held_force_N"]["mean"]
    assert res["held_error_shrank_everywhere"] is True
    for name in ("brake-snippet.yaml", "gpt-recalibrated.yaml", "recalibration.json"):
        assert (out / name).is_file()
    g = run_tool("gptd", "--check-config", str(out / "gpt-recalibrated.yaml"))
    assert g.returncode == 0, g.stderr


def test_existing_output_directory_is_refused(run_tool, tmp_path):
    p = run_tool("gpt-recalibrate", "--out", str(tmp_path), "--config-dir", os.path.join(SOURCE_DIR, "config"))
    assert p.returncode == 2 and "exists" in p.stderr


def test_missing_config_dir_is_named(run_tool, tmp_path):
    p = run_tool("gpt-recalibrate", "--out", str(tmp_path / "x"), "--config-dir", str(tmp_path / "nowhere"))
    assert p.returncode == 2 and "gpt-calibration.yaml" in p.stderr


def test_a_failing_gptd_leaves_nothing_behind(run_tool, tmp_path):
    out = tmp_path / "x"
    p = run_tool("gpt-recalibrate", "--out", str(out), "--config-dir", os.path.join(SOURCE_DIR, "config"),
                 "--gptd", "/bin/false")
    assert p.returncode == 3 and "gptd failed" in p.stderr and "/bin/false" in p.stderr
    assert not out.exists()
