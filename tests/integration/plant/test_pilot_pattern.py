"""The pilot study of §3.4.2 / §3.5.2 (Table 3.1, Figs. 3.11-3.13) on the
simulated participant: gptd --sim --fast runs the shipped scenarios
config/scenarios/pilot-*.yaml (0-60 % of a 133.3 N baseline, five trials
each) with the seed's rig settings (config/gpt-seed.yaml), and the same
scripts on walkers of other mass, speed, cadence and asymmetry; gpt-analyze
--json computes the pilot metrics from the truth AP-GRF columns, and its
--plots writes the Fig. 3.11-3.13-style figures.

The pattern of §3.5.2 checked on every walker:
- the resisted leg's mean peak propulsion grows with resistance (each
  condition above 0 % BL higher than 0 % BL, 60 % higher than 30 %);
- the unresisted leg's mean peak stays within +-UR_PEAK_TOL of its 0 % BL value;
- R > UR (one-tailed Fisher-Pitman permutation test, p < 0.05) for peaks at
  30-60 % BL and for impulses at 40-60 % BL;
- θ (eq. 3.4.1) rises with resistance (60 % above 30 % above 0 %).
The table printed (pytest -s) is what docs/plant.md quotes.
"""
import json
import os
import subprocess
from concurrent.futures import ThreadPoolExecutor

import pytest
import yaml

SOURCE_DIR = os.environ.get("GPT_SOURCE_DIR") or os.path.abspath(
    os.path.join(os.path.dirname(__file__), "..", "..", ".."))
BUILD_DIR = os.environ.get("GPT_BUILD_DIR") or os.path.join(SOURCE_DIR, "build")
GPTD = os.path.join(BUILD_DIR, "bin", "gptd")
ANALYZE = os.path.join(BUILD_DIR, "bin", "gpt-analyze")

LEVELS = (0, 20, 30, 40, 50, 60)
OTHER_TRIALS = 2
P_MAX = 0.05
UR_PEAK_TOL = 0.10

# Walkers other than the shipped participant (68 kg, 1.2 m/s, 110 steps/min,
# unresisted share 0.49): the subject section of the pilot scenarios is
# overridden with these keys.
WALKERS = {
    "shipped": {},
    "light-slow": {"mass_kg": 52.0, "speed_m_s": 0.9, "cadence_steps_min": 100, "stance_fraction": 0.62},
    "heavy-asymmetric": {"mass_kg": 92.0, "speed_m_s": 1.05, "cadence_steps_min": 104, "stance_fraction": 0.62,
                         "paretic_propulsion_share": 0.45, "paretic_stance_scale": 1.04,
                         "paretic_is_resisted": False},
}


def _need(path):
    if not os.access(path, os.X_OK):
        pytest.skip(f"{path} not built (build the project first)")


