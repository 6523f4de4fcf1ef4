"""Golden files: the real CLI output for the robots in robots/, kept under tests/golden/.

``make golden`` (python -m tests.golden_cases) rewrites them; tests/test_golden.py compares
the CLI's current output with them, structurally exactly and numerically to 1e-9. A changed
golden file is reviewed like code.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from tests.cli_helpers import ROOT, wheelsim

GOLDEN = ROOT / "tests" / "golden"
ROBOT_FILES = sorted(p.stem for p in (ROOT / "robots").glob("*.yaml"))

# (golden file name, wheelsim arguments). The output format follows the file's extension.
CASES: list[tuple[str, list[str]]] = []
for _robot in ROBOT_FILES:
    CASES.append((f"matrix/{_robot}.json", ["matrix", f"robots/{_robot}.yaml", "--format", "json"]))
    CASES.append((f"matrix/{_robot}.txt", ["matrix", f"robots/{_robot}.yaml", "--m"]))
    CASES.append((f"info/{_robot}.json", ["info", f"robots/{_robot}.yaml", "--json"]))

# Runs: the golden file is the CSV that `run` writes (the {csv} placeholder).
RUNS: list[tuple[str, str]] = [
    ("mecanum_strafe", "robots/mecanum.yaml --omega 1.5,-1.5,1.5,-1.5"),            # the mission's example
    ("mecanum_chapter1", "robots/mecanum.yaml --twist 0.1,0.1,0"),                   # the seed's chapter 1
    ("mecanum_chapter1_euler", "robots/mecanum.yaml --twist 0.1,0.1,0 --integrator euler"),
    ("mecanum_square", "robots/mecanum.yaml --schedule schedules/mecanum_square.yaml"),
    ("mecanum_spin_straight", "robots/mecanum.yaml --schedule schedules/mecanum_spin_straight.yaml"),
    ("differential_straight", "robots/differential.yaml --omega 2,2"),
    ("differential_turn", "robots/differential.yaml --omega 1,2 --initial 1,-1,90"),
    ("differential_ramp", "robots/differential.yaml --schedule schedules/differential_ramp.csv"),
    ("mecanum_x_arc", "robots/mecanum_x.yaml --twist 0.2,0.1,0.5 --duration 5 --dt 0.05"),
    ("mecanum_o_square", "robots/mecanum_o_square.yaml --omega 1,1,1,1 --duration 2"),
    ("omni3_spiral", "robots/omni3.yaml --twist 0.1,0,0.5"),
    ("omni4_fight", "robots/omni4.yaml --omega 2,1,0,1 --duration 3"),
    ("skid_steer_turn", "robots/skid_steer.yaml --omega 1,1,2,2"),
    # wheel types (docs/design.md, "The model")
    ("car_turn", "robots/car.yaml --schedule schedules/car_turn.yaml"),
    ("car_twist", "robots/car.yaml --twist 0.5,0,0.5 --duration 4"),
    ("swerve_square", "robots/swerve.yaml --schedule schedules/swerve_square.yaml"),
    ("swerve_steer", "robots/swerve.yaml --omega 10,10,10,10 --steer 30,30,30,30 --duration 2"),
    ("differential_offset_turn", "robots/differential_offset.yaml --omega 1,3 --duration 5"),
    ("skid_steer_fixed_turn", "robots/skid_steer_fixed.yaml --omega 2,2,5,5 --duration 5"),
    ("differential_castor_turn", "robots/differential_castor.yaml --omega 1,2 --duration 6"),
    ("skid_steer_measured_turn", "robots/skid_steer_measured.yaml --omega 2,2,5,5 --duration 5"),
]
for _name, _args in RUNS:
    CASES.append((f"run/{_name}.csv", ["run", *_args.split(), "--no-png", "--no-gif", "--csv", "{csv}"]))


def produce(args: list[str]) -> str:
    """The CLI's output for ``args`` (stdout, or the CSV a run writes); failing is an error."""
    with tempfile.TemporaryDirectory() as tmp:
        csv = Path(tmp) / "run.csv"
        result = wheelsim(*[a.replace("{csv}", str(csv)) for a in args])
        if result.returncode != 0:
            raise RuntimeError(f"wheelsim {' '.join(args)} failed: {result.stderr}")
        return csv.read_text() if "{csv}" in args else result.stdout


def main() -> None:
    for name, args in CASES:
        path = GOLDEN / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(produce(args))
        print(f"wrote {path.relative_to(ROOT)}", file=sys.stderr)


if __name__ == "__main__":
    main()
