"""Regenerate the pictures of the examples and print their measured figures.

    python examples/make_pictures.py [--out examples/pictures] [--only NAME ...]

For each scenario example and the demo (``--only demo``): a run with the physics check, as
``actionframes run --render <example>.png --render <example>.gif --html <example>.html``
writes it: a strip of key frames labelled with their times (PyBullet's TinyRenderer, the
state of the physics at evenly spaced times), an animation of the whole run with the time and
the verdicts, and the self-contained HTML report. When matplotlib is installed (the ``plot``
extra), ``<example>_plot.png`` shows the task values and errors over time. For the two Fig. 7
reaches the fingertips' commanded world path is drawn into the frames.
Fig. 3 is ``fig3_effector_frame_invariance.py``'s own pictures. The figures printed are the
ones ``README.md`` quotes (see ``claims.py``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from importlib import resources  # noqa: E402

import claims  # noqa: E402

from actionframes.report import animation, render  # noqa: E402
from actionframes.report import html as html_report  # noqa: E402
from actionframes.run import runner  # noqa: E402
from actionframes.scenario import definition as scenario_module  # noqa: E402

FIG7_DISTANCES = [
    ("collisions", "distance:r_hand|obstacle", "hand–pole distance (physics)"),
    ("collisions", "distance:r_forearm|obstacle", "forearm–pole distance (physics)"),
]
#: per example: the (task, components) whose values are plotted, the tasks whose errors are
#: plotted, and validator series to add (validator, series name, label)
PLOTS = {
    "fig5_gaze_head_centred.toml": ([("gaze", "yz"), ("distance", "x")], ["gaze", "distance"], []),
    "gaze_tracking_moving_ball.toml": ([("gaze", "yz"), ("distance", "x")], ["gaze"], []),
    "fig6_hand_in_head_frame.toml": (
        [("hand_on_gaze", "yz"), ("hand_distance", "x"), ("pan", ["pan"])],
        ["hand_on_gaze", "pan"],
        [],
    ),
    "fig7_reach_effector_frame.toml": ([("reach", "xyz")], ["reach", "align"], FIG7_DISTANCES),
    "fig7_reach_object_frame.toml": ([("reach", "xyz")], ["reach", "align"], FIG7_DISTANCES),
    "bimanual_grasp_held_object.toml": ([("grasp", "xyz")], ["grasp", "fingers"], []),
}
PATHS = {"fig7_reach_effector_frame.toml": "hand_path", "fig7_reach_object_frame.toml": "hand_path"}
#: examples on real robots: key frames and the verdicts (no claims.py entry)
REAL_ROBOTS = ("g1_stand_and_reach.toml", "solo12_crouch_and_shift.toml")
#: The walks: pictured with their summary (planned and actual footsteps, CoP margin per phase).
WALKS = ("walk_forward.toml", "walk_turn_in_place.toml", "walk_sideways.toml", "g1_walk_forward.toml")


def project(points: np.ndarray, spec, width: int, height: int) -> np.ndarray:
    """World points (k, 3) to pixel coordinates (k, 2) for the camera of a [render] table."""
    from actionframes.physics import pybullet as pb

    client = pb.connect(pb.DIRECT)
    try:
        view = pb.computeViewMatrixFromYawPitchRoll(
            list(spec.target), spec.distance, spec.yaw, spec.pitch, 0.0, 2, physicsClientId=client
        )
        proj = pb.computeProjectionMatrixFOV(50.0, width / height, 0.05, 20.0, physicsClientId=client)
    finally:
        pb.disconnect(client)
    V = np.asarray(view).reshape(4, 4).T  # OpenGL matrices are column-major
    P = np.asarray(proj).reshape(4, 4).T
    h = np.c_[points, np.ones(len(points))] @ (P @ V).T
    ndc = h[:, :3] / h[:, 3:]
    return np.c_[(ndc[:, 0] + 1.0) * 0.5 * width, (1.0 - ndc[:, 1]) * 0.5 * height]


def draw_path(image: np.ndarray, pixels: np.ndarray, color=(20, 20, 20), radius: int = 1) -> np.ndarray:
    """Dots along a polyline of pixel coordinates (densified), on a copy of the image."""
    out = image.copy()
    h, w = out.shape[:2]
    pts = [pixels[0]]
    for a, b in zip(pixels[:-1], pixels[1:]):
        n = int(np.ceil(np.linalg.norm(b - a))) + 1
        pts.extend(a + (b - a) * s for s in np.linspace(0, 1, n)[1:])
    for x, y in pts:
        xi, yi = int(round(x)), int(round(y))
        out[max(0, yi - radius) : min(h, yi + radius + 1), max(0, xi - radius) : min(w, xi + radius + 1)] = color
    return out


def frames_with_paths(name: str, result) -> list[np.ndarray]:
    """The run's frames; for the Fig. 7 reaches, with the fingertips' world path so far drawn in."""
    images = list(result.images)
    path_task = PATHS.get(name)
    if not path_task:
        return images
    spec = result.scenario.render
    t, pts = claims.series(result, path_task)
    pix = project(pts, spec, spec.width, spec.height)
    return [
        draw_path(im, pix[t <= ft + 1e-9]) if np.any(t <= ft + 1e-9) else im
        for im, ft in zip(images, result.image_times)
    ]


def plot(name: str, result, path: Path) -> Path | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    values, errors, extra = PLOTS[name]
    ncols = 3 if extra else 2
    fig, axes = plt.subplots(1, ncols, figsize=(3.3 * ncols, 2.6), dpi=80, constrained_layout=True)
    a, b = axes[0], axes[1]
    for task, comps in values:
        t, v = claims.series(result, task)
        for k, c in enumerate(comps):
            a.plot(t, v[:, k], label=f"{task}.{c}")
    a.set(title="task values [m, rad]", xlabel="t [s]")
    for task in errors:
        t, e = claims.series(result, task, "error")
        b.semilogy(t, np.maximum(e, 1e-7), label=task)
    b.set(title="errors toward the goals", xlabel="t [s]")
    if extra:
        c = axes[2]
        for validator, key, label in extra:
            v = claims.verdicts(result)[validator]
            c.plot(v.series["t"], np.asarray(v.series[key]) * 1000, label=label)
        c.axhline(0.0, color="k", linewidth=0.8)
        c.set(title="physics: closest distance [mm]", xlabel="t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.title.set_fontsize(9)
    fig.savefig(path)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="Regenerate the examples' pictures and print their measured figures.")
    p.add_argument("--out", type=Path, default=HERE / "pictures", help="folder of the pictures (default: %(default)s)")
    p.add_argument("--only", nargs="*", metavar="NAME", help="only these examples (file names)")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    only = set(args.only or ())
    if not only or "fig3_effector_frame_invariance.py" in only:
        import fig3_effector_frame_invariance as fig3

        result = fig3.run()
        print("fig3_effector_frame_invariance.py")
        print(fig3.summary(result))
        for path in fig3.pictures(result, args.out):
            print(f"  picture: {path}")
    for name in claims.SCENARIOS:
        if only and name not in only:
            continue
        scenario = claims.load(name)
        result = claims.run(name, frames=animation.frame_count(scenario.simulation.duration))
        stem = Path(name).stem
        print(f"\n{name}: " + ", ".join(f"{v.name} {'pass' if v.passed else 'FAIL'}" for v in result.verdicts))
        for sentence in claims.sentences(name, claims.MEASURES[name](result)):
            print(f"  - {sentence}")
        write_run(args.out / stem, result, frames_with_paths(name, result))
        made = plot(name, result, args.out / f"{stem}_plot.png")
        if made:
            print(f"  picture: {made}")
    for name in REAL_ROBOTS + WALKS:
        if only and name not in only:
            continue
        scenario = claims.load(name)
        result = claims.run(name, frames=animation.frame_count(scenario.simulation.duration))
        print(f"\n{runner.summary(result)}")
        write_run(args.out / Path(name).stem, result, list(result.images))
    if not only or "demo" in only:
        demo = scenario_module.load(resources.files("actionframes") / "scenarios" / "demo.toml")
        result = runner.run(demo, frames=animation.frame_count(demo.simulation.duration))
        print("\ndemo: " + ", ".join(f"{v.name} {'pass' if v.passed else 'FAIL'}" for v in result.verdicts))
        write_run(args.out / "demo", result, list(result.images))
    return 0


def write_run(stem: Path, result, images: list[np.ndarray]) -> None:
    """``<stem>.png`` (key frames with their times), ``<stem>.gif`` and ``<stem>.html``, as
    ``actionframes run --render <stem>.png --render <stem>.gif --html <stem>.html`` writes them."""
    strip = animation.labelled_strip(images, result.image_times, result.scenario.render.frames)
    gif = animation.gif_bytes(images, result.image_times, result.verdicts)
    paths = [render.write_png(stem.with_suffix(".png"), strip), stem.with_suffix(".gif")]
    paths[1].write_bytes(gif)
    paths.append(
        html_report.write_html(stem.with_suffix(".html"), result, animation=gif, strip_png=render.png_bytes(strip))
    )
    for path in paths:
        print(f"  picture: {path} ({path.stat().st_size / 1000:.0f} kB)")


if __name__ == "__main__":
    sys.exit(main())
