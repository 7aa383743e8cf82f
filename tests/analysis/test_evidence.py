"""./tools/bench figure 7 (controller evidence) end to end on one walker at one level.

Runs `tools/bench --no-build --only 7` on the healthy walker at 40 % BL with
GPT_EVIDENCE_TRIALS trials (default 2) per configuration, then checks the table's
structure, that every number is finite, and that each cell is what gpt-analyze's
own --json says for the same recordings. Whether the targets are met is not
asserted: the table reports it."""
import json
import math
import os
import subprocess
import sys

import pytest
import yaml

from conftest import BUILD_DIR, SOURCE_DIR, tool
from gpt_analysis import evidence as E

TRIALS = int(os.environ.get("GPT_EVIDENCE_TRIALS", "2"))
RESISTED = ["onset_ms", "termination_ms", "mean_error_pct", "peak_ratio", "sigma_N", "slack_pct", "wrong_phase_Ns",
            "outside_window_Ns", "positive_work_J", "onset_detect_ms", "onset_force_ms", "termination_detect_ms",
            "termination_force_ms", "onset_half_ms", "termination_half_ms"]
NO_TARGET = {"slack_pct", "onset_detect_ms", "onset_force_ms", "termination_detect_ms", "termination_force_ms",
             "onset_half_ms", "termination_half_ms"}


def _need_tools():
    for name in ("gptd", "gpt-analyze"):
        if not os.access(tool(name), os.X_OK):
            pytest.skip(f"{tool(name)} not built (build the project first)")


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    _need_tools()
    d = tmp_path_factory.mktemp("evidence")
    out = d / "ev"
    j = d / "bench.json"
    p = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "tools", "bench"), "--no-build", "--build-dir",
                        BUILD_DIR, "--only", "7", "--walkers", "healthy", "--levels", "40", "--trials", str(TRIALS),
                        "--json", str(j), "--evidence-dir", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    with open(j) as f:
        doc = json.load(f)
    return {"stdout": p.stdout, "doc": doc, "out": out}


