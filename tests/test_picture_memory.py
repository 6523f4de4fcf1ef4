"""The pictures' linear passes work a chunk at a time (issue 10: memory of a run with pictures).

Their answers do not depend on the chunk size (compared with the same pass over whole
arrays, written out here), and they hold no array of a whole column of the run.
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from wheelsim.pictures import decimate


def _grid_rows_whole(xy: np.ndarray, scale: float, cell: float, trial: int) -> np.ndarray | None:
    """The grid pass over whole arrays: rows whose cell differs from the previous or next
    row's, or None when more than 40 % of the first ``trial`` row changes change cell."""
    cells = np.floor(xy * (scale / cell))
    change = np.flatnonzero(np.any(cells[1:] != cells[:-1], axis=1))  # row -> row + 1 changes cell
    n = len(xy)
    if n > trial and np.count_nonzero(change < trial) > 0.4 * (trial + 1):
        return None
    keep = np.zeros(n, bool)
    keep[[0, -1]] = True
    keep[change] = keep[change + 1] = True
    return np.flatnonzero(keep)


@pytest.mark.parametrize("step", [0.05, 0.3, 2.0])  # px a step: mostly in one cell, near the 40 %, every step a new cell
@pytest.mark.parametrize("chunk, trial", [(7, 30), (50, 100), (1 << 16, 1 << 20), (64, 64)])
def test_the_grid_pass_keeps_the_same_rows_in_any_chunks(step: float, chunk: int, trial: int,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(7)
    xy = np.cumsum(rng.normal(scale=step, size=(3_000, 2)), axis=0)
    cell = 0.5 / (2 * np.sqrt(2))
    monkeypatch.setattr(decimate, "CHUNK", chunk)
    monkeypatch.setattr(decimate, "GRID_TRIAL", trial)
    got = decimate._grid_rows_scaled(xy, 1.0, cell)
    expected = _grid_rows_whole(xy, 1.0, cell, trial)
    assert (got is None) == (expected is None)
    if expected is not None:
        np.testing.assert_array_equal(got, expected)


def test_the_grid_pass_is_skipped_for_coarse_steps_and_kept_for_fine_ones(monkeypatch: pytest.MonkeyPatch) -> None:
    """Both branches are met by the comparison above, not only one of them."""
    monkeypatch.setattr(decimate, "CHUNK", 7)
    monkeypatch.setattr(decimate, "GRID_TRIAL", 30)
    rng = np.random.default_rng(7)
    cell = 0.5 / (2 * np.sqrt(2))
    assert decimate._grid_rows_scaled(np.cumsum(rng.normal(scale=2.0, size=(300, 2)), axis=0), 1.0, cell) is None
    fine = decimate._grid_rows_scaled(np.cumsum(rng.normal(scale=0.01, size=(300, 2)), axis=0), 1.0, cell)
    assert fine is not None and len(fine) < 150


def test_the_grid_pass_decides_on_its_first_trial_rows_only(monkeypatch: pytest.MonkeyPatch) -> None:
    """35 of the first 100 row changes change cell (under 40 %: the pass is kept), and every
    one after them does: the chunk that holds row 100 must not count those."""
    monkeypatch.setattr(decimate, "CHUNK", 64)
    monkeypatch.setattr(decimate, "GRID_TRIAL", 100)
    moves = np.zeros(300)
    moves[:100][np.linspace(0, 99, 35).astype(int)] = 1.0  # px: a new cell (0.18 px) each
    moves[100:] = 1.0
    xy = np.stack([np.r_[0.0, np.cumsum(moves)[:-1]], np.zeros(300)], axis=1)
    cell = 0.5 / (2 * np.sqrt(2))
    expected = _grid_rows_whole(xy, 1.0, cell, 100)
    assert expected is not None
    np.testing.assert_array_equal(decimate._grid_rows_scaled(xy, 1.0, cell), expected)


@pytest.mark.parametrize("chunk", [1, 7, 1000])
def test_panel_columns_keep_the_same_rows_in_any_chunks(chunk: int, monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.0, 1.0, 5_000))
    values = np.cumsum(rng.normal(size=(5_000, 3)), axis=0)
    monkeypatch.setattr(decimate, "CHUNK", 10**9)  # one chunk: every row's position at once
    whole = decimate.column_rows(t, values, 97)
    monkeypatch.setattr(decimate, "CHUNK", chunk)
    np.testing.assert_array_equal(decimate.column_rows(t, values, 97), whole)


def _peak_bytes(fn: object) -> int:
    tracemalloc.start()
    try:
        fn()  # type: ignore[operator]
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_panel_columns_and_the_travel_hold_no_column_of_the_run() -> None:
    """At 1,000,000 rows a float column is 8 MB: what the passes allocate stays below half of one."""
    from wheelsim.pictures import plot

    n = 1_000_000
    t = np.linspace(0.0, 400.0, n)
    values = np.stack([np.sin(t), np.cos(t)], axis=1)
    pose = np.stack([np.cos(t / 50), np.sin(t / 50), t / 50], axis=1)
    column = n * 8
    assert _peak_bytes(lambda: decimate.column_rows(t, values, 600)) < column / 2
    assert _peak_bytes(lambda: plot._travel(pose, 0.8)) < column / 2
