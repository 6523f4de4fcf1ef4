"""True robots from an error model: the file's parameters plus bias plus a random draw.

Reproducibility whatever the chunking: runs are grouped in fixed blocks of :data:`BLOCK`, and
block b draws from its own streams, ``SeedSequence(seed, spawn_key=(b, stream))`` (the b-th
spawned child of ``SeedSequence(seed)``, split by purpose: parameters, slip, encoders). Any
chunk of whole blocks, on any worker, draws exactly what the whole study draws for them.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from ..errors import OptionError, shown
from ..model.robot import Robot
from .errorfile import PARAMETERS, ErrorModel, Tolerances, load_errors

if TYPE_CHECKING:
    from ..model.batch import RobotBatch

BLOCK = 1000
"""Runs per random block: the unit of seeding, never changed by chunking or workers."""
PARAMS, SLIP, ENCODERS = 0, 1, 2
"""Stream numbers within a block."""
MAX_RUNS = 10_000_000
MAX_SEED = (1 << 63) - 1
"""The largest seed: an error file's seed is an int64, and so is the API's and the CLI's."""


def check_seed(seed: object) -> int:
    """A study's seed as an int, refused (OptionError naming ``seed``) unless a whole number 0..MAX_SEED.

    numpy's SeedSequence takes any non-negative int, but an error file's seed is bounded the
    same way, so a seed written to a summary can always be written back into an error file.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise OptionError(f"expected a whole number, got {type(seed).__name__} {shown(seed)}", source="seed",
                          hint=f"a seed is a whole number from 0 to {MAX_SEED}")
    if not 0 <= seed <= MAX_SEED:
        raise OptionError(f"{shown(seed)} is outside 0..{MAX_SEED}", source="seed",
                          hint="a seed is a whole number, not negative, that fits in 64 bits")
    return int(seed)


def generator(seed: int, block: int, stream: int) -> np.random.Generator:
    """The random stream ``stream`` of block ``block`` of a study seeded ``seed``."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(block, stream))))


def block_sizes(runs: int) -> list[int]:
    """Runs in each block: BLOCK each, the last one the remainder."""
    check_runs(runs)
    return [min(BLOCK, runs - start) for start in range(0, runs, BLOCK)]


def check_runs(runs: int) -> None:
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or not 1 <= runs <= MAX_RUNS:
        raise OptionError(f"runs must be a whole number from 1 to {MAX_RUNS:,}, got {runs!r}", source="runs")


def nominal(robot: Robot) -> np.ndarray:
    """(5, n) the robot's own a, theta, dx, dy, phi (m, rad), the order of :data:`PARAMETERS`."""
    w = robot.arrays()
    return np.stack([w.a, w.theta, w.dx, w.dy, w.phi])


def draw_block(robot: Robot, tol: Tolerances, seed: int, block: int, size: int) -> np.ndarray:
    """(size, 5, n) true parameters of the runs of one block: file + bias + sigma * N(0, 1)."""
    z = generator(seed, block, PARAMS).standard_normal((size, len(PARAMETERS), len(tol.wheels)))
    values = z * tol.sigma
    values += nominal(robot) + tol.bias
    if np.any(values[:, 0] <= 0):
        i = int(np.argmax(np.any(values[:, 0] <= 0, axis=0)))
        raise tol.error(f"wheel {tol.wheels[i]!r}: a radius of {float(values[:, 0, i].min()):.3g} m was drawn; "
                        "the bias or spread of a is too large for its radius", 0, i,
                        hint="a spread is 1 sigma; keep it and the bias a small fraction of the radius")
    return values


def resolve_errors(robot: Robot, errors: ErrorModel | Tolerances | str | os.PathLike[str]) -> tuple[Tolerances, int]:
    """An error model (object or file) against ``robot``: its tolerances and its seed."""
    if not isinstance(robot, Robot):
        raise OptionError(f"expected a Robot, got {type(robot).__name__}", source="robot",
                          hint="load it with wheelsim.load_robot(path)")
    if not isinstance(errors, (ErrorModel, Tolerances, str, os.PathLike)):
        raise OptionError(f"expected an error file's path or an ErrorModel, got {type(errors).__name__}",
                          source="errors", hint="e.g. errors='errors/differential_radius.yaml'")
    if isinstance(errors, Tolerances):
        return errors, 0
    model = errors if isinstance(errors, ErrorModel) else load_errors(errors)
    return model.resolve(robot), model.seed
def perturb(robot: Robot, errors: ErrorModel | Tolerances | str | os.PathLike[str], runs: int,
            seed: int | None = None) -> RobotBatch:
    """The RobotBatch of ``runs`` true robots: each parameter the file's + bias + a normal draw
    of the spread (SI units, radians).

    ``seed`` overrides the error file's. The same (seed, runs) always gives the same robots,
    and a study of more runs starts with the same robots as one of fewer.
    """
    from ..model.batch import RobotBatch

    tol, file_seed = resolve_errors(robot, errors)
    seed = file_seed if seed is None else check_seed(seed)
    values = np.concatenate([draw_block(robot, tol, seed, b, size) for b, size in enumerate(block_sizes(runs))])
    return RobotBatch.of(robot, size=runs, **{p: values[:, i] for i, p in enumerate(PARAMETERS)})
