"""``wheelsim odometry``, ``drift``, ``umbmark``, ``calibrate``: odometry from encoders, its
drift, and the parameters that make it drift less."""

from __future__ import annotations

import json
import math
import os
from typing import Annotated, Any

import numpy as np
import typer

from ..errors import OptionError
from ..kinematics.jacobian import Kinematics
from ..model.robot import Robot
from ..model.robotfile import load_robot
from ..output.outputset import OutputSet
from ..output.table import write_table, write_text
from . import app
from .common import echo, echo_json, parse_floats, warn, wrote
from .run_command import plan_outputs, summary_dict, summary_text, write_outputs

RobotArg = Annotated[str, typer.Argument(metavar="ROBOT.yaml", help="Robot file (YAML), e.g. robots/differential.yaml.",
                                         show_default=False)]
LogOpt = Annotated[str, typer.Option("--log", metavar="FILE", show_default=False,
                                     help="Encoder log CSV: t and per wheel angle_<name> (rad, cumulative), "
                                          "ticks_<name> or omega_<name> (rad/s); steer_<name> for steered wheels.")]
TicksOpt = Annotated[int | None, typer.Option("--ticks-per-rev", metavar="N", show_default=False,
                                              help="Encoder ticks per wheel revolution, for ticks_ columns.")]
BitsOpt = Annotated[int | None, typer.Option("--counter-bits", metavar="16|32", show_default=False,
                                             help="Unwrap tick counters that wrap at 16 or 32 bits "
                                                  "[default: refuse a wrap].")]
OutOpt = Annotated[str, typer.Option("--out", metavar="DIR", help="Directory for output files.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON for scripts instead of text.")]


def _initial_pose(text: str | None) -> np.ndarray | None:
    if text is None:
        return None
    pose = parse_floats(text, "--initial", 3, "numbers x,y,psi (m, m, degrees)")
    pose[2] = math.radians(pose[2])
    return pose


def _ticks(value: int | None) -> int | None:
    if value is not None and value <= 0:
        raise OptionError(f"must be a positive whole number, got {value}", source="--ticks-per-rev")
    return value


@app.command()
def odometry(
    robot: RobotArg,
    log: LogOpt,
    ticks_per_rev: TicksOpt = None,
    counter_bits: BitsOpt = None,
    initial: Annotated[str | None, typer.Option(
        "--initial", metavar="X,Y,PSI", show_default=False,
        help="Start pose x,y,psi (m, m, DEGREES) [default: the log's first x,y,psi, else the origin].")] = None,
    out: OutOpt = "out",
    csv: Annotated[str | None, typer.Option("--csv", metavar="PATH", show_default=False,
                                            help="CSV path [default: OUT/<robot name>_odometry.csv].")] = None,
    png: Annotated[str | None, typer.Option("--png", metavar="PATH", show_default=False,
                                            help="PNG path [default: OUT/<robot name>_odometry.png].")] = None,
    no_png: Annotated[bool, typer.Option("--no-png", help="Do not draw the PNG.")] = False,
    json_out: JsonOpt = False,
) -> None:
    """Dead reckoning: integrate an encoder log into poses; write CSV and PNG as run does.

    The robot file's (nominal) parameters turn each row's wheel angle increments into a body
    displacement, integrated exactly (SE(2) arcs), whatever the spacing of the time stamps.
    A log with ground-truth x,y,psi columns also gets the odometry's error against them.

    Example: wheelsim odometry robots/differential.yaml --log encoders.csv --ticks-per-rev 4096
    """
    from ..odometry.deadreckon import dead_reckon
    from ..odometry.logfile import read_log

    rob = load_robot(robot)
    tpr = _ticks(ticks_per_rev)
    pose0 = _initial_pose(initial)
    stem = f"{rob.name}_odometry"
    outputs = plan_outputs(rob, out, csv or os.path.join(out, f"{stem}.csv"),
                           None if no_png else png or os.path.join(out, f"{stem}.png"), None, None, 500)
    outs = OutputSet({item.key: item.path for item in outputs}, {"robot file": robot, "log": log})
    enc = read_log(log, rob, counter_bits)
    if enc.kind == "ticks" and tpr is None:
        raise OptionError(f"{log} has ticks_ columns: give the encoder resolution", source="--ticks-per-rev",
                          hint="e.g. --ticks-per-rev 4096")
    traj = dead_reckon(rob, enc, tpr, pose0)
    files = write_outputs(outputs, outs, traj, rob)
    result = summary_dict(traj, files)
    error = None if enc.truth is None else traj.pose[-1] - enc.truth[-1]
    if error is not None:  # on the circle: a log's psi wrapped to (-pi, pi] differs by whole turns
        error[2] = math.remainder(float(error[2]), 2 * math.pi)
    if error is not None:
        result["final_error"] = [float(x) for x in error]
        result["units"] = {**result["units"], "final_error": ["m", "m", "rad"]}  # type: ignore[dict-item]
    if json_out:
        echo_json(result)
        wrote([p for p in files.values() if p], outs.replaced, to_stderr=True)
        return
    text = summary_text(traj, files)
    if error is not None:
        text += (f"\nvs truth:    final error x = {error[0]:.6g} m, y = {error[1]:.6g} m, "
                 f"psi = {math.degrees(error[2]):.6g} deg")
    echo(text)
    wrote([p for p in files.values() if p], outs.replaced)


