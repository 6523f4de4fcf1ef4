"""Start-up of commands that do not draw: `wheelsim matrix` against importing its dependencies.

Prints the best of REPEAT wall-clock runs of each, and whether matplotlib was imported.
Run: make bench (or .venv/bin/python bench/bench_startup.py).
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REPEAT = 15
SCRIPT = Path(sys.executable).parent / "wheelsim"


def best(command: list[str]) -> float:
    times = []
    for _ in range(REPEAT):
        start = time.perf_counter()
        subprocess.run(command, cwd=ROOT, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    # an installed wheelsim has its bytecode compiled (pip does it); this checkout may not, when
    # PYTHONDONTWRITEBYTECODE is set, and compiling 70 modules per run is not start-up
    subprocess.run([sys.executable, "-m", "compileall", "-q", "wheelsim", "wheelsim_start.py"], cwd=ROOT, check=True)
    # pydantic imports its model machinery lazily: ``import pydantic`` alone loads little,
    # so the baseline imports what a model needs (BaseModel, Field), as wheelsim does.
    deps = best([sys.executable, "-c", "import numpy, yaml, typer; from pydantic import BaseModel, Field"])
    matrix = best([str(SCRIPT), "matrix", "robots/mecanum.yaml"])
    info = best([str(SCRIPT), "info", "robots/mecanum.yaml"])
    probe = subprocess.run(
        [sys.executable, "-c", "import sys; from wheelsim.cli import main; sys.argv=['wheelsim','matrix',"
         "'robots/mecanum.yaml']\ntry: main()\nexcept SystemExit: pass\nprint('matplotlib' in sys.modules, file=sys.stderr)"],
        cwd=ROOT, capture_output=True, text=True)
    print(f"start-up, best of {REPEAT} runs (bytecode compiled, as an installed package has it)")
    print(f"  import numpy, yaml, typer, pydantic.BaseModel {deps * 1000:7.1f} ms")
    print(f"  wheelsim matrix robots/mecanum.yaml   {matrix * 1000:7.1f} ms  ({matrix / deps:.2f}x the imports)")
    print(f"  wheelsim info robots/mecanum.yaml     {info * 1000:7.1f} ms  ({info / deps:.2f}x the imports)")
    print(f"  matplotlib imported by matrix:        {probe.stderr.strip()}")


if __name__ == "__main__":
    main()
