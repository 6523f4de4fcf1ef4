"""wheelsim: kinematics of wheeled mobile robots.

    robot = wheelsim.load_robot("robots/mecanum.yaml")
    kin = wheelsim.Kinematics.of(robot)          # kin.M (n, 3), kin.W (3, n)
    traj = wheelsim.simulate(robot, omega=[1.5, -1.5, 1.5, -1.5], duration=10.0, dt=0.1)
    wheelsim.write_png(traj, robot, "run.png")   # also write_gif and write_html (a page that plays it)

Conventions (REP-103): body x forward, y left, z up; twists (u, v, r) in m/s, m/s, rad/s
in the body frame; poses (x, y, psi) in m, m, rad in the ground frame; wheel speeds rad/s.
"""

from .errors import (
    ErrorFileError,
    KinematicsError,
    LogFileError,
    OptionError,
    OutputError,
    RobotFileError,
    ScheduleError,
    TrajectoryFileError,
    WheelsimError,
)
from .kinematics.jacobian import Analysis, Kinematics, analyze
from .model.batch import RobotBatch
from .model.robot import Robot, Wheel, WheelKind
from .model.robotfile import load_robot, parse_robot
from .output.csvfile import read_csv, write_csv
from .simulation.trajectory import Trajectory

__all__ = [
    "Analysis", "Kinematics", "KinematicsError", "OptionError", "OutputError", "Robot", "RobotFileError",
    "ScheduleError", "Trajectory", "TrajectoryFileError", "Wheel", "WheelsimError", "analyze", "load_robot", "parse_robot",
    "read_csv", "simulate", "write_csv", "perturb", "ErrorFileError", "LogFileError",
    "RobotBatch", "WheelKind", "WheelSpeeds", "Twists",
    "write_gif", "write_html", "write_png",
]
__version__ = "0.1.0"


def __getattr__(name: str) -> object:
    # The simulator (schedules, integrators, steering) loads on first use, so commands that
    # only read a robot start fast.
    if name == "simulate":
        from .simulation.simulator import simulate

        return simulate
    if name == "perturb":
        from .odometry.perturb import perturb

        return perturb
    if name in ("WheelSpeeds", "Twists"):
        from .simulation import inputs

        return getattr(inputs, name)
    # The drawing functions load their modules (and matplotlib, when they draw) on first use.
    if name == "write_png":
        from .pictures.plot import write_png

        return write_png
    if name == "write_gif":
        from .pictures.animate import write_gif

        return write_gif
    if name == "write_html":
        from .pictures.html import write_html

        return write_html
    raise AttributeError(f"module 'wheelsim' has no attribute {name!r}")
