"""Numbers given through the Python API, as float arrays, or the project's error naming the parameter.

``np.asarray(x, float)`` alone takes a string of digits as a number, drops a complex part
with a warning, turns booleans into 0 and 1, forgets a masked array's mask and lets an
integer too large for a float escape as OverflowError. A robot's numbers and a run's inputs
go through :func:`real_array` instead.
"""

from __future__ import annotations

import numpy as np

from ..errors import OptionError, shown


def real_array(value: object, source: str, what: str) -> np.ndarray:
    """``value`` as a float array (no copy of a float ndarray), or an OptionError naming ``source``.

    Refused: None, strings and bytes (also inside lists and arrays), mappings, booleans,
    complex numbers, masked values, and integers beyond the float range. ``what`` says what
    was expected, e.g. "wheel speeds (rad/s), one per driven wheel". Finite values and
    shapes are the caller's to check.
    """
    if isinstance(value, (str, bytes, dict)) or value is None:
        raise OptionError(f"expected {what}, got {type(value).__name__} {shown(value)}", source=source)
    if isinstance(value, np.ma.MaskedArray) and np.ma.is_masked(value):
        raise OptionError(f"expected {what}, got a masked array with masked values", source=source,
                          hint="fill or drop them first, e.g. with numpy.ma.filled")
    kind = value.dtype.kind if isinstance(value, np.ndarray) else None
    if kind is None:
        try:
            kind = np.asarray(value).dtype.kind
        except (TypeError, ValueError, OverflowError):
            kind = "O"
    if kind == "b":
        raise OptionError(f"expected {what}, got booleans", source=source, hint="give numbers: 1.0, not True")
    if kind == "c":
        raise OptionError(f"expected real numbers ({what}), got complex values", source=source)
    if kind in "USV":
        raise OptionError(f"expected {what}, got text {shown(value)}", source=source,
                          hint="give numbers, not strings of digits")
    try:
        a = np.asarray(value, dtype=float)
    except OverflowError:
        raise OptionError(f"expected {what}: a value is beyond the float range (about 1.8e308)", source=source) from None
    except (TypeError, ValueError):
        raise OptionError(f"expected {what}, got {shown(value, 60)}", source=source) from None
    if kind == "O" and isinstance(value, np.ndarray):
        if any(isinstance(v, (bool, np.bool_, str, bytes, complex)) for v in value.flat):
            raise OptionError(f"expected {what}, got an object array holding {shown(value, 60)}", source=source)
    return a
