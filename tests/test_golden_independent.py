"""The numbers in tests/golden/, checked against computations that do not use wheelsim.

tests/test_golden.py proves the CLI still prints what the golden files hold; this file proves
that what they hold is right. Everything here is built from the robot files' own numbers
with the model written out again (seed eq. 2.7 and the wheel types of docs/design.md):

- ``matrix/*.json``: M row by row from the wheel formulas; W as the least-squares solution
  of the rolling and sliding rows (numpy's lstsq), or the ros2_controllers track-factor
  formula for a robot with a measured ``skid:`` model.
- ``info/*.json``: rank and singular values of that M (numpy's SVD), the condition number.
- ``run/*.csv``: the time grid; each row's twist from its wheel speeds (and steering angles)
  by the same least squares; slip and side slip as residuals; each pose from the previous one
  by an independent step (the SE(2) arc, the seed's Euler loop, or classic RK4 on linearly
  interpolated twists); the input each run was given (its --omega, --twist, --initial, its
  schedule's segments or table rows); castor swivel angles by a fine RK4 of their ODE.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from tests.golden_cases import GOLDEN, ROBOT_FILES, RUNS

ROOT = Path(__file__).resolve().parent.parent
TOL = 1e-9


# --------------------------------------------------------------------------------------
# the model, written out again from the robot files


@dataclass
class Wheel:
    name: str
    kind: str           # roller, fixed, steered, castor
    driven: bool
    a: float
    theta: float        # rad
    dx: float
    dy: float
    phi: float          # rad
    d: float            # castor offset, m


@dataclass
class RobotDoc:
    name: str
    wheels: list[Wheel]
    track_factor: float | None

    @property
    def driven(self) -> list[Wheel]:
        return [w for w in self.wheels if w.driven and w.kind != "castor"]

    @property
    def steered(self) -> list[Wheel]:
        return [w for w in self.wheels if w.kind == "steered"]

    @property
    def sliding(self) -> list[Wheel]:
        return [w for w in self.wheels if w.kind in ("fixed", "steered")]


def read_robot(stem: str) -> RobotDoc:
    doc = yaml.safe_load((ROOT / "robots" / f"{stem}.yaml").read_text())
    unit = math.radians if doc.get("angle_unit", "deg") == "deg" else float
    wheels = [Wheel(w["name"], w.get("type", "roller"), w.get("driven", True) and w.get("type") != "castor",
                    float(w["a"]), unit(w.get("theta", 0.0)), float(w["dx"]), float(w["dy"]), unit(w.get("phi", 0.0)),
                    float(w.get("d", 0.0))) for w in doc["wheels"]]
    skid = doc.get("skid") or {}
    assert set(skid) <= {"track_factor"}, f"{stem}: a skid model this file does not derive"
    return RobotDoc(doc["name"], wheels, skid.get("track_factor"))


def contact_rows(w: Wheel, theta: float) -> np.ndarray:
    """(xdot_c, ydot_c) of the wheel's contact frame per unit twist: R(theta)^T [[1, 0, -dy], [0, 1, dx]], (2, 3)."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, s], [-s, c]]) @ np.array([[1.0, 0.0, -w.dy], [0.0, 1.0, w.dx]])


def rolling_row(w: Wheel, theta: float) -> np.ndarray:
    xc, yc = contact_rows(w, theta)
    return (xc + math.tan(w.phi) * yc) / w.a if w.kind == "roller" else xc / w.a


def sliding_row(w: Wheel, theta: float) -> np.ndarray:
    return contact_rows(w, theta)[1] / w.a


