"""Dispersions and samplers: sample statistics against the distributions' own moments
(computed here from their formulas), truncation bounds, the stratification that Sobol'
and Latin-hypercube points must have, and how a draw becomes a key's value."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import ScenarioError, load_scenario
from jettison.study import cases as casemod
from jettison.study.dispersions import Dispersion, draw, read_dispersions, unit_samples

ROOT = Path(__file__).parents[1]
STANDARD = ROOT / "config" / "standard.toml"
N = 4096


def sample(dispersion: Dispersion, n: int = N, sampler: str = "random", seed: int = 7) -> np.ndarray:
    rows, _ = draw([dispersion], n, sampler, seed)
    return np.array([r[dispersion.key] for r in rows])


def phi(x: float) -> float:
    return math.exp(-x * x / 2) / math.sqrt(2 * math.pi)


def big_phi(x: float) -> float:
    return 0.5 * (1 + math.erf(x / math.sqrt(2)))


@pytest.mark.parametrize("sampler", ["random", "sobol", "lhs"])
def test_normal_mean_and_sigma_within_sampling_error(sampler):
    x = sample(Dispersion("k", "normal", {"mean": 3.0, "sigma": 0.5}), sampler=sampler)
    # Standard errors: sigma / sqrt(N) for the mean, sigma / sqrt(2N) for the deviation.
    assert abs(x.mean() - 3.0) < 4 * 0.5 / math.sqrt(N)
    assert abs(x.std(ddof=1) - 0.5) < 4 * 0.5 / math.sqrt(2 * N)


def test_truncated_normal_stays_inside_and_has_the_truncated_variance():
    a = 2.0
    x = sample(Dispersion("k", "normal", {"mean": -1.0, "sigma": 0.1, "truncate": a}))
    assert x.min() >= -1.0 - a * 0.1 and x.max() <= -1.0 + a * 0.1
    # Var of a normal truncated at +-a sigma: sigma^2 (1 - 2 a phi(a) / (2 Phi(a) - 1)).
    var = 0.1**2 * (1 - 2 * a * phi(a) / (2 * big_phi(a) - 1))
    assert abs(x.mean() + 1.0) < 4 * math.sqrt(var / N)
    assert abs(x.var(ddof=1) - var) < 4 * var * math.sqrt(2 / N)  # kurtosis < 3 here: conservative


def test_uniform_moments_and_bounds():
    x = sample(Dispersion("k", "uniform", {"low": -0.2, "high": 0.6}))
    assert x.min() >= -0.2 and x.max() < 0.6
    assert abs(x.mean() - 0.2) < 4 * 0.8 / math.sqrt(12 * N)
    assert abs(x.var(ddof=1) - 0.8**2 / 12) < 4 * 0.8**2 / 12 * math.sqrt(0.8 / N)


def test_a_set_of_values_is_drawn_with_its_weights():
    x = sample(Dispersion("k", "values", {"values": ["a", "b", "c"], "weights": [1.0, 2.0, 1.0]}))
    for value, p in (("a", 0.25), ("b", 0.5), ("c", 0.25)):
        assert abs(np.mean(x == value) - p) < 4 * math.sqrt(p * (1 - p) / N)


@pytest.mark.parametrize("sampler", ["sobol", "lhs"])
def test_each_input_has_one_point_in_each_of_n_equal_strata(sampler):
    """Sobol' points (N a power of 2) and a Latin hypercube put exactly one of N points in
    each of N equal intervals of every input; plain random points do not."""
    n, d = 64, 5
    u, note = unit_samples(n, d, sampler, seed=3)
    assert note == ""
    for j in range(d):
        assert np.array_equal(np.sort(np.floor(u[:, j] * n)), np.arange(n))
    random, _ = unit_samples(n, d, "random", seed=3)
    assert any(len(set(np.floor(random[:, j] * n))) < n for j in range(d))


def test_sobol_pairs_of_inputs_are_balanced_too():
    """The first two Sobol' dimensions form a (0, m, 2)-net: every 8 x 8 square of 64 points
    holds exactly one."""
    u, _ = unit_samples(64, 2, "sobol", seed=11)
    cells = np.floor(u * 8).astype(int)
    counts = np.zeros((8, 8), int)
    np.add.at(counts, (cells[:, 0], cells[:, 1]), 1)
    assert (counts == 1).all()


def test_sobol_warns_when_n_is_not_a_power_of_two():
    _, note = unit_samples(100, 2, "sobol", seed=0)
    assert "power of 2" in note


def test_the_seed_reproduces_the_draws():
    d = [Dispersion("a", "normal", {"mean": 0.0, "sigma": 1.0}),
         Dispersion("b", "uniform", {"low": 0, "high": 1})]
    for sampler in ("sobol", "lhs", "random"):
        assert draw(d, 16, sampler, 5)[0] == draw(d, 16, sampler, 5)[0]
        assert draw(d, 16, sampler, 5)[0] != draw(d, 16, sampler, 6)[0]


def write(tmp_path, text: str) -> Path:
    path = tmp_path / "d.toml"
    path.write_text(text)
    return path


def test_file_splits_independent_tables_and_applies_relative_and_offset(tmp_path):
    base = load_scenario(STANDARD)
    path = write(tmp_path, """
