"""write_csv / read_csv: round trips to the last bit, the same bytes on a rewrite, and the
text of awkward numbers (shortest round-trip form, as Python's repr writes it)."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from wheelsim.output.csvfile import format_rows, read_csv, write_csv
from wheelsim.simulation.trajectory import Trajectory

SETTINGS = settings(max_examples=150, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])
finite = st.floats(allow_nan=False, allow_infinity=False, allow_subnormal=True)


def test_awkward_numbers_are_written_shortest() -> None:
    block = np.array([[0.1, 1e16, 1e-05, 0.0001, 10.0, 5e-324, 1 / 3, 123456789012345678.0]])
    assert format_rows(block) == ("0.1,1e+16,1e-05,0.0001,10.0,5e-324,0.3333333333333333,"
                                  "1.2345678901234568e+17\n")


@SETTINGS
@given(st.integers(1, 30), st.integers(0, 4), st.booleans(), st.integers(0, 2), st.booleans(), st.data())
def test_write_read_round_trip(tmp_path_factory, rows, n, with_slip, k, with_steer, data) -> None:
    def arr(cols: int) -> np.ndarray:
        return data.draw(hnp.arrays(np.float64, (rows, cols), elements=finite))

    t = np.cumsum(data.draw(hnp.arrays(np.float64, rows, elements=st.floats(1e-6, 1e3))))
    wheels = tuple(f"w{i}" for i in range(n))
    side = tuple(f"s{i}" for i in range(k))
    steer = ("front",) if with_steer else ()
    traj = Trajectory("r", wheels, t, arr(3), arr(3), arr(n), arr(n) if with_slip and n else None,
                      side, arr(k) if k else None, steer, arr(1) if with_steer else None)
    path = tmp_path_factory.mktemp("csv") / "t.csv"
    write_csv(traj, path)
    text = path.read_text()
    back = read_csv(path, robot="r")
    for name in ("t", "pose", "twist", "omega", "slip", "side_slip", "steer"):
        a, b = getattr(traj, name), getattr(back, name)
        if a is None:
            assert b is None, name
            continue
        a = a.reshape(rows, -1) + 0.0  # the file has no -0.0
        np.testing.assert_array_equal(a.view(np.uint64), b.reshape(rows, -1).view(np.uint64), err_msg=name)
    assert back.wheels == wheels and back.side_wheels == side and back.steer_wheels == steer
    write_csv(back, path)
    assert path.read_text() == text
