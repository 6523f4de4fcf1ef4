"""Standard normal draws for the drift study's per-step noise (Box-Muller, pure numpy).

A study draws four normals per run-step (slip and encoder noise, two wheels: 4e7 for 10,000
runs x 1,000 steps). numpy's ziggurat (``Generator.standard_normal``) takes 10-11 ns a draw
on this project's machine, two fifths of a study's time. Box-Muller from the same generator's
uniforms takes about 5.5 ns:

    z_2j   = sqrt(-2 ln(1 - u_2j)) cos(2 pi u_2j+1)
    z_2j+1 = sqrt(-2 ln(1 - u_2j)) sin(2 pi u_2j+1)

with u the generator's 53-bit uniforms in [0, 1), so the logarithm's argument is never 0 and
the largest |z| is sqrt(106 ln 2) = 8.57. The radius is computed in double precision; the
cosine and sine of the angle in single precision, where numpy's vectorised sine and cosine are
about ten times faster than in double (whose argument reduction dominates at angles up to
2 pi). Each draw is then within 3e-7 of its radius (2.6e-7 measured over 2e6 draws; 2.2e-6 at
the largest |z|) of the double-precision transform of the same uniforms: the angle is rounded
to single precision (a grid of about 2**24 steps round the circle), so the draws' distribution
differs from N(0, 1) by less than 1e-6 in its CDF, a hundred times below the sampling error of
the largest study's (1e7 runs: 3e-4).

Draw j of a call depends only on uniforms 2 floor(j/2) and 2 floor(j/2) + 1 of the stream, so
the first k draws of a call of n are the k draws of a call of k: a study of fewer runs is the
start of one of more.
"""

from __future__ import annotations

import numpy as np

from ..errors import OptionError


class Normals:
    """Fills arrays with independent N(0, 1) draws, reusing scratch buffers of up to ``size`` draws."""

    def __init__(self, size: int) -> None:
        pairs = (size + 1) // 2
        self.size = size
        self._uniform = np.empty(2 * pairs)
        self._radius = np.empty(pairs)
        self._angle = np.empty(pairs, np.float32)
        self._trig = np.empty(pairs, np.float32)

    def fill(self, rng: np.random.Generator, out: np.ndarray) -> np.ndarray:
        """Fill ``out`` (float64, C-contiguous, at most ``size`` elements, any shape) with draws
        taken in its memory order from ``rng``, which advances by 2 ceil(out.size / 2) uniforms."""
        if out.dtype != np.float64 or not out.flags.c_contiguous or out.size > self.size:
            raise OptionError(f"expected a C-contiguous float64 array of at most {self.size} elements, got "
                              f"{out.dtype} of shape {out.shape}", source="out")
        n = out.size
        if n == 0:
            return out
        pairs = (n + 1) // 2
        u, radius, angle, trig = self._uniform[:2 * pairs], self._radius[:pairs], self._angle[:pairs], \
            self._trig[:pairs]
        rng.random(out=u)
        np.negative(u[0::2], out=radius)
        np.log1p(radius, out=radius)                  # ln(1 - u) < 0, finite: u < 1
        radius *= -2.0
        np.sqrt(radius, out=radius)
        np.multiply(u[1::2], 2.0 * np.pi, out=angle)  # rounded to single precision here
        flat = out.reshape(-1)
        np.cos(angle, out=trig)
        np.multiply(trig, radius, out=flat[0::2])
        np.sin(angle, out=trig)
        if n % 2:
            np.multiply(trig[:-1], radius[:-1], out=flat[1::2])
        else:
            np.multiply(trig, radius, out=flat[1::2])
        return out