ErrorsOpt = Annotated[str, typer.Option("--errors", metavar="FILE", show_default=False,
                                        help="Error file (YAML): per-wheel bias and spread, encoders, slip, seed.")]


def _drive(rob: Robot, omega: str | None, twist: str | None, schedule: str | None
           ) -> tuple[np.ndarray | None, np.ndarray | None]:
    given = [name for name, value in (("--omega", omega), ("--twist", twist), ("--schedule", schedule)) if value]
    if len(given) != 1:
        raise OptionError("give exactly one of --omega, --twist or --schedule"
                          + (f" (got {' and '.join(given)})" if given else ""), hint="e.g. --twist 0.5,0,0")
    kin = Kinematics.of(rob)
    omega_v = None if omega is None else parse_floats(
        omega, "--omega", len(kin.wheels), "wheel speeds (rad/s) for " + ", ".join(kin.wheels))
    twist_v = None if twist is None else parse_floats(twist, "--twist", 3, "numbers u,v,r")
    return omega_v, twist_v


@app.command()
def drift(
    robot: RobotArg,
    errors: ErrorsOpt,
    omega: Annotated[str | None, typer.Option("--omega", metavar="W1,W2,...", show_default=False,
                                              help="Constant wheel speeds, rad/s, file order.")] = None,
    twist: Annotated[str | None, typer.Option("--twist", metavar="U,V,R", show_default=False,
                                              help="Constant body twist (m/s, m/s, rad/s), through the file's M.")] = None,
    schedule: Annotated[str | None, typer.Option("--schedule", metavar="FILE", show_default=False,
                                                 help="Schedule file (YAML segments or CSV), as for run.")] = None,
    duration: Annotated[float | None, typer.Option("--duration", metavar="SECONDS", show_default=False,
                                                   help="Seconds [default: 10; a schedule's own length].")] = None,
    dt: Annotated[float, typer.Option("--dt", metavar="SECONDS", help="Time step, s: slip and encoder "
                                                                       "readings are drawn every step.")] = 0.01,
    runs: Annotated[int, typer.Option("--runs", metavar="B", help="Monte Carlo runs (true robots).")] = 1000,
    seed: Annotated[int | None, typer.Option("--seed", metavar="N", show_default=False,
                                             help="Seed [default: the error file's seed].")] = None,
    workers: Annotated[int | None, typer.Option("--workers", metavar="N", show_default=False,
                                                help="Run blocks of runs on a local Dask cluster of N worker "
                                                     "processes (needs wheelsim[dask]).")] = None,
    scheduler: Annotated[str | None, typer.Option("--scheduler", metavar="ADDRESS", show_default=False,
                                                  help="Run on an existing Dask scheduler, e.g. tcp://host:8786.")] = None,
    out: OutOpt = "out",
    no_png: Annotated[bool, typer.Option("--no-png", help="Do not draw the PNG.")] = False,
    json_out: JsonOpt = False,
) -> None:
    """Monte Carlo of odometry drift: B true robots (file + tolerances), slipping wheels,
    quantised noisy encoders, odometry with the file's parameters; error = odometry - truth.

    Prints the final error's mean and covariance beside the first-order prediction, and writes
    OUT/<robot>_drift.json, .csv (statistics at every step) and .png. Same seed, same numbers,
    whatever --workers.

    Example: wheelsim drift robots/differential.yaml --errors errors.yaml --twist 0.5,0,0 --duration 8 --runs 10000
    """
    from ..odometry.errorfile import load_errors
    from ..odometry.study import drift as study

    rob = load_robot(robot)
    model = load_errors(errors)
    model.resolve(rob)
    omega_v, twist_v = _drive(rob, omega, twist, schedule)
    if runs < 2:
        raise OptionError(f"a covariance needs at least 2 runs, got {runs}", source="--runs")
    if workers is not None and scheduler is not None:
        raise OptionError("give --workers or --scheduler, not both", source="--workers")
    paths = {key: os.path.join(out, f"{rob.name}_drift.{key}") for key in ("json", "csv", "png")}
    if no_png:
        del paths["png"]
    outs = OutputSet(paths, {"robot file": robot, "error file": errors, "schedule": schedule})
    result = study(rob, model, omega=omega_v, twist=twist_v, schedule=schedule, duration=duration,
                   dt=dt, runs=runs, seed=seed, workers=workers, scheduler=scheduler)
    summary = result.summary()
    summary["files"] = paths
    summary["units"] = {"final_time": "s", "final_error_mean": ["m", "m", "rad"], "final_odometry_mean": ["m", "m", "rad"],
                        "final_error_cov": "m^2, m rad, rad^2 (x, y, psi)", "predicted_cov": "m^2, m rad, rad^2 (x, y, psi)",
                        "ellipse_95": "axes m, angle rad", "predicted_ellipse_95": "axes m, angle rad"}
    with outs:  # all three files or none
        write_table(outs.temp("csv"), *result.table())
        if "png" in paths:
            from ..pictures.drift_plot import write_drift_png

            m = result.moments
            write_drift_png(outs.temp("png"), rob.name, result.t, m.odometry_mean, m.error_mean, m.cov,
                            result.predicted, m.final_truth)
        write_text(outs.temp("json"), json.dumps(summary, indent=2, allow_nan=False) + "\n")
        outs.commit()
    if json_out:
        echo_json(summary)
    else:
        echo(_drift_text(summary))
    for text in result.limit_notes:  # as run says it: the study is of the motion the wheels could make
        warn(f"{robot}: motor limits: {text}")


