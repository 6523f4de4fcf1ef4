"""The HTML player in a real headless browser: Debian's Chromium driven by Selenium.

The page is loaded from a file (no server, no network), the slider is moved with the
keyboard as a person would, and the robot drawn on the page's robot layer is measured in
pixels: its centre and its heading mark must be where the run's CSV says the pose is.
``make test`` installs Chromium and its driver (apt) and Selenium (the test extras); a
missing browser fails this test (under CI and everywhere else), it never skips.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator

import numpy as np
import pytest

from tests.test_pictures import MECANUM, closed_form
from wheelsim.output import csvfile
from wheelsim.pictures.html import write_html

CHROMIUM = "/usr/bin/chromium"
DRIVER = "/usr/bin/chromedriver"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--no-first-run", "--disable-sync", "--window-size=1200,900"]


def _missing() -> str | None:
    if not (os.path.exists(CHROMIUM) and os.path.exists(DRIVER)):
        return f"{CHROMIUM} or {DRIVER} is missing (apt-get install chromium chromium-driver; make test does it)"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is missing (pip install -e '.[test]'; make test does it)"
    return None


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    why = _missing()
    if why:  # never a skip: make test installs both, and CI (CI=true) must run this
        pytest.fail(f"the browser test cannot run: {why}")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="wheelsim-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in FLAGS + [f"--user-data-dir={profile}"]:
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(executable_path=DRIVER), options=options)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


# The robot layer's pixels: centre of everything drawn on it that is not the trail, and of
# the heading mark (pure black). The test robot is symmetric about its centre, so the centre
# of its silhouette is the pose's (x, y); the heading mark sits ahead of it along +x_B.
MEASURE = """
const c = document.getElementById('robot'), g = c.getContext('2d');
const d = g.getImageData(0, 0, c.width, c.height).data;
let n = 0, sx = 0, sy = 0, hn = 0, hx = 0, hy = 0;
for (let i = 0; i < d.length; i += 4) {
  if (d[i + 3] < 250) continue;
  const p = i / 4, x = p % c.width, y = (p - x) / c.width;
  const trail = Math.abs(d[i] - 0) < 40 && Math.abs(d[i + 1] - 114) < 40 && Math.abs(d[i + 2] - 178) < 40;
  if (!trail) { n++; sx += x; sy += y; }
  if (d[i] === 0 && d[i + 1] === 0 && d[i + 2] === 0) { hn++; hx += x; hy += y; }
}
return [n, sx / n + 0.5, sy / n + 0.5, hn, hx / hn + 0.5, hy / hn + 0.5];
"""


def test_the_page_plays_the_run_and_draws_the_csvs_pose(tmp_path, browser) -> None:
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    # a turning mecanum run: drives forward and left while turning, 61 rows
    traj, robot = closed_form(MECANUM, [2.0, 1.0, 3.0, 4.0], T=6.0, dt=0.1)
    csv = tmp_path / "run.csv"
    csvfile.write_csv(traj, csv)
    rows = csvfile.read_csv(csv, robot=robot.name)
    page = tmp_path / "run.html"
    info = write_html(traj, robot, page)
    assert info.frames == 61
    text = page.read_text()
    assert "http://" not in text.replace("http://www.w3.org/2000/svg", "") and "https://" not in text

    browser.get(page.as_uri())  # type: ignore[attr-defined]
    assert browser.execute_script("return window.wheelsim.frames") == 61  # type: ignore[attr-defined]
    slider = browser.find_element(By.ID, "slider")  # type: ignore[attr-defined]
    readout = browser.find_element(By.ID, "readout")  # type: ignore[attr-defined]
    slider.click()
    slider.send_keys(Keys.HOME)
    for _ in range(37):  # 37 steps to the right: row 37, t = 3.7 s
        slider.send_keys(Keys.ARROW_RIGHT)
    checked = []
    for expected in (37, 60, 0):
        state = browser.execute_script("return window.wheelsim.state()")  # type: ignore[attr-defined]
        assert state["row"] == expected
        k = expected
        np.testing.assert_allclose([state["t"], state["x"], state["y"], state["psi"]],
                                   [rows.t[k], *rows.pose[k]], rtol=0, atol=1e-12)
        assert f"t = {rows.t[k]:.2f} s" in readout.text and f"x = {rows.pose[k, 0]:.3f} m" in readout.text
        n, px, py, hn, hx, hy = browser.execute_script(MEASURE)  # type: ignore[attr-defined]
        assert n > 200 and hn > 10
        # metres per pixel, from the page's own map (checked against two known points)
        x, y = float(rows.pose[k, 0]), float(rows.pose[k, 1])
        x0, y0 = browser.execute_script("return window.wheelsim.toPixel(arguments[0], arguments[1])", x, y)  # type: ignore[attr-defined]
        x1, _ = browser.execute_script("return window.wheelsim.toPixel(arguments[0], arguments[1])", x + 1.0, y)  # type: ignore[attr-defined]
        ppm = x1 - x0
        assert ppm > 20
        assert abs(px - x0) < 1.5 and abs(py - y0) < 1.5, (px, py, x0, y0)  # drawn centre = the CSV's (x, y)
        drawn_psi = np.arctan2(-(hy - py), hx - px)  # image y runs down
        assert abs(np.angle(np.exp(1j * (drawn_psi - rows.pose[k, 2])))) < np.radians(4)
        checked.append(k)
        if expected == 37:
            slider.send_keys(Keys.END)
        elif expected == 60:
            slider.send_keys(Keys.HOME)
    assert checked == [37, 60, 0]

    # the cursor of each panel stands at the current time
    browser.execute_script("window.wheelsim.setFrame(30)")  # type: ignore[attr-defined]
    columns = browser.execute_script("""
        return [...document.querySelectorAll('canvas.cursor')].map(c => {
          const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data, hits = [];
          for (let x = 0; x < c.width; x++) { const i = 4 * (60 * c.width + x); if (d[i + 3] > 200) hits.push(x); }
          return hits; });""")  # type: ignore[attr-defined]
    assert len(columns) == 3 and all(len(c) >= 1 for c in columns)
    left, right = 56, 520 - 8  # the panels' plot area in pixels (PL, PW - PR in the page)
    expected_x = left + 3.0 / 6.0 * (right - left)
    assert all(abs(np.mean(c) - expected_x) <= 1.5 for c in columns)

    # play runs the clock forward at the chosen speed
    browser.execute_script("""document.getElementById('speed').value = '10';
                              window.wheelsim.setFrame(0); window.wheelsim.play();""")  # type: ignore[attr-defined]
    browser.execute_script("return new Promise(r => setTimeout(r, 400))")  # type: ignore[attr-defined]
    moved = browser.execute_script("return window.wheelsim.state().t")  # type: ignore[attr-defined]
    assert moved > 1.0  # 0.4 s of wall clock at 10x: about 4 s of the run (or its end)
    browser.execute_script("window.wheelsim.pause()")  # type: ignore[attr-defined]


def test_a_long_run_is_decimated_to_a_bounded_page(tmp_path) -> None:
    traj, robot = closed_form(MECANUM, [2.0, 1.0, 3.0, 4.0], T=400.0, dt=0.005)  # 80,001 rows, 190 laps
    info = write_html(traj, robot, tmp_path / "long.html")
    size = (tmp_path / "long.html").stat().st_size
    assert info.frames == 2000 and info.states == 80_001 and info.speed == 10.0
    # every row's pose alone, as the CSV writes it, would take about 4.5 MB
    assert size < 1_200_000


def test_a_retraced_circle_is_drawn_once_on_the_page(tmp_path, request) -> None:
    """40 laps of one circle: the page's path holds about one lap, with a null (the pen
    lifted) where the laps go over it again, and the trail at each frame ends in a null while
    the robot is on a retraced lap (no line drawn from the first lap's end to the robot)."""
    import json

    from tests.test_pictures import _distance_to_segments

    traj, robot = closed_form(MECANUM, [1.0, 1.0, 1.0, 1.0], T=1.0, dt=1.0)
    t = np.arange(40_001) * 0.0525
    pose = np.stack([np.sin(0.3 * t) / 0.3, (1 - np.cos(0.3 * t)) / 0.3, 0.3 * t], axis=-1)  # 40 laps of 21 s
    ones = np.ones((len(t), 1))
    from wheelsim.simulation.trajectory import Trajectory

    traj = Trajectory(robot.name, traj.wheels, t, pose, ones * [1.0, 0.0, 0.3], ones * traj.omega[0])
    write_html(traj, robot, tmp_path / "laps.html")
    text = (tmp_path / "laps.html").read_text()
    start = text.index('<script id="wheelsim-data" type="application/json">') + len('<script id="wheelsim-data" type="application/json">')
    data = json.loads(text[start: text.index("</script>", start)])
    path = data["path"]
    points = [p for p in path if p is not None]
    assert len(points) < 200 and None in path  # one lap's chords, not 40 laps'
    segments = np.array([[a, b] for a, b in zip(path[:-1], path[1:], strict=True) if a is not None and b is not None])
    scale = 600.0 / (2 / 0.3 * 1.2)  # about the view's pixels per metre (the box is the circle and the robot)
    assert _distance_to_segments(pose[::7, :2] * scale, segments * scale).max() < 1.0
    late = [k for k, row in enumerate(data["frames"]["row"]) if t[row] > 21 * 2]
    assert late and all(path[data["frames"]["trail"][k] - 1] is None or data["frames"]["trail"][k] == len(path)
                        for k in late[::50])
    browser = request.getfixturevalue("browser")  # the page draws its nulls as lifts of the pen
    browser.get((tmp_path / "laps.html").as_uri())
    for k in (0, late[0], late[-1]):
        browser.execute_script(f"window.wheelsim.setFrame({k})")
        assert browser.execute_script("return window.wheelsim.state().frame") == k


def test_html_refuses_other_extensions_and_undrawable_runs(tmp_path) -> None:
    from wheelsim.errors import OptionError, OutputError
    from wheelsim.simulation.trajectory import Trajectory

    traj, robot = closed_form(MECANUM, [1.5, -1.5, 1.5, -1.5], T=1.0)
    with pytest.raises(OptionError):
        write_html(traj, robot, tmp_path / "x.png")
    pose = traj.pose.copy()
    pose[3, 1] = np.inf
    with pytest.raises(OutputError):
        write_html(Trajectory(traj.robot, traj.wheels, traj.t, pose, traj.twist, traj.omega), robot, tmp_path / "x.html")
    write_html(traj, robot, tmp_path / "x.htm")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.htm"]


# Pixels of the scene layer (path, grid, the path asked for) near canvas point (px, py):
# the number within 2 pixels that are the pale grey of the path asked for (colours.GHOST).
GHOST_NEAR = """
const c = document.getElementById('scene'), g = c.getContext('2d');
return arguments[0].map(([px, py]) => {
  const d = g.getImageData(Math.round(px) - 2, Math.round(py) - 2, 5, 5).data; let n = 0;
  for (let i = 0; i < d.length; i += 4)
    if (Math.abs(d[i] - 200) <= 3 && Math.abs(d[i + 1] - 200) <= 3 && Math.abs(d[i + 2] - 200) <= 3) n++;
  return n; });
"""


def test_the_follow_page_draws_the_path_asked_for_and_plays_the_csv(tmp_path, browser) -> None:
    from tests.cli_helpers import ROOT, wheelsim

    page, csv, gif = tmp_path / "f.html", tmp_path / "f.csv", tmp_path / "f.gif"
    done = wheelsim("follow", str(ROOT / "robots" / "mecanum_x.yaml"), "--path", str(ROOT / "paths" / "square.yaml"),
                    "--dt", "0.05", "--out", str(tmp_path), "--csv", str(csv), "--no-png", "--gif", str(gif),
                    "--max-frames", "3", "--html", str(page))
    assert done.returncode == 0, done.stderr
    assert [ln.split()[1] for ln in done.stdout.splitlines() if ln.startswith("wrote:")] == [str(csv), str(gif), str(page)]
    rows = csvfile.read_csv(csv, robot="mecanum_x")
    browser.get(page.as_uri())  # type: ignore[attr-defined]
    to_pixel = "return arguments[0].map(p => window.wheelsim.toPixel(p[0], p[1]))"
    # the 2 m square asked for: points along its four sides are drawn pale grey; its centre is not
    sides = [(s, 0.0) for s in (0.5, 1.0, 1.5)] + [(2.0, s) for s in (0.5, 1.5)] + [(s, 2.0) for s in (0.5, 1.5)] \
        + [(0.0, s) for s in (0.5, 1.5)]
    on = browser.execute_script(GHOST_NEAR, browser.execute_script(to_pixel, sides))  # type: ignore[attr-defined]
    off = browser.execute_script(GHOST_NEAR, browser.execute_script(to_pixel, [(1.0, 1.0), (1.0, 0.5)]))  # type: ignore[attr-defined]
    assert all(n >= 5 for n in on), on
    assert off == [0, 0]
    # and the slider plays the run: the drawn state is the CSV's row
    n = browser.execute_script("return window.wheelsim.frames")  # type: ignore[attr-defined]
    assert n == len(rows.t)
    for k in (0, n // 3, n - 1):
        state = browser.execute_script(f"window.wheelsim.setFrame({k}); return window.wheelsim.state()")  # type: ignore[attr-defined]
        np.testing.assert_allclose([state["t"], state["x"], state["y"], state["psi"]], [rows.t[k], *rows.pose[k]],
                                   rtol=0, atol=1e-12)


def test_the_page_shades_where_the_limits_changed_a_command(tmp_path, browser) -> None:
    from tests.test_pictures import _limited_run
    from wheelsim.pictures import colours as C

    traj, robot = _limited_run()  # limited at t in [1, 2) and [3, 3.2) of a 4 s run
    write_html(traj, robot, tmp_path / "l.html")
    browser.get((tmp_path / "l.html").as_uri())  # type: ignore[attr-defined]
    # the wheel panel's base canvas, one pixel row through its middle
    row = browser.execute_script("""
        const c = document.querySelector('#panels canvas'), g = c.getContext('2d');
        return Array.from(g.getImageData(0, 60, c.width, 1).data);""")  # type: ignore[attr-defined]
    px = np.array(row).reshape(-1, 4)[:, :3]
    band = np.round(255 - C.LIMITED_ALPHA * (255 - np.array(C.LIMITED)))
    yellow = np.all(np.abs(px - band) <= 4, axis=-1)
    x_of = lambda t: 56 + t / 4.0 * (520 - 56 - 8)  # noqa: E731  (PL, PW - PR of the page)
    inside = [x_of(t) for t in (1.1, 1.5, 1.9, 3.1)]
    outside = [x_of(t) for t in (0.5, 2.5, 3.5)]
    assert all(yellow[int(x) - 1: int(x) + 2].any() for x in inside), [px[int(x)] for x in inside]
    assert not any(yellow[int(x) - 2: int(x) + 3].any() for x in outside)
    text = browser.find_element("css selector", "#panels .legend").text  # type: ignore[attr-defined]
    assert "limited" in text
