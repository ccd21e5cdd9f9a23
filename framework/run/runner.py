"""Run a scenario: the controller at the control rate, PyBullet in between, the validators,
and a JSON-ready report.

One control tick: apply the scheduled targets and object moves that are due, step the
controller by 1/control_rate, send its q (and q̇ as velocity feed-forward) to the motors,
step the physics ``physics_rate / control_rate`` times; every ``validate_every`` ticks the
validators take a sample. The simulation starts from the controller's initial state.

The report's ``series.tasks`` holds, at the report rate, each task's value x
(``<task>.value``) and the norm of its error toward its goal (``<task>.error``) at the
configuration each tick started from.

The ``goals`` check is the runner's own: it knows every task's schedule, so it judges each
controlled task at its deadlines (see :mod:`actionframes.physics.validators.goals`), on
PyBullet's state with physics and on the controller's without.

The report holds no wall-clock figures, so the same scenario gives the same report twice
(PyBullet is deterministic in a fresh DIRECT client).
"""

from __future__ import annotations

import hashlib
import math
import platform
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from actionframes._jit.cache import compile_seconds, compiled_note
from actionframes.errors import ActionFramesError, ConfigurationError, ScenarioError
from actionframes.report.figures import fmt, key_figures, physics_model_lines, record_only_tasks
from actionframes.scenario.definition import Built, Scenario, build

#: Distributions whose versions the report records.
VERSIONED = ("actionframes", "numpy", "scipy", "pybullet", "numba", "ruckig")


