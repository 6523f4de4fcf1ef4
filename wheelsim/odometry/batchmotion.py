"""Many robots of one layout at once: their forward maps W (B, 3, n).

The maps are the core's batched Jacobians (:class:`~wheelsim.kinematics.jacobian.Kinematics`
of a :class:`~wheelsim.model.batch.RobotBatch`): the model of docs/design.md.
Poses are integrated by the core's exact integrator (:func:`wheelsim.simulation.integrate.integrate`),
which takes the same leading batch axis.
"""

from __future__ import annotations

import numpy as np

from ..errors import KinematicsError
from ..kinematics.jacobian import Kinematics
from ..model.robot import Robot, WheelKind


def check_batchable(robot: Robot) -> None:
    """Refuse (KinematicsError) a robot whose forward map is not the least-squares one (a measured
    skid model) or depends on steering angles (steered wheels): drift and UMBmark cannot take it."""
    if robot.skid is not None or any(w.type == WheelKind.STEERED for w in robot.wheels):
        what = "a measured skid model" if robot.skid is not None else "steered wheels"
        raise KinematicsError(f"robot {robot.name!r} has {what}; drift studies and UMBmark take robots whose "
                              "wheels are fixed, rollers or castors", hint="odometry and calibrate take any robot")


def forward_maps(robot: Robot, params: np.ndarray) -> np.ndarray:
    """W (B, 3, n_driven) for parameter sets ``params`` (B, 5, n): a, theta, dx, dy, phi (m, rad),
    the core's batched Jacobians of a RobotBatch of ``robot``'s layout.

    Refuses robots whose forward map is not the least-squares one (a measured skid model)
    or depends on steering angles (steered wheels).
    """
    from ..model.batch import RobotBatch

    check_batchable(robot)
    batch = RobotBatch.of(robot, size=len(params), a=params[:, 0], theta=params[:, 1], dx=params[:, 2],
                          dy=params[:, 3], phi=params[:, 4])
    return Kinematics.of(batch).W
