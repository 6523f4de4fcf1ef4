"""Show pictures as a person with deuteranopia sees them (Machado et al. 2009, severity 1).

    .venv/bin/python docs/deuteranopia.py docs/img/*.png docs/img/*.gif

writes out/deuteranopia/NAME.EXT.deut.png for each input (a GIF: its middle frame), to look at.
(out/ is ignored by git.)
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image

from wheelsim.pictures.colours import deuteranopia


def main(paths: list[str]) -> None:
    out = Path("out/deuteranopia")
    out.mkdir(parents=True, exist_ok=True)
    for name in paths:
        im = Image.open(name)
        if getattr(im, "n_frames", 1) > 1:
            im.seek(im.n_frames // 2)
        rgb = np.asarray(im.convert("RGB"))
        target = out / (Path(name).name + ".deut.png")  # a.gif and a.png both kept
        Image.fromarray(deuteranopia(rgb)).save(target)
        print(target)


if __name__ == "__main__":
    main(sys.argv[1:])
