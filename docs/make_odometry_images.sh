#!/usr/bin/env bash
# Regenerate the pictures and outputs of the README's odometry walk-through, from the repo root:
#   bash docs/make_odometry_images.sh
# Full-size output goes to out/odometry/ (git ignores out/); each drift PNG is shrunk into
# docs/img/ (width 1000 px, adaptive palette).
set -euo pipefail
cd "$(dirname "$0")/.."
WS=${WHEELSIM:-.venv/bin/wheelsim}
PY=${PYTHON:-.venv/bin/python}
OUT=out/odometry
mkdir -p "$OUT"

run() {  # run NAME ARGS...: echo the command, run it, keep its output for the README
  local name=$1; shift
  echo "\$ wheelsim $*" | tee "$OUT/$name.txt"
  "$WS" "$@" 2>&1 | tee -a "$OUT/$name.txt"
}

run drift_square drift robots/differential.yaml --errors errors/differential_radius.yaml \
    --schedule schedules/differential_square.yaml --dt 0.02 --runs 2000 --out $OUT
run umbmark umbmark robots/differential.yaml --errors errors/differential_radius.yaml --side 4 \
    --write $OUT/differential_umbmark.yaml
run mocap run examples/differential_as_built.yaml --schedule schedules/differential_square.yaml --dt 0.02 \
    --out $OUT --no-png --no-gif --csv $OUT/mocap.csv
run calibrate calibrate robots/differential.yaml --log $OUT/mocap.csv --fit a,dy --write $OUT/differential_calibrated.yaml
run drift_strafe drift robots/mecanum_x.yaml --errors errors/mecanum_x.yaml --twist 0,0.3,0 --duration 10 \
    --dt 0.02 --runs 5000 --out $OUT

"$PY" - "$OUT" docs/img <<'PYEOF'
import sys
from pathlib import Path
from PIL import Image

out, img = Path(sys.argv[1]), Path(sys.argv[2])
for name, src in {"drift_differential_square.png": out / "differential_drift.png",
                  "drift_mecanum_x_strafe.png": out / "mecanum_x_drift.png"}.items():
    im = Image.open(src).convert("RGB")
    width = min(1000, im.width)
    im = im.resize((width, round(im.height * width / im.width)), Image.LANCZOS)
    im = im.quantize(colors=96, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    im.save(img / name, optimize=True)
    print(f"{(img / name).stat().st_size:8d}  {img / name}")
PYEOF
