"""The paper's claims as measured quantities, from a run of each example.

``tests/test_examples.py`` asserts them and ``make_pictures.py`` prints them (the figures
quoted in ``README.md``). Each ``measure_*`` function takes a
:class:`~actionframes.run.runner.RunResult` and returns a dict of named figures (SI units: m,
rad, s); :func:`sentences` turns them into one sentence per claim.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from actionframes.run import runner
from actionframes.scenario import definition as scenario

HERE = Path(__file__).resolve().parent

#: the scenario examples, by file name, with the function measuring their claims
SCENARIOS = (
    "fig5_gaze_head_centred.toml",
    "gaze_tracking_moving_ball.toml",
    "fig6_hand_in_head_frame.toml",
    "fig7_reach_effector_frame.toml",
    "fig7_reach_object_frame.toml",
    "bimanual_grasp_held_object.toml",
)


def load(name: str) -> scenario.Scenario:
    return scenario.load(HERE / name)


def run(name: str, *, frames: int | None = None) -> runner.RunResult:
    """Run an example with the physics check (and key frames when ``frames`` is given)."""
    return runner.run(load(name), frames=frames)


# -- reading a report --------------------------------------------------------------------------
def series(result: runner.RunResult, task: str, what: str = "value") -> tuple[np.ndarray, np.ndarray]:
    """(t (k,), the task's value (k, m) or error norm (k,)) from the report."""
    s = result.report["series"]["tasks"]
    return np.asarray(s["t"], dtype=float), np.asarray(s[f"{task}.{what}"], dtype=float)


def at(result: runner.RunResult, task: str, t: float) -> np.ndarray:
    """The task's value at the report sample nearest to ``t`` [s]."""
    ts, v = series(result, task)
    return v[int(np.argmin(np.abs(ts - t)))]


def verdicts(result: runner.RunResult) -> dict:
    return {v.name: v for v in result.verdicts}


def physics_value(result: runner.RunResult, task_spec: dict) -> np.ndarray:
    """A task's value in the final state of the physics (the report's ``final_q``)."""
    from actionframes import registry

    robot, _ = scenario.build_robot(result.scenario)
    final = result.report["final_q"]
    q = np.array([final[n] for n in robot.joint_names])
    params = dict(task_spec)
    task = registry.load_task(params.pop("type"))(robot, **params)
    return np.asarray(task.value(robot.kinematics(q)))


def path_bend(points: np.ndarray) -> float:
    """Largest distance of a path (k, 3) from the straight segment between its ends [m]."""
    a, b = points[0], points[-1]
    d = b - a
    s = np.clip((points - a) @ d / (d @ d), 0.0, 1.0)
    return float(np.linalg.norm(points - (a + s[:, None] * d), axis=1).max())


# -- the claims ----------------------------------------------------------------------------------
def measure_fig5(r: runner.RunResult) -> dict:
    t, err = series(r, "gaze", "error")
    x = lambda tt: float(at(r, "distance", tt)[0])  # noqa: E731
    yz = physics_value(r, {"type": "position", "effector": "ball", "reference": "gaze", "components": "yz"})
    return {
        "on_axis": float(err[t >= 1.0].max()),  # the ball's (y, z) in the gaze frame once found [m]
        "on_axis_physics": float(np.linalg.norm(yz)),
        "x_start": x(0.0),
        "x_free": x(1.5),
        "x_near": x(3.0),
        "x_far": x(4.5),
        "near_error": abs(x(3.0) - 0.34),
        "far_error": abs(x(4.5) - 0.60),
    }


def measure_tracking(r: runner.RunResult) -> dict:
    t, err = series(r, "gaze", "error")
    _, dist = series(r, "distance")
    moving = (t > 1.0) & (t <= 4.0)
    peak = float(err[moving].max())
    yz = physics_value(r, {"type": "position", "effector": "ball", "reference": "gaze", "components": "yz"})
    return {
        "peak": peak,  # the ball's largest distance from the gaze axis while it moves [m]
        "mean": float(err[moving].mean()),
        "peak_angle": math.atan2(peak, float(dist[moving].min())),  # [rad]
        "after": float(err[t >= 4.3].max()),  # once it stops
        "on_axis_physics": float(np.linalg.norm(yz)),
        "distance_min": float(dist[:, 0].min()),
        "distance_max": float(dist[:, 0].max()),
    }


def measure_fig6(r: runner.RunResult) -> dict:
    t, err = series(r, "hand_on_gaze", "error")
    d = lambda tt: float(at(r, "hand_distance", tt)[0])  # noqa: E731
    pan = lambda tt: float(at(r, "pan", tt)[0])  # noqa: E731
    yz = physics_value(r, {"type": "position", "effector": "r_hand_tip", "reference": "gaze", "components": "yz"})
    return {
        "on_axis": float(err[t >= 1.5].max()),  # the fingertips' (y, z) in the gaze frame once there [m]
        "on_axis_physics": float(np.linalg.norm(yz)),
        "pan_free": pan(2.0),
        "pan_right": pan(3.5),
        "pan_left": pan(5.0),
        "distance_free": d(2.0),
        "distance_right": d(3.5),
        "distance_left": d(5.0),
    }


def _obstacle(r: runner.RunResult) -> dict:
    c = verdicts(r)["collisions"]
    dist = c.figures["min_distances"]
    contacts = [e for e in c.events if "obstacle" in e["bodies"]]
    _, path = series(r, "hand_path")
    _, reach = series(r, "reach", "error")
    return {
        "hand_distance": float(dist["r_hand|obstacle"]),  # physics: closest approach [m] (< 0: penetration)
        "forearm_distance": float(dist["r_forearm|obstacle"]),
        "contacts": [tuple(e["bodies"]) for e in contacts],
        "first_contact": min((e["first_time"] for e in contacts), default=None),
        "bend": path_bend(path),  # the commanded world path of the fingertips off a straight line [m]
        "reach_error": float(reach[-1]),
    }


def measure_fig7_effector(r: runner.RunResult) -> dict:
    return _obstacle(r)


def measure_fig7_object(r: runner.RunResult) -> dict:
    out = _obstacle(r)
    b = verdicts(r)["balance"].figures
    fails = [x for x in (b["cop_margin_failed_at"], b["com_margin_failed_at"]) if x is not None]
    out["fell"] = bool(b["fell"])
    out["balance_failed_at"] = min(fails) if fails else None
    return out


def measure_bimanual(r: runner.RunResult) -> dict:
    _, grasp = series(r, "grasp", "error")
    _, fingers = series(r, "fingers", "error")
    _, left = series(r, "left_hand")
    _, right = series(r, "right_hand")
    g = physics_value(r, {"type": "position", "effector": "r_hand_tip", "reference": "box"})
    return {
        "grasp_error": float(grasp[-1]),  # [m]
        "fingers_error": float(fingers[-1]),  # [rad]
        "grasp_error_physics": float(np.linalg.norm(g - (0.0, -0.03, 0.0))),
        "left_moved": float(np.linalg.norm(left[-1] - left[0])),  # the box's hand [m]
        "left_moved_max": float(np.linalg.norm(left - left[0], axis=1).max()),
        "right_moved": float(np.linalg.norm(right[-1] - right[0])),
    }


MEASURES = {
    "fig5_gaze_head_centred.toml": measure_fig5,
    "gaze_tracking_moving_ball.toml": measure_tracking,
    "fig6_hand_in_head_frame.toml": measure_fig6,
    "fig7_reach_effector_frame.toml": measure_fig7_effector,
    "fig7_reach_object_frame.toml": measure_fig7_object,
    "bimanual_grasp_held_object.toml": measure_bimanual,
}


def mm(x: float) -> str:
    """A length for a sentence: millimetres, or micrometres below 0.1 mm."""
    if abs(x) < 1e-6:
        return "< 1 µm"
    return f"{x * 1e6:.0f} µm" if abs(x) < 1e-4 else f"{x * 1000:.1f} mm"


def sentences(name: str, f: dict) -> list[str]:
    """One sentence per claim, with its measured figure."""
    if name == "fig5_gaze_head_centred.toml":
        return [
            f"With only y and z of the ball in head coordinates controlled, the ball stays on the gaze axis "
            f"(at most {mm(f['on_axis'])} off it once found; {mm(f['on_axis_physics'])} in the physics' final state).",
            f"Left free, the distance along the gaze is not held: it goes from {f['x_start']:.3f} m to "
            f"{f['x_free']:.3f} m as the body moves.",
            f"Controlled, it goes nearer and farther: {f['x_near']:.3f} m and {f['x_far']:.3f} m "
            f"(targets 0.34 and 0.60 m).",
        ]
    if name == "gaze_tracking_moving_ball.toml":
        return [
            f"While the ball circles at 0.21 m/s, updated at 20 Hz, the gaze follows it within {mm(f['peak'])} "
            f"({math.degrees(f['peak_angle']):.1f}°; mean {mm(f['mean'])}); once it stops, the error is "
            f"{mm(f['after'])}.",
        ]
    if name == "fig6_hand_in_head_frame.toml":
        return [
            f"The fingertips stay on the gaze axis (at most {mm(f['on_axis'])} off it; "
            f"{mm(f['on_axis_physics'])} in the physics' final state) while the head's pan goes "
            f"{f['pan_free']:.2f} (free) → {f['pan_right']:.2f} → {f['pan_left']:.2f} rad.",
            f"The uncontrolled distance of the hand along the gaze is used: {f['distance_free']:.2f}, "
            f"{f['distance_right']:.2f} and {f['distance_left']:.2f} m.",
        ]
    if name == "fig7_reach_effector_frame.toml":
        return [
            f"Controlled in the hand's frame, the reach stays clear of the pole: closest approach "
            f"{mm(f['hand_distance'])} (hand) and {mm(f['forearm_distance'])} (forearm) in physics; the "
            f"fingertips' world path bends {mm(f['bend'])} off the straight line.",
        ]
    if name == "fig7_reach_object_frame.toml":
        return [
            f"Controlled in the target's frame, the path is straight (bend {mm(f['bend'])}) and runs into the "
            f"pole: PyBullet reports the hand–pole contact from t = {f['first_contact']:.2f} s "
            f"(penetration {mm(-f['hand_distance'])}); the push tips the robot onto its heels from "
            f"t = {f['balance_failed_at']:.2f} s, but it does not fall.",
        ]
    if name == "bimanual_grasp_held_object.toml":
        return [
            f"Through the coupled chain of both arms the right fingertips reach the box held in the left hand "
            f"to {mm(f['grasp_error'])} ({mm(f['grasp_error_physics'])} in the physics' final state), while the "
            f"left hand moves the box by {f['left_moved'] * 100:.1f} cm and the right hand travels "
            f"{f['right_moved'] * 100:.1f} cm.",
        ]
    raise KeyError(name)