@dataclass
class RunResult:
    """The outcome of a run.

    Attributes:
        scenario: the scenario that ran.
        verdicts: the validators' verdicts, in the order of ``VALIDATOR_NAMES`` (without
            physics only ``goals``, judged on the controller's state).
        report: the JSON-ready report.
        physics: whether the physics ran.
        wall_time: [s] of the control loop (controller, physics, validators, pictures)
            after its first tick, not in the report; simulated_time: [s] of those ticks.
            The first tick is left out because it loads the compiled kernels (and, the
            first time after installing, compiles them: seconds, not the loop's speed).
        images: the key frames taken when rendering was asked for; image_times: their times [s].
    """

    scenario: Scenario
    verdicts: list
    report: dict[str, Any]
    physics: bool
    wall_time: float
    simulated_time: float
    images: list = field(default_factory=list)
    image_times: list = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """True when at least one verdict was given and every verdict passed (nothing
        checked is not a pass)."""
        return bool(self.verdicts) and all(v.passed for v in self.verdicts)

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall time; NaN when the run was too short to time (one tick)."""
        return self.simulated_time / self.wall_time if self.wall_time > 0 else math.nan


def versions() -> dict[str, str]:
    """Versions of Python and of the packages a report depends on."""
    out = {"python": platform.python_version()}
    for name in VERSIONED:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def jsonable(value: Any) -> Any:
    """Plain JSON data: arrays as lists, non-finite floats as strings ("inf", "nan")."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
    if isinstance(value, np.ndarray):
        return [jsonable(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    return repr(value)


def _events(built: Built) -> list[tuple[float, int, str, str, Any]]:
    """Scheduled targets and object moves: (time, order, kind, name, payload), sorted."""
    out = []
    order = 0
    for name, (_, schedule) in built.tasks.items():
        for w in schedule:
            out.append((w.time, order, "target", name, w))
            order += 1
    for obj in built.scenario.objects:
        for m in obj.schedule:
            out.append((m.time, order, "object", obj.name, m))
            order += 1
    return sorted(out, key=lambda e: (e[0], e[1]))


def _make_validators(scenario: Scenario, sim, physics: bool, walk=None) -> list:
    """The enabled validators, started: the physics ones with physics, ``goals`` always; with
    a walk, balance judges the support the gait means to have."""
    from actionframes.physics.validators import validator_class
    from actionframes.scenario.definition import VALIDATOR_NAMES

    out = []
    for name in VALIDATOR_NAMES:
        if name not in scenario.validators or (not physics and name != "goals"):
            continue
        params = scenario.validators[name]
        if name == "balance" and walk is not None:  # judge the support the gait means to have
            params = {**params, "schedule": walk.schedule()}
        try:
            v = validator_class(name)(**params)
            v.start(sim if physics else None)  # type: ignore[arg-type]  # (goals judges the controller alone)
        except TypeError as exc:
            raise ScenarioError(f"{scenario.label}: [validators] {name}: {exc}") from None
        except ActionFramesError as exc:
            message = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
            raise ScenarioError(f"{scenario.label}: [validators] {name}: {message}") from None
        out.append(v)
    return out


def _downsample(series: Mapping[str, np.ndarray], rate: float) -> dict[str, list]:
    t = series.get("t")
    if t is None or len(t) < 2:
        return {k: jsonable(np.asarray(v)) for k, v in series.items()}
    dt = float(np.median(np.diff(t)))
    stride = max(1, int(round(1.0 / (rate * dt)))) if dt > 0 else 1
    idx = np.arange(0, len(t), stride)
    if idx[-1] != len(t) - 1:
        idx = np.append(idx, len(t) - 1)
    return {k: jsonable(np.round(np.asarray(v, dtype=float)[idx], 9)) for k, v in series.items()}


def run(
    scenario: Scenario,
    *,
    physics: bool = True,
    progress: Callable[[float], None] | None = None,
    frames: int | None = None,
) -> RunResult:
    """Run a scenario and judge it.

    Args:
        scenario: a loaded scenario (:func:`actionframes.scenario.definition.load`).
        physics: False runs the controller alone (only the goals check, on the controller's
            state; pictures show the commanded q).
        progress: called with the fraction done (0 … 1) now and then.
        frames: how many key frames to take (default none; ``scenario.render`` sets the camera).

    Raises:
        ScenarioError: the scenario cannot be built (see :func:`actionframes.scenario.definition.build`).
    """
    from actionframes.physics import Gains, Simulation
    from actionframes.run.goal_watch import GoalWatch

    sim_spec = scenario.simulation
    built = build(scenario)
    controller = built.controller
    sim = None
    images: list = []
    try:
        if physics or frames:
            sim = Simulation(
                built.robot,
                time_step=1.0 / sim_spec.physics_rate,
                solver_iterations=sim_spec.solver_iterations,
                solver_residual=sim_spec.solver_residual,
                gains=Gains(sim_spec.gain, sim_spec.velocity_gain),
                gravity=sim_spec.gravity,
                friction=sim_spec.friction,
                self_collision=sim_spec.self_collision,
                inertia=sim_spec.inertia,
                visuals=bool(frames),
            )
            sim.reset(built.q0)
        validators = _make_validators(scenario, sim, physics, built.walk)
        goals = next((v for v in validators if v.name == "goals"), None)
        watch = GoalWatch(scenario, built, goals, 1.0 / sim_spec.control_rate) if goals is not None else None
        if physics and sim is not None and not sim_spec.motors:  # physics implies a simulation
            sim.disable_motors()
        dt = 1.0 / sim_spec.control_rate
        ticks = sim_spec.ticks
        substeps = sim_spec.substeps
        every = sim_spec.validate_every
        events = _events(built)
        next_event = 0
        report_every = max(1, int(round(sim_spec.control_rate / scenario.report_rate)))
        frame_ticks: list[int] = []
        if frames:
            frame_ticks = sorted({int(round(x)) for x in np.linspace(0, ticks, frames)}) if frames > 1 else [ticks]
        task_t: list[float] = []
        task_err: dict[str, list[float]] = {name: [] for name in built.tasks}
        task_val: dict[str, list] = {name: [] for name in built.tasks}
        q = built.q0
        last_progress = -1.0
        image_times: list[float] = []
        if 0 in frame_ticks:
            images.append(_picture(sim, scenario, q, physics))
            image_times.append(0.0)
        result = None
        start = None
        for tick in range(ticks):
            if tick == 1:
                start = time.perf_counter()
            t = tick * dt
            while next_event < len(events) and events[next_event][0] <= t + 1e-9:
                _apply_event(scenario, controller, events[next_event])
                if watch is not None and events[next_event][2] == "target":
                    watch.moved(events[next_event], t, controller)
                next_event += 1
            try:
                result = controller.step(dt)
            except ConfigurationError as exc:  # NaN or inf from finite but extreme input
                raise ScenarioError(
                    f"{scenario.label}: the controller diverged at {t:g} s ({exc}); look for a target, "
                    "gain or alpha far too large"
                ) from None
            q = result.q
            if physics and sim is not None:
                sim.command(q, result.qd if sim_spec.velocity_feedforward else None)
                sim.step(substeps)
                if (tick + 1) % every == 0 or tick + 1 == ticks:
                    for v in validators:
                        v.update(sim, sim.t)
            if watch is not None:
                watch.after_tick(tick, tick + 1 == ticks, controller, sim if physics else None)
            if tick == 0 or (tick + 1) % report_every == 0 or tick + 1 == ticks:
                task_t.append(tick * dt)  # goal errors are those of the q the tick started from
                goal_errors = result.goal_errors  # computed on access: once
                for name in task_err:
                    e = goal_errors.get(name)
                    task_err[name].append(float(np.linalg.norm(e)) if e is not None else math.nan)
                    task_val[name].append(result.values[name])
            if tick + 1 in frame_ticks:
                images.append(_picture(sim, scenario, q, physics))
                image_times.append((tick + 1) * dt)
            if progress is not None:
                fraction = (tick + 1) / ticks
                if fraction - last_progress >= 0.01 or tick + 1 == ticks:
                    progress(fraction)
                    last_progress = fraction
        wall = time.perf_counter() - start if start is not None else 0.0
        verdicts = [v.verdict() for v in validators]
        final_q = sim.state().q if physics and sim is not None else q
        physics_model = _physics_model(sim)
    finally:
        if sim is not None:
            sim.close()
    report = _report(scenario, built, verdicts, physics, task_t, task_err, task_val, final_q, result)
    report["simulation"].update(physics_model)
    return RunResult(
        scenario, verdicts, report, physics, wall, (sim_spec.ticks - 1) / sim_spec.control_rate, images, image_times
    )


def _apply_event(scenario: Scenario, controller, event) -> None:
    """One scheduled target or object move; an error names the file, the table and the time."""
    time_, _, kind, name, payload = event
    try:
        if kind == "target":  # the activation first: a task blended in restarts from its value
            if payload.activation is not None:
                controller.set_activation(name, payload.activation, duration=payload.duration or 0.0)
            if payload.target is not None:
                controller.set_target(name, np.array(payload.target), duration=payload.duration)
        else:
            controller.set_object_pose(name, np.array(payload.position), np.array(payload.rpy))
    except ActionFramesError as exc:
        specs = scenario.tasks if kind == "target" else scenario.objects
        where = next((s.where for s in specs if s.name == name), repr(name))
        message = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
        raise ScenarioError(f"{scenario.label}: {where} key 'schedule': the entry at {time_:g} s: {message}") from None


def _picture(sim, scenario: Scenario, q, physics: bool):
    from actionframes.report.camera import scenario_picture

    if not physics:
        sim.reset(q)
    return scenario_picture(sim, scenario)


def _physics_model(sim) -> dict:
    """What the simulated robot differs in from the described one, and what PyBullet said."""
    if sim is None:
        return {}
    return {
        "inertia_repairs": [
            {
                "link": r.link,
                "reason": r.reason,
                "mass": r.mass,
                "moments": list(r.moments),
                "repaired": list(r.repaired),
                "source": r.source,
            }
            for r in sim.inertia_repairs
        ],
        "damping_caps": [
            {"joint": d.joint, "damping": d.damping, "inertia": d.inertia, "capped": d.capped} for d in sim.damping_caps
        ],
        "range_overlaps": [
            {"links": list(o.links), "depth": o.depth, "at": dict(o.at), "note": str(o)} for o in sim.range_overlaps
        ],
        "pybullet_messages": list(sim.pybullet_messages),
    }


def _report(
    scenario: Scenario, built: Built, verdicts, physics: bool, task_t, task_err, task_val, final_q, result
) -> dict:
    rate = scenario.report_rate
    tasks = {}
    for name, errors in task_err.items():
        e = np.asarray(errors, dtype=float)
        finite = e[np.isfinite(e)]
        tasks[name] = {
            "type": next(s.type for s in scenario.tasks if s.name == name),
            "dim": int(built.tasks[name][0].dim),
            "initial_error": jsonable(e[0]) if e.size else None,
            "final_error": jsonable(e[-1]) if e.size else None,
            "max_error": jsonable(finite.max()) if finite.size else None,
            "final_error_components": jsonable(np.asarray(result.goal_errors.get(name, []), dtype=float))
            if result is not None
            else None,
        }
    return {
        "scenario": {
            "file": scenario.label,
            "sha256": hashlib.sha256(scenario.text.encode("utf-8")).hexdigest(),
            "content": jsonable(scenario.data),
        },
        "versions": versions(),
        "physics": physics,
        "robot": {"name": built.robot.name, "dof": int(built.robot.dof), "mass": round(float(built.robot.mass), 9)},
        "simulation": {
            "duration": scenario.simulation.duration,
            "control_rate": scenario.simulation.control_rate,
            "physics_rate": scenario.simulation.physics_rate,
            "validation_rate": scenario.simulation.control_rate / scenario.simulation.validate_every,
            "position_gain": scenario.simulation.gain,
            "velocity_gain": scenario.simulation.velocity_gain,
            "solver_iterations": scenario.simulation.solver_iterations,
            "solver_residual": scenario.simulation.solver_residual,
        },
        "passed": (bool(verdicts) and all(v.passed for v in verdicts)) if physics or verdicts else None,
        "verdicts": [
            {
                "name": v.name,
                "passed": v.passed,
                "failures": list(v.failures),
                "figures": jsonable(v.figures),
                "events": jsonable(list(v.events)),
            }
            for v in verdicts
        ],
        "tasks": tasks,
        "series": {
            "tasks": {
                "t": jsonable(np.round(np.asarray(task_t), 9)),
                **{f"{name}.error": jsonable(np.round(np.asarray(e, dtype=float), 9)) for name, e in task_err.items()},
                **{f"{name}.value": jsonable(np.round(np.asarray(v, dtype=float), 9)) for name, v in task_val.items()},
            },
            **{v.name: _downsample(v.series, rate) for v in verdicts},
        },
        "final_q": {n: round(float(x), 9) for n, x in zip(built.robot.joint_names, final_q)},
    }


__all__ = ["run", "RunResult", "versions", "jsonable"]


# ----------------------------------------------------------------------------------------
# the command line's side: progress bar, summary table, files
# ----------------------------------------------------------------------------------------
class ProgressBar:
    """Progress on a stream: a one-line bar with the time left on a terminal, a plain line
    every 10 % elsewhere (a log file, CI), so a long run is never silent."""

    def __init__(self, stream: TextIO, label: str, width: int = 30, step: float = 0.1) -> None:
        self.stream = stream
        self.label = label
        self.width = width
        self.step = step
        self.terminal = bool(getattr(stream, "isatty", lambda: False)())
        self.started = time.perf_counter()
        self._next_line = step
        self._compiled = compile_seconds()  # compiling is not running: the estimates leave it out
        self._first: tuple[float, float] | None = None  # (fraction, running time) at the first call

    def _left(self, fraction: float, running: float) -> str:
        """The time left at the rate since the first call (the first tick loads the kernels)."""
        if self._first is None or fraction >= 1 or fraction <= self._first[0]:
            return ""
        f0, t0 = self._first
        return f", {(running - t0) * (1 - fraction) / (fraction - f0):.0f} s left"

    def __call__(self, fraction: float) -> None:
        elapsed = time.perf_counter() - self.started
        compiled = compile_seconds() - self._compiled
        if compiled > 0 and self._first is None:  # the kernels compiled before the first tick ended
            self.stream.write(
                ("\r" if self.terminal else "") + compiled_note(compiled) + ("\033[K\n" if self.terminal else "\n")
            )
        running = elapsed - compiled
        left = self._left(fraction, running)
        if self._first is None:
            self._first = (fraction, running)
        if not self.terminal:
            if fraction + 1e-12 >= self._next_line:
                while self._next_line <= fraction + 1e-12:
                    self._next_line += self.step
                self.stream.write(f"{self.label}: {fraction * 100:3.0f}% after {elapsed:.1f} s{left}\n")
                self.stream.flush()
            return
        filled = int(round(fraction * self.width))
        text = (
            f"\r{self.label} [{'#' * filled}{'.' * (self.width - filled)}] {fraction * 100:5.1f}% "
            f"{elapsed:5.1f} s{left}   "
        )
        self.stream.write(text)
        if fraction >= 1.0:
            self.stream.write("\r" + " " * len(text) + "\r")
        self.stream.flush()


def summary(result: RunResult) -> str:
    """The verdict table, the failures and the tasks' final errors, as text."""
    s = result.scenario
    sim = s.simulation
    lines = [
        f"{s.label}: {s.robot.name or s.robot.urdf}, {sim.duration:g} s, control {sim.control_rate:g} Hz, "
        f"physics {sim.physics_rate:g} Hz"
        + ("" if result.physics else " (physics off)")
        + (f", {result.real_time_factor:.2f}× real time" if math.isfinite(result.real_time_factor) else "")
    ]
    if result.verdicts:
        width = max(len(v.name) for v in result.verdicts)
        lines.append("")
        lines.append(f"  {'check':<{width}}  verdict  figures")
        for v in result.verdicts:
            lines.append(f"  {v.name:<{width}}  {'pass' if v.passed else 'FAIL':<7}  {key_figures(v)}")
        gait = next((v.figures["gait"] for v in result.verdicts if v.name == "balance" and "gait" in v.figures), None)
        if gait is not None:
            from actionframes.walking.report_text import gait_lines

            lines.append("")
            lines.extend(gait_lines(gait))
        failures = [(v.name, f) for v in result.verdicts for f in v.failures]
        if failures:
            lines.append("")
            for name, f in failures[:12]:
                lines.append(f"  {name}: {f}")
            if len(failures) > 12:
                lines.append(f"  ... and {len(failures) - 12} more (see the report)")
    recorded = record_only_tasks(s)
    tasks = {n: t for n, t in result.report["tasks"].items() if n not in recorded}
    if tasks:
        lines.append("")
        lines.append(
            "  task errors (final / largest): "
            + ", ".join(
                f"{n} {fmt(t['final_error'], '', 1, 4)} / {fmt(t['max_error'], '', 1, 4)}" for n, t in tasks.items()
            )
        )
    if recorded:
        names = ", ".join(n for n in result.report["tasks"] if n in recorded)
        lines.append(f"  recorded only (not controlled): {names}")
    notes = physics_model_lines(result.report)
    if notes:
        lines.append("")
        lines.extend(f"  {line}" for line in notes)
    lines.append("")
    if not result.physics and not result.verdicts:
        lines.append("no physics: nothing checked")
    elif not result.verdicts:
        lines.append("no checks ran: every validator is off in [validators], so nothing was verified")
    else:
        lines.append(
            (
                "all checks pass"
                if result.passed
                else f"{sum(not v.passed for v in result.verdicts)} of {len(result.verdicts)} check(s) failed"
            )
            + ("" if result.physics else " (no physics: only the goals, on the controller's state)")
        )
    return "\n".join(lines)


def check_outputs(inputs: Iterable[str | Path], **outputs: str | Path | Sequence[str | Path] | None) -> None:
    """Refuse, before anything runs, output paths that cannot be written or that would
    overwrite an input or one another.

    Args:
        inputs: the files read (a scenario), which no output may replace.
        outputs: option name (``report``, ``render``, ...) → a path, a list of paths, or None.

    Raises:
        OutputError: see :func:`actionframes.report.outputs.check_output`; also two options
            naming one file, or an output naming an input.
    """
    from pathlib import Path

    from actionframes.report.outputs import OutputError, check_output

    seen: dict[Path, str] = {Path(p).resolve(): "the scenario" for p in inputs}
    for name, value in outputs.items():
        option = f"--{name.replace('_', '-')}"
        targets: list[str | Path] = (
            [] if value is None else list(value) if isinstance(value, (list, tuple)) else [value]  # type: ignore[list-item]
        )
        for target in targets:
            check_output(target, option)
            key = Path(target).resolve()
            if key in seen:
                raise OutputError(f"{option} {str(target)!r}: is also {seen[key]}; give another file name")
            seen[key] = option


def run_file(
    path: str | Path,
    *,
    report: str | Path | None = None,
    render: str | Path | Sequence[str | Path] | None = None,
    physics: bool = True,
    frames: int | None = None,
    out: TextIO | None = None,
    err: TextIO | None = None,
    html: str | Path | None = None,
) -> int:
    """What ``actionframes run`` does; returns the exit status (0 every check passed,
    1 a check failed or, with physics, no check ran; without physics only the goals
    check runs, on the controller's state).

    The output paths are checked before the run; the files are written atomically after it.

    Args:
        render: a picture path or a list of them: ``.png`` the key-frame strip (``frames`` or
            ``[render] frames`` of them), ``.gif`` the animation of the whole run.
        html: the path of the self-contained HTML report (verdicts, plots, animation).

    Raises:
        ScenarioError: bad input (the caller maps it to exit status 2).
        OutputError: an output path cannot be written (exit status 2 too).
    """
    import json
    import sys

    from actionframes._jit.cache import note_compilation
    from actionframes.report import animation
    from actionframes.report import render as rendering
    from actionframes.report.outputs import write_atomic
    from actionframes.scenario.definition import load

    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    pictures = [] if render is None else [render] if isinstance(render, (str, Path)) else list(render)
    check_outputs([path], report=report, render=pictures, html=html)
    for picture in pictures:
        if Path(picture).suffix.lower() not in (".png", ".gif"):
            raise ScenarioError(
                f"--render {str(picture)!r}: unknown picture type {Path(picture).suffix or '(none)'!r} "
                "(valid: .png for the key frames, .gif for the animation)"
            )
    scenario = load(path)
    n_keys = frames or scenario.render.frames
    moving = html is not None or any(Path(p).suffix.lower() == ".gif" for p in pictures)
    n_frames = animation.frame_count(scenario.simulation.duration) if moving else n_keys if pictures else None
    # from the first kernel compiled (loading the robot compiles the forward pass); the run calls the tick
    from actionframes.control.compile_ahead import start as compile_tick_ahead

    with note_compilation(err, ahead=compile_tick_ahead):
        result = run(scenario, physics=physics, progress=ProgressBar(err, Path(str(path)).name), frames=n_frames)
    if report is not None:
        text = json.dumps(result.report, indent=1, allow_nan=False, ensure_ascii=False) + "\n"
        write_atomic(report, text, option="--report")
    gif = animation.gif_bytes(result.images, result.image_times, result.verdicts) if moving and result.images else None
    strip = animation.labelled_strip(result.images, result.image_times, n_keys) if result.images else None
    for picture in pictures:
        if Path(picture).suffix.lower() == ".gif" and gif is not None:
            write_atomic(picture, gif, option="--render")
        elif strip is not None:
            rendering.write_png(picture, strip, option="--render")
    if html is not None:
        from actionframes.report.html import write_html

        write_html(html, result, animation=gif, strip_png=None if strip is None else rendering.png_bytes(strip))
    out.write(summary(result) + "\n")
    if report is not None:
        out.write(f"report: {report}\n")
    for picture in pictures:
        kind = "animation" if Path(picture).suffix.lower() == ".gif" else "picture"
        shown = len(result.images) if kind == "animation" else min(n_keys, len(result.images))
        out.write(f"{kind}: {picture} ({shown} frame(s))\n")
    if html is not None:
        out.write(f"html report: {html}\n")
    if not result.physics and not result.verdicts:
        return 0
    return 0 if result.passed else 1


__all__ += ["ProgressBar", "summary", "check_outputs", "run_file", "record_only_tasks", "physics_model_lines"]
