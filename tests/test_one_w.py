"""One W: one builder and one rank tolerance shared by info, inverse, run and the batch."""

from __future__ import annotations

import numpy as np
import pytest

import wheelsim
from wheelsim import Kinematics, RobotBatch, analyze, simulate
from wheelsim.kinematics.jacobian import least_squares_map


def _o_layout(gap: float) -> wheelsim.Robot:
    l, d = 0.2 + gap, 0.2
    return wheelsim.parse_robot(f"""\
name: o
wheels:
  - {{name: fl, a: 0.05, dx: {l!r},  dy: {d!r},  phi: 45}}
  - {{name: rl, a: 0.05, dx: {-l!r}, dy: {d!r},  phi: -45}}
  - {{name: rr, a: 0.05, dx: {-l!r}, dy: {-d!r}, phi: 45}}
  - {{name: fr, a: 0.05, dx: {l!r},  dy: {-d!r}, phi: -45}}
""")


def test_a_direction_info_calls_lost_is_never_produced() -> None:
    robot = _o_layout(1e-12)
    kin = Kinematics.of(robot)
    an = analyze(kin)
    assert an.rank == 2 and np.allclose(np.abs(an.lost), [[0, 0, 1]])
    assert np.abs(kin.W).max() < 1.0          # not 7.5e10: the lost yaw row is zero
    traj = simulate(robot, omega=(1, 1, 1, 1.001), duration=1.0)
    assert np.all(traj.twist[:, 2] == 0.0)    # no yaw from the 1e-12 sliver
    batch = Kinematics.of(RobotBatch.of(robot, 2))
    np.testing.assert_array_equal(batch.W[1], kin.W)


def test_a_real_yaw_column_is_kept() -> None:
    # l - d = 1e-3: well conditioned enough that yaw is a real (weak) direction
    kin = Kinematics.of(_o_layout(1e-3))
    assert analyze(kin).rank == 3
    # seed eq. 3.6: r = a / (4 (l - d)) (w1 + w2 - w3 - w4) for these roller signs
    zeta, _, _ = kin.forward(np.array([1.0, 1.0, -1.0, -1.0]))
    assert zeta[2] == pytest.approx(0.05 / (4 * 1e-3) * 4, rel=1e-9)


def test_seed_w_is_exact() -> None:
    # the seed's eq. 3.6 with a = 0.3, l = 0.3, d = 0.2: W = (a/4) [[1,1,1,1],[1,-1,1,-1],[1,1,-1,-1]/(l-d)]
    kin = Kinematics.of(wheelsim.load_robot("robots/mecanum.yaml"))
    assert kin.W[0].tolist() == [0.075] * 4 and kin.W[1].tolist() == [0.075, -0.075, 0.075, -0.075]
    np.testing.assert_allclose(kin.W[2], [0.75, 0.75, -0.75, -0.75], rtol=4e-16)


@pytest.mark.parametrize("cond", [10.0, 300.0, 1e5])
def test_general_layouts_get_svd_accuracy(cond: float) -> None:
    # A = U diag(s) V^T with exactly known factors: pinv(A) = V diag(1/s) U^T. The normal
    # equations square the condition number; the SVD route's error stays ~cond * eps.
    rng = np.random.default_rng(7)
    U, _ = np.linalg.qr(rng.standard_normal((6, 3)))
    V, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    s = np.array([1.0, np.sqrt(cond), cond]) / cond
    A = U @ np.diag(s) @ V.T
    exact = V @ np.diag(1 / s) @ U.T
    W = least_squares_map(A)
    err = np.abs(W - exact).max() / np.abs(exact).max()
    assert err < 50 * cond * np.finfo(float).eps, err
    normal = np.linalg.solve(A.T @ A, A.T)
    if cond >= 1e5:  # where it matters, the old normal-equations route was measurably worse
        assert np.abs(normal - exact).max() / np.abs(exact).max() > 10 * err
