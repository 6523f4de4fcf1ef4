"""write_csv / read_csv: round trips to the last bit, the same bytes on a rewrite, and the
text of awkward numbers (shortest round-trip form, as Python's repr writes it)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from wheelsim.output import csvfile
from wheelsim.output.csvfile import format_rows, format_rows_repr, read_csv, write_csv
from wheelsim.simulation.trajectory import Trajectory

SETTINGS = settings(max_examples=150, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])
finite = st.floats(allow_nan=False, allow_infinity=False, allow_subnormal=True)


def test_awkward_numbers_are_written_shortest() -> None:
    block = np.array([[0.1, 1e16, 1e-05, 0.0001, 10.0, 5e-324, 1 / 3, 123456789012345678.0]])
    assert format_rows(block) == (b"0.1,1e+16,1e-05,0.0001,10.0,5e-324,0.3333333333333333,"
                                  b"1.2345678901234568e+17\n")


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


# --------------------------------------------------------------------------------------
# the fast formatter writes exactly repr's bytes

def test_the_fast_route_is_the_one_used() -> None:
    """format_rows falls back to repr if its self-check fails: these tests must test the fast route."""
    assert csvfile._fast_path_agrees()


def _same_as_repr(block: np.ndarray) -> None:
    fast = csvfile._format_fast(block)
    slow = format_rows_repr(block)
    if fast != slow:  # say which number differs, not just that two megabytes do
        for a, b, x in zip(fast.split(b","), slow.split(b","), block.ravel()):
            assert a == b, (a, b, repr(x))
    assert fast == slow


def test_fast_format_is_repr_on_random_bit_patterns() -> None:
    """Half a million float64s drawn uniformly over all bit patterns (every exponent, subnormals);
    bench/bench_outputs.py checks 20 million more."""
    rng = np.random.default_rng(20261215)
    for _ in range(5):
        block = rng.integers(0, 2**64, size=(10_000, 10), dtype=np.uint64).view(np.float64)
        block[~np.isfinite(block)] = 1.0
        _same_as_repr(block + 0.0)


def test_fast_format_is_repr_over_the_decimal_range() -> None:
    """Half a million log-uniform magnitudes from 1e-12 to 1e18 (where the layouts could differ),
    with 1 to 17 significant digits."""
    rng = np.random.default_rng(7)
    x = 10.0 ** rng.uniform(-12, 18, size=500_000) * rng.choice([-1.0, 1.0], size=500_000)
    digits = rng.integers(1, 18, size=x.size)
    short = np.array([float(f"{v:.{d}g}") for v, d in zip(x[:100_000].tolist(), digits[:100_000].tolist())])
    _same_as_repr(np.concatenate([x, short]).reshape(-1, 12))


def test_fast_format_is_repr_at_the_layout_boundaries() -> None:
    """Every power of ten and the floats either side of it, decimal/exponent switch points,
    the largest and smallest floats, integers and the steps of a time grid."""
    powers = 10.0 ** np.arange(-323, 309).astype(float)
    near = np.concatenate([powers, np.nextafter(powers, 0), np.nextafter(powers, np.inf),
                           [5e-324, 2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
                            9.999999999999999e-05, 1e-4, 1.0000000000000002e-4, 9.999999999999999e-10,
                            9999999999999998.0, 1e16, 1.0000000000000002e16, 0.0, 1.0, 2.0 ** 53, 2.0 ** 53 + 2]])
    grid = np.arange(600_001) * 0.001
    ints = np.arange(-100_000, 100_000, dtype=float)
    values = np.concatenate([near, -near, grid, ints])
    values = values[np.isfinite(values)] + 0.0
    _same_as_repr(np.resize(values, (len(values) // 7 + 1, 7)))


def test_fast_format_writes_non_finite_as_repr() -> None:
    block = np.array([[np.inf, -np.inf, np.nan, 1.5e-5, 0.25]])
    assert format_rows(block) == b"inf,-inf,nan,1.5e-05,0.25\n"


def test_every_keeps_every_kth_row_and_the_last(tmp_path) -> None:
    t = np.arange(11) * 0.1
    z = np.zeros((11, 3))
    traj = Trajectory("r", ("w",), t, np.column_stack([t, z[:, :2]]), z, np.zeros((11, 1)), None)
    write_csv(traj, tmp_path / "all.csv")
    write_csv(traj, tmp_path / "some.csv", every=4)
    every = (tmp_path / "all.csv").read_text().splitlines()
    some = (tmp_path / "some.csv").read_text().splitlines()
    assert some == [every[0], every[1], every[5], every[9], every[11]]  # header, rows 0, 4, 8 and the last, 10
    write_csv(traj, tmp_path / "five.csv", every=5)
    assert len((tmp_path / "five.csv").read_text().splitlines()) == 1 + 3  # rows 0, 5, 10: the last not doubled


def test_read_csv_checks_the_robot_it_is_given(tmp_path) -> None:
    """A Robot given to read_csv must be the run's: its driven wheels are the CSV's omega_
    columns. A name is a label; anything else is refused in the API's words."""
    import wheelsim
    from wheelsim.errors import OptionError, TrajectoryFileError

    mecanum, diff = wheelsim.load_robot("robots/mecanum.yaml"), wheelsim.load_robot("robots/differential.yaml")
    path = tmp_path / "m.csv"
    wheelsim.write_csv(wheelsim.simulate(mecanum, omega=[1, 1, 1, 1], duration=0.2), path)
    traj = wheelsim.read_csv(path, robot=mecanum)
    assert traj.robot == "mecanum" and traj.wheels == ("front_left", "rear_left", "rear_right", "front_right")
    with pytest.raises(TrajectoryFileError, match="not the driven wheels of robot 'differential' \\(left, right\\)") \
            as info:
        wheelsim.read_csv(path, robot=diff)
    assert info.value.source == str(path) and info.value.line == 1
    with pytest.raises(OptionError) as bad:
        wheelsim.read_csv(path, robot=5)  # type: ignore[arg-type]
    assert bad.value.source == "robot"
    with pytest.raises(OptionError) as nowhere:
        wheelsim.write_csv(traj, 5)  # type: ignore[arg-type]
    assert nowhere.value.source == "path"