def _drift_text(s: dict[str, Any]) -> str:
    mean, cov, pred = np.array(s["final_error_mean"]), np.array(s["final_error_cov"]), np.array(s["predicted_cov"])
    sd, psd = np.sqrt(np.diag(cov)), np.sqrt(np.diag(pred))
    e, pe = s["ellipse_95"], s["predicted_ellipse_95"]
    return "\n".join([
        f"robot:        {s['robot']} ({s['runs']} runs, seed {s['seed']}, {s['final_time']:g} s)",
        "final error (odometry - truth), ground frame:",
        f"  mean:       x = {mean[0] * 1000:.4g} mm, y = {mean[1] * 1000:.4g} mm, psi = {math.degrees(mean[2]):.4g} deg",
        f"  sd:         x = {sd[0] * 1000:.4g} mm, y = {sd[1] * 1000:.4g} mm, psi = {math.degrees(sd[2]):.4g} deg"
        "   (Monte Carlo)",
        f"  predicted:  x = {psd[0] * 1000:.4g} mm, y = {psd[1] * 1000:.4g} mm, psi = {math.degrees(psd[2]):.4g} deg"
        "   (first order)",
        f"95% ellipse:  {e['a'] * 1000:.4g} x {e['b'] * 1000:.4g} mm at {math.degrees(e['angle']):.4g} deg"
        f" (predicted {pe['a'] * 1000:.4g} x {pe['b'] * 1000:.4g} mm at {math.degrees(pe['angle']):.4g} deg)",
        *[f"wrote: {path}" for path in s["files"].values()],
    ])


def _write_set(path: str | None, inputs: dict[str, str]) -> OutputSet | None:
    """The one-file output set of --write (refusing a path that is a directory or an input)."""
    return None if path is None else OutputSet({"written robot": path}, inputs)


