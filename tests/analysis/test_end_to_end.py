"""gpt-analyze on real gptd recordings of the shipped verification scenarios,
against the C++ validation (tests/integration/plant/analysis.hpp, printed by
gpt_plant_integration_test's Seed/Verification_ tests) on the same scenarios.

The two run the same scenario through different harnesses (gptd's runtime vs
the test's closed loop), so the trajectories differ slightly; measured on
this machine the pooled force means differ by ≤ 0.3 N and the delays by
≤ 3 ms. Tolerances: force FORCE_TOL_N, residual RESIDUAL_TOL_N, onset and
termination DELAY_TOL_S, episode count EPISODE_TOL.

Heel-strike and toe-off delays: the C++ test measures to the wearable's
switch mask (before the radio), the recording holds what the host received,
so ours are later by the radio's mean sampling delay plus latency,
1/(2·radio_rate_Hz) + radio_latency_s (13 ms with the defaults); checked
within RADIO_TOL_S.

Both run the seed's rig as the thesis ran it: the C++ test with its
seed_params(), gptd with config/gpt-seed.yaml (the shipped defaults with the
safety additions of DESIGN §9.7–§9.9, e.g. the gentle start, set to the
seed's Fig. 3.6).
"""
import json
import os
import re
import subprocess

import pytest
import yaml

from conftest import BUILD_DIR, SOURCE_DIR, tool

pytestmark = pytest.mark.integration

LEVELS = (0, 20, 30, 40, 50, 60)
TABLE_3_3 = {0: (4.5, 1.1), 20: (29.6, 2.8), 30: (47.5, 3.7), 40: (62.5, 3.8), 50: (77.7, 3.8), 60: (85.6, 4.1)}
FORCE_TOL_N = 1.0
RESIDUAL_TOL_N = 0.2
DELAY_TOL_S = 0.006
EPISODE_TOL = 2
RADIO_TOL_S = 0.004

CXX_TEST = os.path.join(BUILD_DIR, "bin", "gpt_plant_integration_test")
_PM = r"(nan|-?[0-9.]+)±(nan|-?[0-9.]+)"
CXX_LINE = re.compile(
    r"\[verification-(\d+)bl\.yaml\] walk T " + _PM + r" N \| active T " + _PM + r" N \(n=(\d+)\) \| onset " + _PM +
    r" \((\d+)\) term " + _PM + r" \((\d+)\) HS " + _PM + r" \((\d+)\) TO " + _PM + r" \((\d+)\) \| episodes (\d+)")


def _need(path):
    if not os.access(path, os.X_OK):
        pytest.skip(f"{path} not built (build the project first)")


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    _need(tool("gptd"))
    base = tmp_path_factory.mktemp("rec")
    dirs = {}
    for b in LEVELS:
        d = base / f"v{b}"
        scen = os.path.join(SOURCE_DIR, "config", "scenarios", f"verification-{b}bl.yaml")
        cfg = os.path.join(SOURCE_DIR, "config", "gpt-seed.yaml")
        r = subprocess.run([tool("gptd"), "--sim", "--fast", "--no-dds", "--log-level", "error", "--config", cfg,
                            "--scenario", scen, "--record", str(d)], capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        dirs[b] = d
    return dirs


@pytest.fixture(scope="module")
def cxx():
    _need(CXX_TEST)
    r = subprocess.run([CXX_TEST, "--gtest_filter=Seed/Verification_.*"], capture_output=True, text=True,
                       timeout=1200, env=dict(os.environ, CYCLONEDDS_URI="file://" + os.path.join(
                           SOURCE_DIR, "config", "dds", "loopback.xml")))
    out = {}
    for m in CXX_LINE.finditer(r.stdout):
        g = m.groups()
        f = [float(x) for x in g[1:]]
        out[int(g[0])] = {"walk": (f[0], f[1]), "active": (f[2], f[3], int(f[4])), "onset": (f[5], f[6], int(f[7])),
                          "term": (f[8], f[9], int(f[10])), "hs": (f[11], f[12], int(f[13])),
                          "to": (f[14], f[15], int(f[16])), "episodes": int(f[17])}
    assert sorted(out) == list(LEVELS), "could not read the C++ figures:\n" + r.stdout[-2000:]
    return out


@pytest.fixture(scope="module")
def report(recordings, tmp_path_factory):
    plots = tmp_path_factory.mktemp("plots")
    r = subprocess.run([tool("gpt-analyze"), "--json", "--plots", str(plots)] +
                       [str(recordings[b]) for b in LEVELS], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    assert [c["intended_force_N"] for c in rep["conditions"]] == [0.0, 28.0, 42.0, 56.0, 70.0, 84.0]
    return {b: c for b, c in zip(LEVELS, rep["conditions"])}, plots


def _radio_delay_s(recdir):
    with open(os.path.join(recdir, "trial-0001.yaml")) as f:
        s = yaml.safe_load(f)["scenario"]["sensors"]
    return 0.5 / float(s["radio_rate_Hz"]) + float(s["radio_latency_s"])


@pytest.mark.parametrize("b", LEVELS)
def test_agrees_with_the_cxx_validation(b, report, cxx, recordings):
    c, ref = report[0][b], cxx[b]
    assert c["trials"] == 5 and c["force_source"] == "true_tension_N" and c["event_source"] == "truth"
    radio = _radio_delay_s(recordings[b])
    for key, cx in (("heel_strike_s", ref["hs"]), ("toe_off_s", ref["to"])):
        assert c[key]["n"] == cx[2]
        assert c[key]["mean"] - cx[0] == pytest.approx(radio, abs=RADIO_TOL_S), key
    if b == 0:
        assert c["all_walking_episodes"]["episodes"] == 0 == ref["episodes"]
        assert c["residual_N"]["mean"] == pytest.approx(ref["walk"][0], abs=RESIDUAL_TOL_N)
        assert c["residual_N"]["sd"] == pytest.approx(ref["walk"][1], abs=RESIDUAL_TOL_N)
        return
    a = c["all_walking_episodes"]
    assert abs(a["episodes"] - ref["episodes"]) <= EPISODE_TOL
    assert a["force_N"]["mean"] == pytest.approx(ref["active"][0], abs=FORCE_TOL_N)
    assert a["force_N"]["sd"] == pytest.approx(ref["active"][1], abs=FORCE_TOL_N)
    assert a["onset_s"]["mean"] == pytest.approx(ref["onset"][0], abs=DELAY_TOL_S)
    assert a["termination_s"]["mean"] == pytest.approx(ref["term"][0], abs=DELAY_TOL_S)


@pytest.mark.parametrize("b", LEVELS)
def test_table_3_3_within_the_seed_spread(b, report):
    c = report[0][b]
    mean, sd = TABLE_3_3[b]
    key = "residual_N" if b == 0 else "force_N"
    assert c[key]["mean"] == pytest.approx(mean, abs=sd), f"Table 3.3 {b} % BL"
    if b:
        assert c["steps"] >= 25 and c["force_step_means_N"]["n"] == c["steps"]


def test_plots_written(report):
    _, plots = report
    names = set(os.listdir(plots))
    for stem in ["fig3.9-trial-0-N", "fig3.9-trial-56-N", "fig3.11-peak-propulsion", "fig3.12-propulsion-impulse",
                 "fig3.13-asymmetry"]:
        assert {f"{stem}.svg", f"{stem}.png"} <= names
