"""Sampling plans: shapes, bounds, reproducibility, closed-form designs, maximin quality."""

import itertools

import numpy as np
import pytest
from scipy.stats import qmc

from surromiss.errors import ConfigError
from surromiss import sampling
from surromiss.sampling import sample, unit_sample

BOUNDS = np.array([[-5.0, 10.0], [0.0, 15.0], [1e3, 2e3]])


@pytest.mark.parametrize("plan", ["lhs", "sobol", "halton", "random"])
def test_random_plans_shape_bounds_and_reproducible(plan):
    x = sample(plan, BOUNDS, 32, seed=3)
    assert x.shape == (32, 3)
    assert np.all(x >= BOUNDS[:, 0]) and np.all(x <= BOUNDS[:, 1])
    np.testing.assert_array_equal(x, sample(plan, BOUNDS, 32, seed=3))
    assert not np.allclose(x, sample(plan, BOUNDS, 32, seed=4))


def test_lhs_is_latin_and_beats_plain_lhs_maximin():
    x = unit_sample("lhs", 4, 40, seed=0)
    assert sampling.is_latin_hypercube(x)
    plain = [sampling.min_distance(qmc.LatinHypercube(4, seed=k).random(40)) for k in range(20)]
    # the optimised design is better than every one of 20 plain Latin hypercubes
    assert sampling.min_distance(x) > max(plain)
    assert sampling.phi_p(x) < min(sampling.phi_p(qmc.LatinHypercube(4, seed=k).random(40))
                                   for k in range(20))


def test_sobol_and_halton_have_lower_discrepancy_than_random():
    rnd = sampling.discrepancy(unit_sample("random", 3, 128, seed=0))
    for plan in ("sobol", "halton"):
        assert sampling.discrepancy(unit_sample(plan, 3, 128, seed=0)) < 0.5 * rnd


def test_sobol_matches_scipy_scrambled_sequence():
    ref = qmc.Sobol(3, scramble=True, seed=7).random(16)
    np.testing.assert_allclose(unit_sample("sobol", 3, 16, seed=7), ref)


def test_one_candidate_without_swaps_is_scipys_latin_hypercube_of_the_seed():
    for d, n, seed in [(10, 22, 1000), (6, 100, 3027), (2, 200, 5)]:
        np.testing.assert_array_equal(unit_sample("lhs", d, n, seed=seed, n_candidates=1, n_iter=0),
                                      qmc.LatinHypercube(d, seed=seed).random(n))


def test_factorial_grid():
    x = sample("factorial", [[0, 1], [10, 20]], 9)
    expected = np.array(list(itertools.product([0, 0.5, 1], [10, 15, 20])))
    np.testing.assert_allclose(x, expected)
    x = unit_sample("factorial", 2, None, levels=[2, 4])
    assert x.shape == (8, 2)
    np.testing.assert_allclose(np.unique(x[:, 1]), [0, 1 / 3, 2 / 3, 1])
    with pytest.raises(ConfigError, match="n = k\\*\\*2"):
        unit_sample("factorial", 2, 10)


def test_ccd_face_centred_closed_form():
    x = unit_sample("ccd", 3, None) * 2 - 1
    assert x.shape == (8 + 6 + 1, 3)
    corners = {tuple(r) for r in itertools.product((-1.0, 1.0), repeat=3)}
    axial = {tuple(s * e) for e in np.eye(3) for s in (1.0, -1.0)}
    got = {tuple(r) for r in x}
    assert got == corners | axial | {(0.0, 0.0, 0.0)}


def test_ccd_inscribed_is_rotatable_and_inside():
    x = unit_sample("ccd", 2, 12, ccd_type="inscribed") * 2 - 1
    assert x.shape == (12, 2)
    radii = np.linalg.norm(x, axis=1)
    # rotatable: cube corners at radius sqrt(d)/alpha = 1 with alpha = (2**d)**0.25, axial at 1
    np.testing.assert_allclose(radii[:8], 1.0)
    np.testing.assert_allclose(radii[8:], 0.0)
    assert np.all(np.abs(x) <= 1.0 + 1e-12)


def test_box_behnken_closed_form():
    x = unit_sample("box-behnken", 3, 15) * 2 - 1
    assert x.shape == (15, 3)
    core = x[:12]
    assert np.all(np.sum(core == 0, axis=1) == 1)  # one parameter at its centre
    assert np.all(np.sum(np.abs(core) == 1, axis=1) == 2)
    np.testing.assert_allclose(x[12:], 0)
    assert len({tuple(r) for r in core}) == 12
    with pytest.raises(ConfigError, match="at least 3"):
        unit_sample("box-behnken", 2, None)


def test_expand_cases_point_major():
    pairs = sampling.expand_cases(np.zeros((2, 3)), 3)
    assert pairs == [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]


@pytest.mark.parametrize("kwargs, match", [
    (dict(plan="lhs", bounds=[[1, 0]], n=5), "lower bound must be below"),
    (dict(plan="lhs", bounds=[[0, 1]], n=0), "'n' parameter of the 'lhs' plan must be an int >= 1, got 0"),
    (dict(plan="nope", bounds=[[0, 1]], n=5), "Unknown sampling plan 'nope'"),
    (dict(plan="sobol", bounds=[[0, 1]], n=4, levels=2), "Unknown option"),
    (dict(plan="ccd", bounds=[[0, 1]] * 2, n=5), "n must be >= 9"),
    (dict(plan="lhs", bounds=[[0, 1]], n=5, seed=-1), "'seed' parameter must be an int >= 0"),
    (dict(plan="sobol", bounds=[[0, 1]], n=4), "'seed' parameter of the 'sobol' plan must be an int >= 0 "
                                                "\\(plans are reproducible\\), got None"),
    (dict(plan="lhs", bounds=[[0, np.inf]], n=5), "finite"),
])
def test_bad_input_raises_config_error(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        sample(**kwargs)