def _analyze(rec):
    p = subprocess.run([tool("gpt-analyze"), "--json", str(rec)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    conds = json.loads(p.stdout)["conditions"]
    assert len(conds) == 1
    return conds[0]


def test_table_structure(bench):
    doc, text = bench["doc"], bench["stdout"]
    ev = doc["raw"]["evidence"]
    assert ev["trials"] == TRIALS and ev["walkers"] == ["healthy"] and ev["levels"] == [40]
    rows = ev["rows"]
    assert [r["metric"] for r in rows] == RESISTED          # no 0 % BL level: no residual row
    fig7 = [r for r in doc["figures"] if r["figure"] == "7"]
    assert len(fig7) == len(rows)
    for r, f in zip(rows, fig7):
        assert r["walker"] == "healthy" and r["level_pct"] == 40 and r["intended_N"] == 56.0
        assert r["trials"] == [TRIALS, TRIALS]
        for k in ("seed", "ours"):
            assert isinstance(r[k], float) and math.isfinite(r[k]), (r["metric"], k, r[k])
        assert (r["met"] is None) == (r["metric"] in NO_TARGET), r["metric"]
        assert f["ours"] == r["ours"] and f["reference"] == r["seed"] and f["met"] == r["met"]
    assert "Figure 7, controller evidence" in text
    assert "| metric | target | 40 % BL (56 N) |" in text
    for r in rows:
        assert r["label"] in text
    # The generated scenario: the shipped file's trial, TRIALS times, at 40 % of 140 N.
    with open(bench["out"] / "scenarios" / "healthy-40bl.yaml") as f:
        sc = yaml.safe_load(f)
    starts = [c for c in sc["script"] if c["command"] == "start"]
    assert len(starts) == TRIALS and all(c["percent_bl"] == 40 for c in starts)


def test_cells_agree_with_gpt_analyze(bench):
    rows = {r["metric"]: r for r in bench["doc"]["raw"]["evidence"]["rows"]}
    for tag in ("seed", "ours"):
        rec = bench["out"] / "rec" / "healthy" / "40bl" / tag
        assert len(list(rec.glob("trial-*.csv"))) == TRIALS
        c = _analyze(rec)
        g = c["controller"]
        assert c["trials"] == TRIALS and g["full_force_steps"] > 0
        want = {
            "onset_ms": 1e3 * c["onset_s"]["mean"],
            "termination_ms": 1e3 * c["termination_s"]["mean"],
            "mean_error_pct": 100 * abs(g["mean_over_intended"] - 1),
            "peak_ratio": g["peak_over_intended"]["max"],
            "sigma_N": g["step_means_N"]["sd"],
            "slack_pct": 100 * g["slack_fraction"],
            "wrong_phase_Ns": g["wrong_phase_per_stride_Ns"],
            "outside_window_Ns": g["outside_window_per_stride_Ns"],
            "positive_work_J": g["positive_work_max_J"],
            "onset_detect_ms": 1e3 * g["delay_split_s"]["onset_command_s"]["mean"],
            "onset_force_ms": 1e3 * g["delay_split_s"]["onset_force_s"]["mean"],
            "termination_detect_ms": 1e3 * g["delay_split_s"]["termination_command_s"]["mean"],
            "termination_force_ms": 1e3 * g["delay_split_s"]["termination_force_s"]["mean"],
            "onset_half_ms": 1e3 * g["delay_split_s"]["onset_half_force_s"]["mean"],
            "termination_half_ms": 1e3 * g["delay_split_s"]["termination_half_force_s"]["mean"],
        }
        for k, v in want.items():
            assert rows[k][tag] == pytest.approx(v, rel=1e-12, abs=1e-12), (tag, k)
        # The split adds up to gpt-analyze's own delays.
        assert want["onset_detect_ms"] + want["onset_force_ms"] == pytest.approx(want["onset_ms"], abs=1e-6)
        assert want["termination_detect_ms"] + want["termination_force_ms"] == pytest.approx(
            want["termination_ms"], abs=1e-6)


def test_a_refused_variant_names_file_and_line(tmp_path):
    _need_tools()
    doc = E.make_scenario(SOURCE_DIR, "hemiparetic", 20, 2)
    good = E.write_scenario(doc, str(tmp_path / "hemi.yaml"))
    cfg = os.path.join(SOURCE_DIR, "config", "gpt-plus.yaml")
    E.check_scenario(tool("gptd"), cfg, good)             # the generated variant loads
    bad = tmp_path / "dup.yaml"
    bad.write_text(open(good).read() + "seed: 5\n")
    with pytest.raises(E.EvidenceError) as ei:
        E.check_scenario(tool("gptd"), cfg, str(bad))
    assert f"{bad}:" in str(ei.value) and "duplicate key" in str(ei.value)
    doc["subject"]["paretic_stance_scale"] = 1.6           # beyond the loader's (0, 1.5]
    flight = E.write_scenario(doc, str(tmp_path / "flight.yaml"))
    with pytest.raises(E.EvidenceError, match="paretic_stance_scale"):
        E.check_scenario(tool("gptd"), cfg, flight)


def test_another_configuration_is_measured_as_ours(tmp_path):
    """--ours-config: figure 7 measures that file against the seed's; a missing one is named."""
    _need_tools()
    with pytest.raises(E.EvidenceError, match="nope.yaml: no such configuration file"):
        E.run(tool("gptd"), tool("gpt-analyze"), SOURCE_DIR, str(tmp_path / "ev0"), ["healthy"], [0], 1,
              ours_config=str(tmp_path / "nope.yaml"))
    cfg = tmp_path / "aim.yaml"
    cfg.write_text(f"base: {os.path.join(SOURCE_DIR, 'config', 'gpt-plus.yaml')}\nforce_loop:\n  learn_aim: true\n")
    res = E.run(tool("gptd"), tool("gpt-analyze"), SOURCE_DIR, str(tmp_path / "ev"), ["healthy"], [0], 1,
                ours_config=str(cfg))
    cell = res["healthy"][0]
    logs = sorted(p.name for p in (tmp_path / "ev").glob("gptd-*.log"))
    assert logs == ["gptd-healthy-0bl-ours.log", "gptd-healthy-0bl-seed.log"]
    assert cell["ours"]["recording"].endswith(os.path.join("healthy", "0bl", "ours"))
    # Each recording's sidecar names the configuration it ran with.
    side = sorted((tmp_path / "ev" / "rec" / "healthy" / "0bl" / "ours").glob("trial-*.yaml"))
    assert side and "aim.yaml" in side[0].read_text()
    md = E.markdown(E.cells(res), "aim.yaml")
    assert "ours = aim.yaml" in md
