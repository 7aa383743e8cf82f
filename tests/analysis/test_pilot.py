"""Pilot metrics (§3.4.2): propulsion per stance, eq. 3.4.1, the Fisher–Pitman permutation test."""
import itertools
import math

import numpy as np
import pytest

import synth
from gpt_analysis import pilot
from gpt_analysis.recording import read_trial


def test_theta_of_eq_3_4_1_by_hand():
    assert pilot.asymmetry(30.0, 20.0) == pytest.approx(0.2)
    assert pilot.asymmetry(20.0, 20.0) == 0.0
    assert pilot.asymmetry(10.0, 30.0) == pytest.approx(-0.5)
    # Propagated sd: ∂θ/∂a = 2b/(a+b)² = 0.016, ∂θ/∂b = −2a/(a+b)² = −0.024.
    assert pilot.asymmetry_sd(30.0, 1.0, 20.0, 2.0) == pytest.approx(math.hypot(0.016 * 1.0, 0.024 * 2.0))


def _enumerate_p(x, y):
    """One-tailed exact permutation p-value by enumerating every split (mean difference)."""
    allv = np.concatenate([x, y])
    obs = np.mean(x) - np.mean(y)
    cnt = tot = 0
    for idx in itertools.combinations(range(len(allv)), len(x)):
        m = np.zeros(len(allv), bool)
        m[list(idx)] = True
        d = allv[m].mean() - allv[~m].mean()
        cnt += d >= obs - 1e-12
        tot += 1
    return cnt / tot, tot


@pytest.mark.parametrize("x,y", [([3.0, 5.0, 7.0], [1.0, 2.0, 4.0, 2.5]),
                                 ([1.1, 0.9, 1.4, 1.3, 1.2], [1.0, 0.8, 1.05, 0.95, 1.15]),
                                 ([1.0, 2.0], [3.0, 4.0, 5.0])])
def test_permutation_test_matches_exact_enumeration(x, y):
    p_ref, splits = _enumerate_p(np.array(x), np.array(y))
    res = pilot.permutation_greater(x, y, n_resamples=9999)
    assert res["method"] == "exact" and res["permutations"] == splits
    assert res["p"] == pytest.approx(p_ref, abs=1e-12)


def test_permutation_test_is_monte_carlo_beyond_the_limit():
    rng = np.random.default_rng(1)
    x, y = rng.normal(1.0, 1.0, 20), rng.normal(0.0, 1.0, 20)
    a = pilot.permutation_greater(x, y, n_resamples=2000, seed=7)
    b = pilot.permutation_greater(x, y, n_resamples=2000, seed=7)
    assert a["method"] == "monte_carlo" and a["n_resamples"] == 2000 and a["seed"] == 7
    assert a["p"] == b["p"]          # the stated seed reproduces the p-value
    assert 0 < a["p"] < 0.05


def test_peaks_and_impulses_of_half_sine_stances(tmp_path):
    # Stance 0.6 s: the propulsion lobe is a half sine of 0.3 s, impulse = P · 0.3 · 2/π.
    cols, r, ur, _ = synth.make([50.0, 50.0, 50.0], grf=synth.half_sine_grf(40.0, 120.0, 100.0))
    tr = read_trial(synth.write(str(tmp_path), 1, cols, mass_kg=70.0))
    src, steps, apart = pilot.trial_steps(tr)
    assert src == "truth" and apart == 0
    rs = [s for s in steps if s.leg == "resisted"]
    us = [s for s in steps if s.leg == "unresisted"]
    assert len(rs) == 4 and len(us) == 4          # every stance starts and ends inside the trial
    for s in rs:
        assert s.peak_N == pytest.approx(120.0, rel=1e-4)
        assert s.impulse_Ns == pytest.approx(120.0 * 0.3 * 2 / math.pi, rel=1e-3)
    for s in us:
        assert s.impulse_Ns == pytest.approx(100.0 * 0.3 * 2 / math.pi, rel=1e-3)
    c = pilot.condition_pilot([tr], 70.0, 999, 1)
    assert c["body_weight_N"] == pytest.approx(70.0 * 9.80665)
    assert c["asymmetry_theta"] == pytest.approx((120 - 100) / (120 + 100), rel=1e-3)
    assert c["resisted"]["peak_propulsion_bw"]["mean"] == pytest.approx(120.0 / (70 * 9.80665), rel=1e-4)
    # 4 vs 4 identical values each side: exact test, R > UR in every split but the observed one.
    t = c["impulse_resisted_gt_unresisted"]
    assert t["method"] == "exact" and t["p"] == pytest.approx(1 / math.comb(8, 4))


def test_force_plate_file_is_used_when_present(tmp_path):
    cols, r, ur, _ = synth.make([50.0], sim=False)
    p = synth.write(str(tmp_path), 1, cols, backend="daq")
    t = cols["t_s"]
    g_r, g_ur = synth.half_sine_grf(40.0, 80.0, 60.0)(t, r, ur)
    with open(p[:-4] + "-plate.csv", "w") as f:
        f.write("t_s,grf_r_N,grf_ur_N\n")
        for a, b, c in zip(t, g_r, g_ur):
            f.write(f"{a:.6f},{b:.6f},{c:.6f}\n")
    src, steps, _ = pilot.trial_steps(read_trial(p))
    assert src == "force_plate"
    rs = [s for s in steps if s.leg == "resisted"]
    assert len(rs) == len(r) and all(s.peak_N == pytest.approx(80.0, rel=1e-3) for s in rs)


def test_force_plate_missing_column_is_named(tmp_path):
    cols, *_ = synth.make([50.0], sim=False)
    p = synth.write(str(tmp_path), 1, cols, backend="daq")
    with open(p[:-4] + "-plate.csv", "w") as f:
        f.write("t_s,grf_r_N\n0,0\n")
    with pytest.raises(ValueError, match="plate.csv: missing column.*grf_ur_N"):
        pilot.trial_steps(read_trial(p))
