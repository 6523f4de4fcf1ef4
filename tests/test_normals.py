"""The drift study's normal draws (wheelsim.odometry.normals) against references computed
here: the double-precision Box-Muller transform of the same uniforms (math module), the
normal CDF by math.erf, and the moments of N(0, 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelsim.errors import WheelsimError
from wheelsim.odometry.normals import Normals

DRAWS = 400_001  # odd: the last pair's sine is dropped


def draws(seed: int, n: int = DRAWS) -> np.ndarray:
    out = np.empty(n)
    return Normals(n).fill(np.random.default_rng(seed), out)


def test_each_draw_is_the_double_precision_box_muller_of_the_streams_uniforms() -> None:
    """Pairs in stream order, z_2j = r cos(2 pi u_2j+1), z_2j+1 = r sin(...), r = sqrt(-2 ln(1 - u_2j)),
    to the single-precision angle's error: within 3e-7 of the radius."""
    z = draws(11, 2001)
    u = np.random.default_rng(11).random(2002)
    for j in range(1001):
        r = math.sqrt(-2.0 * math.log(1.0 - u[2 * j]))
        angle = 2.0 * math.pi * u[2 * j + 1]
        assert abs(z[2 * j] - r * math.cos(angle)) <= 3e-7 * r
        if 2 * j + 1 < len(z):
            assert abs(z[2 * j + 1] - r * math.sin(angle)) <= 3e-7 * r


def test_moments_are_those_of_a_standard_normal() -> None:
    """Mean 0, variance 1, skewness 0, kurtosis 3, each within 5 standard errors of its estimate;
    and the two draws of a pair uncorrelated, in value and in square."""
    z = draws(3)
    n = len(z)
    assert abs(z.mean()) < 5 / math.sqrt(n)
    assert abs(z.var() - 1.0) < 5 * math.sqrt(2 / n)
    assert abs((z ** 3).mean()) < 5 * math.sqrt(15 / n)
    assert abs((z ** 4).mean() - 3.0) < 5 * math.sqrt(96 / n)
    first, second = z[0:-1:2], z[1::2]
    pairs = len(second)
    assert abs(np.corrcoef(first, second)[0, 1]) < 5 / math.sqrt(pairs)
    assert abs(np.corrcoef(first ** 2, second ** 2)[0, 1]) < 5 / math.sqrt(pairs)


def test_distribution_is_the_normal_cdf() -> None:
    """Kolmogorov-Smirnov distance to Phi (math.erf) below its 0.1 % critical value, 1.95 / sqrt(n),
    for the even draws, the odd ones and all; and the tails at 3 sigma within 5 standard errors."""
    z = draws(7)
    phi = np.vectorize(lambda x: 0.5 * (1.0 + math.erf(x / math.sqrt(2.0))))
    for part in (z[0::2], z[1::2], z):
        s = np.sort(part)
        n = len(s)
        cdf = phi(s)
        ks = max(np.max(np.arange(1, n + 1) / n - cdf), np.max(cdf - np.arange(n) / n))
        assert ks < 1.95 / math.sqrt(n)
    tail = 2 * (1 - phi(3.0))
    assert abs(np.mean(np.abs(z) > 3) - tail) < 5 * math.sqrt(tail / len(z))


def test_a_shorter_call_gives_the_start_of_a_longer_one() -> None:
    """Draw j depends only on uniforms 2 floor(j/2) and 2 floor(j/2) + 1 (so a study of fewer runs
    is the start of one of more), and shapes fill in memory order."""
    whole = draws(5, 1000)
    for n in (1, 2, 7, 999):
        assert np.array_equal(draws(5, n), whole[:n])
    grid = Normals(1000).fill(np.random.default_rng(5), np.empty((10, 4, 25)))
    assert np.array_equal(grid.reshape(-1), whole)


def test_the_generator_advances_by_whole_pairs() -> None:
    rng, normals = np.random.default_rng(9), Normals(10)
    normals.fill(rng, np.empty(3))
    assert rng.random() == np.random.default_rng(9).random(5)[4]


@pytest.mark.parametrize("out", [np.empty(11), np.empty(4, np.float32), np.empty((4, 2))[:, 0]])
def test_an_array_it_cannot_fill_is_refused(out: np.ndarray) -> None:
    with pytest.raises(WheelsimError, match="C-contiguous float64"):
        Normals(10).fill(np.random.default_rng(0), out)