def _write_robot(outs: OutputSet | None, text: str) -> None:
    if outs is None:
        return
    with outs:
        write_text(outs.temp("written robot"), text)
        outs.commit()


@app.command()
def umbmark(
    robot: RobotArg,
    errors: ErrorsOpt,
    side: Annotated[float, typer.Option("--side", metavar="METRES", help="Side of the square, m.")] = 4.0,
    runs: Annotated[int, typer.Option("--runs", metavar="N", help="Runs each way (Borenstein and Feng: 5).")] = 5,
    speed: Annotated[float, typer.Option("--speed", metavar="M/S", help="Forward speed on the legs, m/s.")] = 0.4,
    turn_rate: Annotated[float, typer.Option("--turn-rate", metavar="RAD/S", help="Turn rate at the corners.")] = 0.5,
    dt: Annotated[float, typer.Option("--dt", metavar="SECONDS", help="Time step, s.")] = 0.01,
    seed: Annotated[int | None, typer.Option("--seed", metavar="N", show_default=False,
                                             help="Seed [default: the error file's seed].")] = None,
    write: Annotated[str | None, typer.Option("--write", metavar="FILE", show_default=False,
                                              help="Write the corrected robot file (differential drives).")] = None,
    json_out: JsonOpt = False,
) -> None:
    """UMBmark: Borenstein and Feng's bidirectional square test (5 runs each way) on the
    error file's robot, and for a differential drive the corrections of its wheel diameter
    ratio E_d and track E_b.

    Return errors are true minus odometry position, m. E_max,syst is the larger distance of
    the clockwise and counter-clockwise centroids from the start.

    Example: wheelsim umbmark robots/differential.yaml --errors errors.yaml --side 4 --write fixed.yaml
    """
    from ..model.robotfile import robot_text
    from ..odometry.errorfile import load_errors
    from ..odometry.umbmark import umbmark as square_test

    rob = load_robot(robot)
    model = load_errors(errors)
    tol = model.resolve(rob)
    outs = _write_set(write, {"robot file": robot, "error file": errors})
    result = square_test(rob, tol, model.seed if seed is None else seed, side, runs, speed, turn_rate, dt)
    if write is not None and result.corrected is None:
        raise OptionError(f"robot {rob.name!r} is not a differential drive: UMBmark's corrections (E_d, E_b) "
                          "do not apply", source="--write")
    summary: dict[str, Any] = {
        "robot": rob.name, "side": side, "runs_each_way": runs,
        "cw_centroid": result.cw_centroid.tolist(), "ccw_centroid": result.ccw_centroid.tolist(),
        "e_max_syst": result.e_max_syst, "e_d": result.e_d, "e_b": result.e_b,
        "corrected": None, "cw_errors": result.cw.tolist(), "ccw_errors": result.ccw.tolist(),
    }
    if result.corrected is not None:
        driven = [w for w in result.corrected.wheels if w.driven]
        summary["corrected"] = {"wheels": {w.name: {"a": w.a, "dy": w.dy} for w in driven},
                                "track": abs(driven[0].dy - driven[1].dy), "file": write}
    if write is not None and result.corrected is not None:
        _write_robot(outs, robot_text(result.corrected, f"{rob.name}, corrected by wheelsim umbmark (Borenstein & Feng "
                                                       f"1996) from {robot}:\nE_d = {result.e_d!r}, E_b = {result.e_b!r}"))
    if json_out:
        echo_json(summary)
        return
    lines = [
        f"robot:        {rob.name} (square of {side:g} m, {runs} runs each way)",
        f"cw centroid:  x = {result.cw_centroid[0] * 1000:.4g} mm, y = {result.cw_centroid[1] * 1000:.4g} mm",
        f"ccw centroid: x = {result.ccw_centroid[0] * 1000:.4g} mm, y = {result.ccw_centroid[1] * 1000:.4g} mm",
        f"E_max,syst:   {result.e_max_syst * 1000:.4g} mm",
    ]
    if result.corrected is not None:
        lines += [f"E_d:          {result.e_d:.6f} (right / left wheel diameter)",
                  f"E_b:          {result.e_b:.6f} (true / nominal track)",
                  "corrected:    " + ", ".join(f"{w.name} a = {w.a:.6g} m, dy = {w.dy:.6g} m"
                                               for w in result.corrected.wheels if w.driven)]
    else:
        lines.append("E_d, E_b:     not a differential drive; only the centroids apply")
    if write is not None:
        lines.append(f"wrote: {write}")
    echo("\n".join(lines))