["bodies.booster_*.inertia_body"]
distribution = "normal"
sigma = 0.02
apply = "relative"
independent = true

["bodies.booster_*.cm_world[0]"]
distribution = "uniform"
low = -0.01
high = 0.01
apply = "offset"
""")
    dispersions = read_dispersions(path, base)
    assert [d.key for d in dispersions] == [
        "bodies.booster_left.inertia_body", "bodies.booster_right.inertia_body",
        "bodies.booster_*.cm_world[0]"]
    samples, _ = draw(dispersions, 4, "sobol", 1)
    cases = casemod.montecarlo_cases(dispersions, samples, base, str(path))
    for case, s in zip(cases, samples, strict=True):
        for body in ("booster_left", "booster_right"):
            got, was = case.overrides["bodies"][body], base["bodies"][body]
            factor = 1 + s[f"bodies.{body}.inertia_body"]
            expected = np.multiply(was["inertia_body"], factor)
            np.testing.assert_allclose(got["inertia_body"], expected, rtol=1e-15)
            # One draw moves both CMs (not independent), each from its own base value.
            assert got["cm_world"] == [12.5 + s["bodies.booster_*.cm_world[0]"], *was["cm_world"][1:]]


@pytest.mark.parametrize("text, message", [
    ('["bodies.booster_*.mass"]\ndistribution = "normal"\nsigma = -1\napply = "relative"\n',
     r"\.sigma = -1: must be > 0"),
    ('["bodies.booster_*.mass"]\ndistribution = "gauss"\n', r"\.distribution = 'gauss': must be one of"),
    ('["bodies.booster_*.mass"]\ndistribution = "uniform"\nlow = 1\nhigh = 2\nsigm = 3\n',
     r"\.sigm = 3: unknown"),
    ('["bodies.booster_*.mass"]\ndistribution = "uniform"\nlow = 2\nhigh = 1\n',
     r"\.high = 1.0: must be > low"),
    ('["bodies.booster_*.mas"]\ndistribution = "uniform"\nlow = 1\nhigh = 2\n', r"matches no key"),
    ('["bodies.booster_*.mass"]\ndistribution = "normal"\nsigma = 1\n', r"\.mean = None: is needed"),
])
def test_bad_dispersions_name_the_file_key_and_value(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError, match=message) as err:
        read_dispersions(path, load_scenario(STANDARD))
    assert str(err.value).startswith(str(path))


def test_shipped_example_reads_and_every_case_loads(tmp_path):
    base_path = ROOT / "config" / "standard-aerotable.toml"
    base = load_scenario(base_path)
    example = ROOT / "config" / "studies" / "dispersions-example.toml"
    dispersions = read_dispersions(example, base)
    samples, _ = draw(dispersions, 8, "sobol", 0)
    cases = casemod.montecarlo_cases(dispersions, samples, base, str(example))
    paths = casemod.write_cases(cases, tmp_path, base_path, "ex", no_aero=False)
    for path, case in zip(paths, cases, strict=True):
        loaded = load_scenario(path)
        s = case.inputs
        assert loaded["springs"]["S3"]["force_max"] == pytest.approx(1800 * (1 + s["springs.S3.force_max"]))
        assert loaded["joints"]["J4"]["release"]["angle_deg"] == \
            pytest.approx(1 + s["joints.J4.release.angle_deg"])
        assert abs(s["joints.J4.release.angle_deg"]) <= 0.2
        assert loaded["bodies"]["booster_left"]["mass"] == \
            pytest.approx(2000 * (1 + s["bodies.booster_left.mass"]))