def _scenario(level, overrides, outdir):
    """The shipped pilot scenario, or for another walker its subject
    overridden and its script cut to the first OTHER_TRIALS trials (to keep
    the test's run time down; each trial still gives 20-30 steps per leg)."""
    src = os.path.join(SOURCE_DIR, "config", "scenarios", f"pilot-{level}bl.yaml")
    if not overrides:
        return src
    with open(src) as f:
        s = yaml.safe_load(f)
    s["subject"].update(overrides)
    starts = [c["t_s"] for c in s["script"] if c["command"] == "start"]
    cut = starts[OTHER_TRIALS]
    s["script"] = [c for c in s["script"] if c["t_s"] < cut]
    s["end_time_s"] = cut - 1
    path = os.path.join(outdir, f"pilot-{level}bl.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(s, f, sort_keys=False)
    return path


def _run_gptd(scenario, recdir):
    cfg = os.path.join(SOURCE_DIR, "config", "gpt-seed.yaml")
    r = subprocess.run([GPTD, "--sim", "--fast", "--no-dds", "--log-level", "error", "--config", cfg,
                        "--scenario", scenario, "--record", recdir], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"{scenario}: {r.stderr}"


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    _need(GPTD)
    _need(ANALYZE)
    base = tmp_path_factory.mktemp("pilot")
    jobs = []
    for name, ov in WALKERS.items():
        wdir = base / name
        wdir.mkdir()
        for b in LEVELS:
            jobs.append((_scenario(b, ov, str(wdir)), str(wdir / f"rec-{b}")))
    with ThreadPoolExecutor(max_workers=2) as ex:
        list(ex.map(lambda j: _run_gptd(*j), jobs))
    def analyse(name):
        wdir = base / name
        plots = wdir / "plots"
        # Figures only for the shipped participant (they cost time, not checks).
        args = ["--plots", str(plots)] if name == "shipped" else []
        r = subprocess.run([ANALYZE, "--json", *args] + [str(wdir / f"rec-{b}") for b in LEVELS],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        conds = json.loads(r.stdout)["conditions"]
        assert len(conds) == len(LEVELS), [c["name"] for c in conds]
        assert [c["intended_force_N"] for c in conds] == pytest.approx([1.333 * b for b in LEVELS], abs=0.01)
        return {b: c["pilot"] for b, c in zip(LEVELS, conds)}, plots

    with ThreadPoolExecutor(max_workers=2) as ex:
        out = dict(zip(WALKERS, ex.map(analyse, list(WALKERS))))
    for name in WALKERS:
        print(_table(name, out[name][0]))
    return out


def _table(name, pil):
    lines = [f"[{name}] %BL | peak/BW R  UR | impulse/BW·s R  UR | θ | p peak | p impulse | steps R UR"]
    for b in LEVELS:
        p = pil[b]
        r, u = p["resisted"], p["unresisted"]
        lines.append(f"[{name}] {b:3d} | {r['peak_propulsion_bw']['mean']:.3f} {u['peak_propulsion_bw']['mean']:.3f} | "
                     f"{r['impulse_bw_s']['mean']:.4f} {u['impulse_bw_s']['mean']:.4f} | "
                     f"{p['asymmetry_theta']:+.3f} | {p['peak_resisted_gt_unresisted']['p']:.4f} | "
                     f"{p['impulse_resisted_gt_unresisted']['p']:.4f} | "
                     f"{r['peak_propulsion_N']['n']} {u['peak_propulsion_N']['n']}")
    return "\n".join(lines)


@pytest.mark.parametrize("walker", list(WALKERS))
def test_resisted_peaks_grow_with_resistance(walker, reports):
    pil = reports[walker][0]
    peak = {b: pil[b]["resisted"]["peak_propulsion_N"]["mean"] for b in LEVELS}
    for b in LEVELS[1:]:
        assert peak[b] > peak[0], f"{b} % BL: R peak {peak[b]:.1f} N not above 0 % BL {peak[0]:.1f} N"
    assert peak[60] > peak[30] > peak[0]


@pytest.mark.parametrize("walker", list(WALKERS))
def test_unresisted_peaks_stay_near_their_0bl_value(walker, reports):
    pil = reports[walker][0]
    ref = pil[0]["unresisted"]["peak_propulsion_N"]["mean"]
    for b in LEVELS[1:]:
        v = pil[b]["unresisted"]["peak_propulsion_N"]["mean"]
        assert abs(v / ref - 1.0) <= UR_PEAK_TOL, f"{b} % BL: UR peak {v:.1f} N vs {ref:.1f} N at 0 % BL"


@pytest.mark.parametrize("walker", list(WALKERS))
def test_resisted_above_unresisted_is_significant(walker, reports):
    pil = reports[walker][0]
    for b in (30, 40, 50, 60):
        p = pil[b]["peak_resisted_gt_unresisted"]["p"]
        assert p < P_MAX, f"{b} % BL: peak R > UR p = {p}"
    for b in (40, 50, 60):
        p = pil[b]["impulse_resisted_gt_unresisted"]["p"]
        assert p < P_MAX, f"{b} % BL: impulse R > UR p = {p}"


@pytest.mark.parametrize("walker", list(WALKERS))
def test_asymmetry_rises_with_resistance(walker, reports):
    pil = reports[walker][0]
    th = {b: pil[b]["asymmetry_theta"] for b in LEVELS}
    assert th[60] > th[30] > th[0], th


def test_figures_written(reports):
    names = set(os.listdir(reports["shipped"][1]))
    for stem in ("fig3.11-peak-propulsion", "fig3.12-propulsion-impulse", "fig3.13-asymmetry"):
        assert {f"{stem}.svg", f"{stem}.png"} <= names, sorted(names)
