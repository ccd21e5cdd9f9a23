"""``--render`` animations and ``--html`` reports, the report opened in headless Chromium.

The browser test needs Debian's ``chromium``; it is skipped only on a machine without it
and without ``CI`` set (``.ci/run`` installs it).
"""

from __future__ import annotations

import io
import os
import re
import shutil
import subprocess
import textwrap

import numpy as np
import pytest
from PIL import Image

from actionframes import cli
from actionframes.report import html as html_report

# The robot stands limp for 0.6 s: it falls (balance and collisions fail); tracking is
# judged so loosely that it passes.
LIMP = """
[robot]
name = "humanoid"

[simulation]
duration = 0.6
control_rate = 240
physics_rate = 240
motors = false

[[objects]]
name = "ball"
shape = "sphere"
radius = 0.04
position = [0.35, -0.2, 1.0]
free = true

[[tasks]]
name = "look"
type = "position"
effector = "ball"
reference = "gaze"
components = "yz"

[[tasks]]
name = "hand_path"
type = "position"
effector = "r_hand_tip"
activation = 0.0

[validators]
balance = true
collisions = true
tracking = { max_joint_error = 100.0, max_base_error = 100.0, max_base_rotation = 100.0 }
"""


def hex_rgb(colour: str) -> np.ndarray:
    return np.array([int(colour[k : k + 2], 16) for k in (1, 3, 5)])


def pixels_like(image: np.ndarray, colour: str, tol: int = 4) -> int:
    return int(np.all(np.abs(image.astype(int) - hex_rgb(colour)) <= tol, axis=2).sum())


@pytest.fixture(scope="module")
def limp_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("limp")
    scenario = folder / "limp.toml"
    scenario.write_text(textwrap.dedent(LIMP), encoding="utf-8")
    outputs = {"html": folder / "limp.html", "gif": folder / "limp.gif", "png": folder / "limp.png"}
    argv = [
        "run",
        str(scenario),
        "--html",
        str(outputs["html"]),
        "--render",
        str(outputs["gif"]),
        "--render",
        str(outputs["png"]),
        "--frames",
        "3",
    ]
    code = cli.main(argv)
    return code, outputs


def test_render_and_html_write_the_animation_strip_and_report(limp_run, capsys):
    code, outputs = limp_run
    assert code == 1  # the limp robot fails its checks
    with Image.open(outputs["gif"]) as gif:
        assert gif.n_frames == 7  # 0.6 s at 10 frames per second, both ends
    with Image.open(outputs["png"]) as strip:
        assert strip.format == "PNG" and strip.size == (3 * 480 + 2 * 4, 360)
    page = outputs["html"].read_text(encoding="utf-8")
    assert "<title>actionframes report: limp.toml</title>" in page
    assert re.search(r'src="data:image/gif;base64,R0lGOD', page)  # the animation, inlined
    assert "http://" not in page.replace('xmlns="http://www.w3.org/2000/svg"', "") and "https://" not in page
    assert "recorded only (not controlled)" in page
    table = page.split('<table id="verdicts">')[1].split("</table>")[0]
    assert table.count('class="fail"') == 3 and table.count('class="pass"') == 1  # balance, collisions, goals
    goals = page.split('<table id="goals">')[1].split("</table>")[0]  # the limp robot's gaze missed
    assert "<td>look</td>" in goals and 'class="fail">MISSED' in goals and "physics" in goals
    assert len(page.encode()) < 600_000


def test_run_summary_marks_record_only_tasks(tmp_path, capsys):
    scenario = tmp_path / "limp.toml"
    scenario.write_text(textwrap.dedent(LIMP), encoding="utf-8")
    cli.main(["run", str(scenario), "--no-physics"])
    out = capsys.readouterr().out
    assert "recorded only (not controlled): hand_path" in out
    assert "hand_path 0." not in out  # not listed among the task errors


def test_render_names_an_unknown_picture_type(tmp_path, capsys):
    scenario = tmp_path / "limp.toml"
    scenario.write_text(textwrap.dedent(LIMP), encoding="utf-8")
    assert cli.main(["run", str(scenario), "--render", str(tmp_path / "out.jpg")]) == 2
    err = capsys.readouterr().err
    assert "out.jpg" in err and ".png" in err and ".gif" in err


def test_svg_plot_draws_each_series_with_a_legend():
    svg = html_report.svg_plot(
        {"a": ([0, 1, 2], [1.0, 0.1, 0.01]), "b": ([0, 1], [float("nan"), 1.0])}, title="errors", ylabel="[m]", log=True
    )
    assert svg.count("<polyline") == 2 and ">a</text>" in svg and ">b</text>" in svg
    assert html_report.svg_plot({"empty": ([], [])}, title="x", ylabel="y") == ""


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def browser(*args: str, profile) -> subprocess.CompletedProcess:
    return subprocess.run(
        [
            chromium(),
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            f"--user-data-dir={profile}",
            *args,
        ],
        capture_output=True,
        timeout=120,
        check=False,
    )


@pytest.mark.skipif(
    chromium() is None and not os.environ.get("CI"), reason="chromium is not installed (CI installs it)"
)
def test_the_report_opens_offline_in_headless_chromium(limp_run, tmp_path):
    assert chromium() is not None, "CI is set but chromium is missing: .ci/run installs it"
    _, outputs = limp_run
    url = outputs["html"].as_uri()
    dom = browser("--dump-dom", url, profile=tmp_path / "profile-dom")
    assert dom.returncode == 0, dom.stderr.decode(errors="replace")[-2000:]
    assert "<title>actionframes report: limp.toml</title>" in dom.stdout.decode()
    shot = tmp_path / "shot.png"
    run = browser("--window-size=1100,1900", f"--screenshot={shot}", url, profile=tmp_path / "profile-shot")
    assert run.returncode == 0 and shot.is_file(), run.stderr.decode(errors="replace")[-2000:]
    image = np.asarray(Image.open(io.BytesIO(shot.read_bytes())).convert("RGB"))
    # The verdict table: one green pass cell, two red FAIL cells, and the overall red banner.
    assert pixels_like(image, html_report.PASS_BG) > 800
    assert pixels_like(image, html_report.FAIL_BG) > 3 * 800
    # The plots' curves (the palette's first two colours) and the animation's robot and target.
    assert pixels_like(image, html_report.PALETTE[0], tol=10) > 100
    assert pixels_like(image, html_report.PALETTE[1], tol=10) > 100
    target = (image[:, :, 1] > 140) & (image[:, :, 0] < 80) & (image[:, :, 2] < 110)  # the green ball
    assert target.sum() > 50
    rows = np.nonzero(np.any(image < 250, axis=(1, 2)))[0]
    assert rows.max() > 900  # the page is laid out down to its plots, not a blank or error page