@app.command()
def calibrate(
    robot: RobotArg,
    log: Annotated[str, typer.Option("--log", metavar="FILE", show_default=False,
                                     help="Log CSV with wheel columns (as for odometry) and ground-truth x,y,psi "
                                          "(m, m, rad); a run CSV is one.")],
    fit: Annotated[str, typer.Option("--fit", metavar="PARAMS", help="Parameters to fit: a, theta, dx, dy, phi "
                                                                      "(every wheel) or PARAM.WHEEL, comma-separated.")] = "a",
    ticks_per_rev: TicksOpt = None,
    counter_bits: BitsOpt = None,
    write: Annotated[str | None, typer.Option("--write", metavar="FILE", show_default=False,
                                              help="Write the calibrated robot file.")] = None,
    json_out: JsonOpt = False,
) -> None:
    """Calibrate wheel parameters from a log with ground truth (mocap): nonlinear least squares
    of the odometry's poses against the true ones; estimates with standard errors, residuals
    before and after. Refuses parameters the log cannot tell apart.

    Example: wheelsim calibrate robots/differential.yaml --log mocap.csv --fit a,dy --write calibrated.yaml
    """
    from ..model.robotfile import robot_text
    from ..odometry.calibrate import calibrate as fit_log
    from ..odometry.logfile import read_log

    rob = load_robot(robot)
    tpr = _ticks(ticks_per_rev)
    outs = _write_set(write, {"robot file": robot, "log": log})
    enc = read_log(log, rob, counter_bits, need_truth=True)
    if enc.kind == "ticks" and tpr is None:
        raise OptionError(f"{log} has ticks_ columns: give the encoder resolution", source="--ticks-per-rev")
    result = fit_log(rob, enc, fit, tpr)
    if result.worse:
        b, a = result.rms_before, result.rms_after
        change = {"position": f"position {b[0] * 1000:.4g} -> {a[0] * 1000:.4g} mm",
                  "heading": f"heading {math.degrees(b[1]):.4g} -> {math.degrees(a[1]):.4g} deg"}
        warn(f"{log}: the fit made the {' and '.join(result.worse)} residual larger ("
             + ", ".join(change[w] for w in result.worse) + "): check the log's units (x, y in m, psi in rad, "
             "not degrees)")
    if write is not None:
        _write_robot(outs, robot_text(result.robot, f"{rob.name}, calibrated by wheelsim calibrate from {log}:\n"
                                     + ", ".join(f"{n} = {e!r} +- {s:.2g}" for n, e, s in
                                                 zip(result.names, result.estimate, result.stderr))))
    summary = {
        "robot": rob.name, "fit": list(result.names),
        "nominal": result.nominal.tolist(), "estimate": result.estimate.tolist(), "stderr": result.stderr.tolist(),
        "start": result.start.tolist(),
        "residual_before": {"position": result.rms_before[0], "heading": result.rms_before[1]},
        "residual_after": {"position": result.rms_after[0], "heading": result.rms_after[1]},
        "file": write,
    }
    if json_out:
        echo_json(summary)
        return
    unit = {"a": "m", "dx": "m", "dy": "m", "theta": rob.angle_unit, "phi": rob.angle_unit}
    lines = [f"robot:        {rob.name} ({len(enc.t)} log rows)", "parameter       file          estimate      +- stderr"]
    for n, v0, v, s in zip(result.names, result.nominal, result.estimate, result.stderr):
        lines.append(f"  {n:<13} {v0:<13.7g} {v:<13.7g} +- {s:.2g} {unit[n.split('.')[0]]}")
    b, a = result.rms_before, result.rms_after
    lines += [f"rms residual: before {b[0] * 1000:.4g} mm, {math.degrees(b[1]):.4g} deg; "
              f"after {a[0] * 1000:.4g} mm, {math.degrees(a[1]):.4g} deg"]
    if write is not None:
        lines.append(f"wrote: {write}")
    echo("\n".join(lines))