def system(robot: RobotDoc, steer: dict[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(M (n, 3) of the driven wheels, S (k, 3) of the wheels that cannot slide) at the given steering (rad)."""
    steer = steer or {}
    angle = {w.name: steer.get(w.name, w.theta) for w in robot.wheels}
    M = np.array([rolling_row(w, angle[w.name]) for w in robot.driven]).reshape(-1, 3)
    if robot.track_factor is not None:  # a measured track: the wheels act k times further out in yaw
        M[:, 2] *= robot.track_factor
    S = np.array([sliding_row(w, angle[w.name]) for w in robot.sliding]).reshape(-1, 3)
    return M, S


def w_matrix(robot: RobotDoc, steer: dict[str, float] | None = None) -> np.ndarray:
    """zeta = W omega, (3, n): least squares over rolling rows = omega and sliding rows = 0."""
    M, S = system(robot, steer)
    n = len(M)
    if robot.track_factor is not None:
        # ros2_controllers diff_drive: u = (v_L + v_R) / 2, r = (v_R - v_L) / (k * separation),
        # v_L and v_R the mean rim speeds of each side's wheels.
        left = np.array([w.dy > 0 for w in robot.driven])
        a = np.array([w.a for w in robot.driven])
        separation = np.mean([w.dy for w in robot.driven if w.dy > 0]) - np.mean([w.dy for w in robot.driven if w.dy < 0])
        mean_left, mean_right = a * left / left.sum(), a * ~left / (~left).sum()
        return np.array([(mean_left + mean_right) / 2, np.zeros(n),
                         (mean_right - mean_left) / (robot.track_factor * separation)])
    A = np.vstack([M, S])
    return np.linalg.pinv(A)[:, :n]


def twist_of(robot: RobotDoc, omega: np.ndarray, steer: dict[str, float] | None = None) -> np.ndarray:
    return w_matrix(robot, steer) @ omega


# --------------------------------------------------------------------------------------
# matrix and info


def _close(actual: Any, expected: Any, tol: float = TOL) -> None:
    np.testing.assert_allclose(np.asarray(actual, float), np.asarray(expected, float), rtol=tol, atol=tol)


@pytest.mark.parametrize("stem", ROBOT_FILES)
def test_golden_matrix_is_the_model(stem: str) -> None:
    robot = read_robot(stem)
    golden = json.loads((GOLDEN / "matrix" / f"{stem}.json").read_text())
    M, _ = system(robot)
    assert golden["wheels"] == [w.name for w in robot.driven]
    _close(golden["M"], M)
    _close(golden["W"], w_matrix(robot))


@pytest.mark.parametrize("stem", ROBOT_FILES)
def test_golden_matrix_text_holds_the_same_numbers(stem: str) -> None:
    """The text form prints W, M and S (where wheels cannot slide) rounded: the model's numbers to its digits."""
    robot = read_robot(stem)
    M, S = system(robot)
    text = (GOLDEN / "matrix" / f"{stem}.txt").read_text()
    numbers = []
    for line in text.splitlines():
        for cell in line.split():
            try:
                numbers.append(float(cell))
            except ValueError:
                pass
    expected = np.concatenate([w_matrix(robot).ravel(), M.ravel(), S.ravel()])
    got = np.array(numbers[-expected.size:])
    digits = 1e-5 * max(1.0, float(np.abs(expected).max()))  # printed to 6 significant digits
    np.testing.assert_allclose(got, expected, rtol=1e-5, atol=digits)


@pytest.mark.parametrize("stem", ROBOT_FILES)
def test_golden_info_rank_and_singular_values(stem: str) -> None:
    robot = read_robot(stem)
    golden = json.loads((GOLDEN / "info" / f"{stem}.json").read_text())
    M, _ = system(robot)
    sv = np.linalg.svd(M, compute_uv=False) if M.size else np.zeros(0)
    sv = np.concatenate([sv, np.zeros(3 - len(sv))])[:3]
    rank = int(np.sum(sv > 1e-10 * max(1.0, sv[0])))
    assert golden["rank"] == rank
    assert golden["holonomic"] == (rank == 3)
    assert golden["driven_wheels"] == [w.name for w in robot.driven]
    _close(golden["singular_values"], sv)
    if rank == 3:
        assert golden["condition"] == pytest.approx(sv[0] / sv[2], rel=TOL)
    else:
        assert golden["condition"] is None


# --------------------------------------------------------------------------------------
# runs


def se2_step(pose: np.ndarray, twist: np.ndarray, dt: float) -> np.ndarray:
    """The exact step at a held body twist: the circular arc (or line)."""
    x, y, psi = pose
    u, v, r = twist
    if r == 0.0:
        return np.array([x + dt * (u * math.cos(psi) - v * math.sin(psi)), y + dt * (u * math.sin(psi) + v * math.cos(psi)), psi])
    p = psi + r * dt
    return np.array([x + (u * (math.sin(p) - math.sin(psi)) + v * (math.cos(p) - math.cos(psi))) / r,
                     y + (-u * (math.cos(p) - math.cos(psi)) + v * (math.sin(p) - math.sin(psi))) / r, p])


def euler_step(pose: np.ndarray, twist: np.ndarray, dt: float) -> np.ndarray:
    x, y, psi = pose
    u, v, r = twist
    return np.array([x + dt * (math.cos(psi) * u - math.sin(psi) * v), y + dt * (math.sin(psi) * u + math.cos(psi) * v),
                     psi + dt * r])


def rk4_step(pose: np.ndarray, start: np.ndarray, end: np.ndarray, dt: float) -> np.ndarray:
    """Classic RK4 of eta' = J(psi) zeta(t), zeta linear from ``start`` to ``end`` over the step."""
    def f(eta: np.ndarray, zeta: np.ndarray) -> np.ndarray:
        c, s = math.cos(eta[2]), math.sin(eta[2])
        return np.array([c * zeta[0] - s * zeta[1], s * zeta[0] + c * zeta[1], zeta[2]])
    mid = (start + end) / 2
    k1 = f(pose, start)
    k2 = f(pose + dt / 2 * k1, mid)
    k3 = f(pose + dt / 2 * k2, mid)
    k4 = f(pose + dt * k3, end)
    return pose + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def swivel_step(sigma: float, castor: Wheel, twist: np.ndarray, dt: float, sub: int = 200) -> float:
    """A castor's swivel over one held step: sigma' = (-vx sin sigma + vy cos sigma) / d - r, fine RK4."""
    u, v, r = twist
    vx, vy = u - r * castor.dy, v + r * castor.dx
    h = dt / sub
    for _ in range(sub):
        k1 = (-vx * math.sin(sigma) + vy * math.cos(sigma)) / castor.d - r
        s2 = sigma + h / 2 * k1
        k2 = (-vx * math.sin(s2) + vy * math.cos(s2)) / castor.d - r
        s3 = sigma + h / 2 * k2
        k3 = (-vx * math.sin(s3) + vy * math.cos(s3)) / castor.d - r
        s4 = sigma + h * k3
        k4 = (-vx * math.sin(s4) + vy * math.cos(s4)) / castor.d - r
        sigma += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return sigma


def _options(args: list[str]) -> dict[str, str]:
    return {args[i]: args[i + 1] for i in range(1, len(args) - 1) if args[i].startswith("--")}


def _floats(text: str) -> np.ndarray:
    return np.array([float(x) for x in text.split(",")])


def _table(name: str) -> tuple[list[str], np.ndarray]:
    with open(GOLDEN / "run" / f"{name}.csv", newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def _columns(header: list[str], data: np.ndarray, prefix: str, names: list[str]) -> np.ndarray:
    return np.stack([data[:, header.index(prefix + n)] for n in names], axis=1) if names else np.zeros((len(data), 0))


def _schedule_steps(path: str, dt: float) -> list[dict[str, Any]]:
    """Per step of a YAML schedule: its segment (duration, omega / twist, frame, steer), in order."""
    doc = yaml.safe_load((ROOT / path).read_text())
    segments = doc["segments"] if isinstance(doc, dict) else doc
    steps: list[dict[str, Any]] = []
    for segment in segments:
        steps += [segment] * round(segment["duration"] / dt)
    return steps


def _csv_schedule(path: str) -> tuple[list[str], np.ndarray, bool]:
    text = (ROOT / path).read_text()
    linear = "# interpolate: linear" in text
    rows = [line for line in text.splitlines() if line.strip() and not line.startswith("#")]
    header = rows[0].split(",")
    return header, np.array([[float(c) for c in r.split(",")] for r in rows[1:]]), linear


@pytest.mark.parametrize("name,arguments", RUNS, ids=[r[0] for r in RUNS])
def test_golden_run_is_the_model(name: str, arguments: str) -> None:
    args = arguments.split()
    robot = read_robot(Path(args[0]).stem)
    opts = _options(["run", *args])
    header, data = _table(name)
    dt = float(opts.get("--dt", "0.1"))
    driven = [w.name for w in robot.driven]
    steered = [w.name for w in robot.steered]
    castors = [w for w in robot.wheels if w.kind == "castor"]
    t, pose, twist = data[:, 0], data[:, 1:4], data[:, 4:7]
    omega = _columns(header, data, "omega_", driven)
    steer = _columns(header, data, "steer_", steered)
    n_steps = len(data) - 1

    # the time grid
    np.testing.assert_allclose(t, np.arange(n_steps + 1) * dt, rtol=1e-12, atol=1e-12)

    # the input each run was given
    initial = _floats(opts["--initial"]) if "--initial" in opts else np.zeros(3)
    _close(pose[0], [initial[0], initial[1], math.radians(initial[2])])
    linear = False
    if "--omega" in opts:
        assert n_steps == round(float(opts.get("--duration", "10")) / dt)
        _close(omega, np.broadcast_to(_floats(opts["--omega"]), omega.shape))
    if "--steer" in opts:
        _close(steer, np.broadcast_to(np.radians(_floats(opts["--steer"])), steer.shape))
    if "--twist" in opts:
        assert n_steps == round(float(opts.get("--duration", "10")) / dt)
        _close(twist, np.broadcast_to(_floats(opts["--twist"]), twist.shape))
    if "--schedule" in opts and opts["--schedule"].endswith(".yaml"):
        steps = _schedule_steps(opts["--schedule"], dt)
        assert len(steps) == n_steps
        world_start = pose[0]
        for k, segment in enumerate(steps):
            if k == 0 or segment is not steps[k - 1]:
                world_start, k0 = pose[k], k
            if "omega" in segment:
                _close(omega[k], segment["omega"])
            if "steer" in segment:
                _close(steer[k], np.radians(segment["steer"]))
            if "twist" in segment and segment.get("frame", "body") == "body":
                _close(twist[k], segment["twist"])
            if segment.get("frame") == "world":  # the path stays on the segment's straight ground line
                vx, vy, r = segment["twist"]
                _close(pose[k + 1], world_start + (k + 1 - k0) * dt * np.array([vx, vy, r]))
    if "--schedule" in opts and opts["--schedule"].endswith(".csv"):
        sched_header, rows, linear = _csv_schedule(opts["--schedule"])
        assert sched_header == ["t", *driven]
        assert t[-1] == pytest.approx(rows[-1, 0], rel=1e-12)
        for k, tk in enumerate(t):
            if linear:
                expected = [np.interp(tk, rows[:, 0], rows[:, 1 + j]) for j in range(len(driven))]
            else:
                expected = rows[np.searchsorted(rows[:, 0], tk, side="right") - 1, 1:]
            _close(omega[k], expected)

    # kinematics, row by row: the twist is the least-squares solution of the row's wheel speeds
    for k in range(n_steps + 1):
        angles = dict(zip(steered, steer[k])) if steered else None
        M, S = system(robot, angles)
        _close(twist[k], twist_of(robot, omega[k], angles))
        if any(h.startswith("slip_") for h in header):
            _close(_columns(header, data[k:k + 1], "slip_", driven)[0], omega[k] - M @ twist[k])
        if any(h.startswith("side_slip_") for h in header):
            _close(_columns(header, data[k:k + 1], "side_slip_", [w.name for w in robot.sliding])[0], S @ twist[k])
        for w, angle in zip(robot.steered, steer[k]):  # a steered wheel does not slide along its steering
            if not w.driven and np.linalg.norm(twist[k]) > 0:
                assert abs(sliding_row(w, angle) @ twist[k]) < 1e-9, (k, w.name)
    if not linear:  # held inputs: the last row repeats the last step's
        _close(data[-1, 4:], data[-2, 4:])

    # integration, step by step from the previous golden pose
    integrator = opts.get("--integrator", "rk4" if linear else "exact")
    for k in range(n_steps):
        if integrator == "exact":
            expected = se2_step(pose[k], twist[k], dt)
        elif integrator == "euler":
            expected = euler_step(pose[k], twist[k], dt)
        else:
            expected = rk4_step(pose[k], twist[k], twist[k + 1], dt)
        np.testing.assert_allclose(pose[k + 1], expected, rtol=0, atol=1e-9 * (1 + np.abs(expected).max()),
                                   err_msg=f"{name}: step {k}")

    # castors: the swivel angle obeys its ODE through every held step
    for castor in castors:
        sigma = data[:, header.index("swivel_" + castor.name)]
        assert sigma[0] == pytest.approx(castor.theta, abs=1e-12)
        for k in range(n_steps):
            assert sigma[k + 1] == pytest.approx(swivel_step(sigma[k], castor, twist[k], dt), abs=1e-8), (name, k)


def test_every_golden_file_is_checked_here() -> None:
    """A new golden file must get its independent check too (or this file says why not)."""
    on_disk = {str(p.relative_to(GOLDEN)) for p in GOLDEN.rglob("*") if p.is_file()}
    checked = ({f"matrix/{s}.json" for s in ROBOT_FILES} | {f"matrix/{s}.txt" for s in ROBOT_FILES}
               | {f"info/{s}.json" for s in ROBOT_FILES} | {f"run/{n}.csv" for n, _ in RUNS})
    assert on_disk == checked, on_disk ^ checked
