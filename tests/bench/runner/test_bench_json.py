"""tools/bench --quick: the table it prints and the JSON it writes agree and
have the documented shape (docs/performance.md): every figure 1-7 present,
each row with our value (a number or a reason such as "not built"), the
reference, the ratio of the two, the target and a verdict."""

import json
import math
import os
import subprocess

import pytest

BENCH = os.environ.get("GPT_BENCH")
BUILD = os.environ.get("GPT_BUILD_DIR")
ROW_KEYS = {"figure", "name", "unit", "ours", "reference", "reference_name", "ratio", "target", "met", "note"}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    if not BENCH or not BUILD:
        pytest.skip("GPT_BENCH / GPT_BUILD_DIR not set (run through ctest)")
    out = tmp_path_factory.mktemp("bench") / "bench.json"
    p = subprocess.run([BENCH, "--quick", "--no-build", "--build-dir", BUILD, "--json", str(out), "--domain", "212"],
                       capture_output=True, text=True, timeout=850)
    assert p.returncode == 0, p.stderr[-2000:]
    with open(out) as f:
        return json.load(f), p.stdout


def test_document_shape(run):
    doc, _ = run
    assert doc["quick"] is True
    assert {"date", "machine", "figures", "raw", "durations"} <= set(doc)
    assert doc["machine"]["cpus"] >= 1
    assert {str(i) for i in range(1, 8)} <= {r["figure"] for r in doc["figures"]}


def test_rows(run):
    doc, _ = run
    for r in doc["figures"]:
        assert set(r) == ROW_KEYS, r
        assert r["met"] in (True, False, None), r
        if isinstance(r["ours"], str):
            assert r["ours"], r  # a reason, e.g. "not built"
            assert r["met"] is None, r  # no verdict without a number
        else:
            assert isinstance(r["ours"], (int, float)) and math.isfinite(r["ours"]), r
        if isinstance(r["ours"], (int, float)) and isinstance(r["reference"], (int, float)) and r["reference"]:
            assert r["ratio"] == pytest.approx(r["ours"] / r["reference"], rel=1e-9), r


def test_measured_here(run):
    """The parts built in this tree give numbers, not reasons."""
    doc, _ = run
    by = {}
    for r in doc["figures"]:
        by.setdefault(r["figure"], []).append(r)
    step = [r for r in by["1"] if r["name"] == "control step median"]
    assert step and step[0]["ours"] > 0
    alloc = [r for r in by["1"] if r["name"].startswith("allocations per step")]
    assert alloc and alloc[0]["ours"] == 0, alloc
    assert any(isinstance(r["ours"], float) and r["ours"] > 1 for r in by["2"])
    assert len([r for r in by["5"] if isinstance(r["ours"], float)]) == 9  # peak RSS x 6, resident at the end x 3
    assert len([r for r in by["6"] if isinstance(r["ours"], float)]) == 4


def test_table_printed(run):
    doc, text = run
    # The main table is the block after the heading line; figure 7's per-walker tables follow it.
    lines = [l for l in text.split("\n\n")[1].splitlines() if l.startswith("| ")]
    assert lines[0].startswith("| # | figure | ours | reference (same run) | ratio | target | met |")
    assert len(lines) == 1 + len(doc["figures"])
