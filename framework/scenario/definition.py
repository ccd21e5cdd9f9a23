"""Scenario files (TOML): the robot, its scene, the tasks and what to check in physics.

A scenario is loaded and validated into typed records (:func:`load`, :func:`parse`), then
built into a robot, tasks, criteria and a controller (:func:`build`). Every error is a
:class:`~actionframes.errors.ScenarioError` whose one-line message names the file, the
table and the key, and lists the valid choices. Nothing is evaluated: the file is data
(standard library ``tomllib``; ``tomli`` on Python 3.10).

Format (every table but ``[robot]`` and ``[[tasks]]`` is optional)::

    [robot]
    name = "humanoid"            # a shipped robot ... or:  urdf = "arm.urdf" (relative to this file)
    floating_base = true         # default: the shipped robot's setting (false for a plain URDF)
    package_dirs = ["ros_ws/src"]  # folders searched first for package:// meshes (relative to this file)
    srdf = "robot.srdf"          # named poses and collision exclusions (relative to this file, or package://)
    home = "half_sitting"        # a group_state of the SRDF as the home pose
    ankles = ["l_ankle", "r_ankle"]  # joints the placement may turn to make the soles flat
    base_pose = [0, 0, 0.8, 0, 0, 0]  # root x, y, z [m], roll, pitch, yaw [rad]; default: standing on z = 0
    [robot.initial]              # joint → value overriding the home pose [rad or m]; a floating
    l_knee = 0.4                 # robot is placed standing at these values (unless base_pose is given)

    [simulation]
    duration = 3.0               # [s]
    control_rate = 1000          # controller ticks [Hz]
    physics_rate = 1000          # physics steps [Hz], an integer multiple of control_rate
    validation_rate = 250        # validator samples [Hz], at most control_rate (default min(250, control_rate))
    solver_iterations = 50       # PyBullet numSolverIterations
    solver_residual = 1e-4       # PyBullet solverResidualThreshold
    stiffness = 24.0             # position gain per second [1/s]; position_gain = stiffness / physics_rate
    position_gain = 0.024        # PyBullet positionGains directly (overrides stiffness)
    velocity_gain = 1.0          # PyBullet velocityGains
    velocity_feedforward = true  # send the controller's q̇ as target velocities
    friction = 1.0               # floor and links
    gravity = -9.81              # [m/s²]
    self_collision = true
    motors = true                # false: every joint limp (a check that must fail)
    inertia = "repair"           # links PyBullet would simulate without inertia get their collision
                                 # geometry's (listed in the report); "strict" refuses them

    [solver]                     # keyword arguments of the solver (actionframes.control.solver.Solver);
                                 # acceleration_limit defaults to the robot's (motion_limits)

    [[objects]]                  # environment objects, bodies of the robot's tree
    name = "ball"
    shape = "sphere"             # box (size = [x, y, z]), sphere (radius), cylinder or capsule (radius, length)
    radius = 0.04
    position = [0.35, -0.15, 0.85]   # [m], in the parent's frame (the world by default)
    rpy = [0.0, 0.0, 0.0]        # [rad]
    free = true                  # moved from outside (six dofs not controlled)
    parent = "r_hand_tip"        # held by this body (instead of free)
    mass = 0.1                   # [kg]
    schedule = [{ time = 1.0, position = [0.3, -0.1, 0.9], rpy = [0, 0, 0] }]   # moves of a free object

    [[tasks]]
    name = "reach"               # default: <type><index>
    type = "position"            # a task plugin (`actionframes plugins`)
    effector = "r_hand_tip"      # ... every other key is a parameter of the task's constructor
    target = [0.3, -0.2, 0.8]    # initial target (default: the value at the start); a component
                                 # may be an interval [lo, hi]: it pulls only while outside
    schedule = [{ time = 1.5, target = [0.35, -0.1, 0.9], duration = 1.0 }]   # later targets
    # offset = [0.1, 0, 0] instead of (or beside) a target, here or in a schedule entry: the
    # target is the task's value at the start plus the offset (intervals allowed); a target
    # given beside an offset must equal it
    # an entry may also (or instead of a target) blend the activation over its duration:
    # { time = 2.0, activation = 0.0, duration = 0.5 }
    trajectory = "min_jerk"      # step, attractor, min_jerk, jerk or approach (default: min_jerk with
                                 # a schedule, else approach: a target that would jump is approached
                                 # at ≤ 0.2 m/s² and ≤ 1 rad/s² peak, see actionframes.control.trajectory)
    activation = 1.0             # controller keys: activation in [0, 1] and gain in (0, 1]
    gain = 1.0
    priority = 0                 # strict priority level, 0 (default) the highest
    goal = { position_tolerance = 0.02 }  # this task's goals check (keys as [validators] goals);
                                 # goal = false: its goals are not judged

    [[criteria]]
    type = "joint_limits"        # a criterion plugin; alpha = step width; other keys: its parameters
    alpha = 0.1

    [validators]                 # default: all four with their defaults; false disables one
    balance = true
    collisions = { allowed = [["ball", "r_hand"]], pairs = [["r_hand", "upper_body"]] }
    tracking = { max_joint_error = 0.1 }
    goals = { position_tolerance = 0.01, angle_tolerance = 0.02, settling_time = 0.5 }  # [m], [rad], [s]

    [report]
    rate = 100                   # [Hz] of the time series in the JSON report

    [render]                     # pictures (``actionframes run --render``)
    width = 480
    height = 360
    frames = 4                   # key frames in the strip (1: a snapshot at the end)
    distance = 2.0               # camera distance [m], yaw and pitch [deg], target [m];
                                 # distance and target left out: fitted to the robot and objects
    yaw = 30.0                   # 0: from the robot's right side, 90: from the front
    pitch = -12.0
    target = [0.1, 0.0, 0.7]
"""

from __future__ import annotations

import inspect
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from actionframes.errors import ActionFramesError, ScenarioError, suggest
from actionframes.model.robot import FREE_OBJECT_REACH
from actionframes.scenario.table import MAX_MAGNITUDE, Table, type_name

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from actionframes.descriptors.criterion import Criterion
    from actionframes.descriptors.task import Task
    from actionframes.model.geometry import Shape
    from actionframes.model.robot import Robot

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

SHAPES = ("box", "sphere", "cylinder", "capsule")
VALIDATOR_NAMES = ("balance", "collisions", "tracking", "goals")
#: Upper bound of ``[simulation] solver_iterations`` (PyBullet's default is 50; a huge count
#: overflows in PyBullet or never ends).
MAX_SOLVER_ITERATIONS = 10000
TABLES = ("robot", "simulation", "solver", "objects", "tasks", "criteria", "validators", "report", "render", "walk")


# ----------------------------------------------------------------------------------------
# records
# ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RobotSpec:
    """``[robot]``: a shipped robot ``name`` or a ``urdf`` path (with its ``package_dirs``,
    ``srdf`` and named ``home``), an explicit ``base_pose``, initial joint values."""

    name: str | None = None
    urdf: Path | None = None
    floating_base: bool | None = None
    initial: Mapping[str, float] = field(default_factory=dict)
    package_dirs: tuple[Path, ...] = ()
    srdf: Path | None = None
    home: str | None = None
    base_pose: tuple[float, ...] | None = None
    ankles: tuple[str, ...] = ()


@dataclass(frozen=True)
class SimulationSpec:
    """``[simulation]``: run length, rates [Hz] and PyBullet settings."""

    duration: float = 3.0
    control_rate: float = 1000.0
    physics_rate: float = 1000.0
    validation_rate: float = 250.0
    solver_iterations: int = 50
    solver_residual: float = 1e-4
    stiffness: float = 24.0
    position_gain: float | None = None
    velocity_gain: float = 1.0
    velocity_feedforward: bool = True
    friction: float = 1.0
    gravity: float = -9.81
    self_collision: bool = True
    motors: bool = True
    inertia: str = "repair"

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return int(round(self.physics_rate / self.control_rate))

    @property
    def ticks(self) -> int:
        """Control ticks in the run."""
        return int(round(self.duration * self.control_rate))

    @property
    def validate_every(self) -> int:
        """Control ticks per validator sample."""
        return max(1, int(round(self.control_rate / self.validation_rate)))

    @property
    def gain(self) -> float:
        """PyBullet's position gain."""
        return self.position_gain if self.position_gain is not None else min(1.0, self.stiffness / self.physics_rate)


@dataclass(frozen=True)
class Waypoint:
    """One entry of a task's ``schedule``: at ``time`` [s] the target becomes ``target``,
    reached over ``duration`` [s] (None: the controller's default); when ``activation``
    is given, the task's activation blends to it over ``duration`` (at once without one).
    An entry has a target, an activation or both."""

    time: float
    target: tuple[float, ...] | tuple[tuple[float, float], ...] | None
    duration: float | None = None
    activation: float | None = None
    offset: tuple[float, ...] | tuple[tuple[float, float], ...] | None = None


@dataclass(frozen=True)
class ObjectMove:
    """One entry of a free object's ``schedule``: its pose from ``time`` [s] on."""

    time: float
    position: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class ObjectSpec:
    """``[[objects]]``: an environment object."""

    name: str
    shape: str
    size: tuple[float, float, float] | None = None
    radius: float | None = None
    length: float | None = None
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    free: bool = False
    parent: str | None = None
    mass: float = 0.0
    schedule: tuple[ObjectMove, ...] = ()
    where: str = ""


@dataclass(frozen=True)
class TaskSpec:
    """``[[tasks]]``: a task plugin, its constructor parameters and its targets over time."""

    name: str
    type: str
    params: Mapping[str, Any]
    target: tuple[float, ...] | tuple[tuple[float, float], ...] | None = None
    schedule: tuple[Waypoint, ...] = ()
    activation: float = 1.0
    gain: float = 1.0
    trajectory: str | None = None
    where: str = ""
    priority: int = 0
    offset: tuple[float, ...] | tuple[tuple[float, float], ...] | None = None
    goal: Mapping[str, float] | None = field(default_factory=dict)  # tolerances; None: goals not judged


@dataclass(frozen=True)
class CriterionSpec:
    """``[[criteria]]``: a criterion plugin, its parameters and step width."""

    type: str
    params: Mapping[str, Any]
    alpha: float | None = None
    where: str = ""


@dataclass(frozen=True)
class RenderSpec:
    """``[render]``: picture size [px], key frames and camera (distance [m], yaw and pitch [deg])."""

    width: int = 480
    height: int = 360
    frames: int = 4
    distance: float = 2.0
    yaw: float = 30.0
    pitch: float = -12.0
    target: tuple[float, float, float] = (0.1, 0.0, 0.7)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario file.

    Attributes:
        path: the file (None when parsed from text); text: its content.
        data: the parsed TOML document (plain data, for the report).
        validators: name → keyword parameters of each enabled validator.
    """

    path: Path | None
    text: str
    data: Mapping[str, Any]
    robot: RobotSpec
    simulation: SimulationSpec
    solver: Mapping[str, Any]
    objects: tuple[ObjectSpec, ...]
    tasks: tuple[TaskSpec, ...]
    criteria: tuple[CriterionSpec, ...]
    validators: Mapping[str, Mapping[str, Any]]
    report_rate: float
    render: RenderSpec
    walk: Any = None  # a WalkSpec (actionframes.scenario.walk_table) when the file has a [walk] table

    @property
    def label(self) -> str:
        return str(self.path) if self.path else "<scenario>"


def _check_finite(data: Any, file: str, path: str = "") -> None:
    """Refuse NaN and infinity anywhere in the document (TOML allows them)."""
    if isinstance(data, float) and not math.isfinite(data):
        raise ScenarioError(f"{file}: {path or 'value'}: must be a finite number, got {data}")
    if isinstance(data, dict):
        for k, v in data.items():
            _check_finite(v, file, f"{path}.{k}" if path else k)
    elif isinstance(data, list):
        for i, v in enumerate(data):
            _check_finite(v, file, f"{path}[{i}]")


# ----------------------------------------------------------------------------------------
# parsing
# ----------------------------------------------------------------------------------------
def load(path: str | Path) -> Scenario:
    """Read and validate a scenario file.

    Raises:
        ScenarioError: the file is missing, not TOML, or not a valid scenario; the
            message names the file, the table and the key.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read the scenario: {exc}") from None
    return parse(text, path=path)


def parse(text: str, *, path: str | Path | None = None) -> Scenario:
    """Validate a scenario given as TOML text (``path`` names it in errors and resolves
    relative URDF paths)."""
    path = None if path is None else Path(path)
    file = str(path) if path else "<scenario>"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{file}: not valid TOML: {exc}") from None
    unknown = [k for k in data if k not in TABLES]
    if unknown:
        raise ScenarioError(f"{file}: unknown table [{unknown[0]}]{suggest(unknown[0], TABLES)}")
    _check_finite(data, file)
    if "robot" not in data:
        raise ScenarioError(f"{file}: the [robot] table is required (name = a shipped robot, or urdf = a path)")
    base = path.parent if path else Path.cwd()
    robot = _robot(file, data["robot"], base)
    simulation = _simulation(file, data.get("simulation", {}))
    solver = Table(file, "[solver]", data.get("solver", {})).data
    objects = tuple(_object(file, i, o, simulation.duration) for i, o in enumerate(_array(file, data, "objects")))
    names = [o.name for o in objects]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup:
        raise ScenarioError(f"{file}: [[objects]]: two objects are named {dup!r}")
    tasks_raw = _array(file, data, "tasks")
    tasks = tuple(_task(file, i, t, simulation.duration) for i, t in enumerate(tasks_raw))
    names = [t.name for t in tasks]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup:
        raise ScenarioError(f"{file}: [[tasks]]: two tasks are named {dup!r}")
    criteria = tuple(_criterion(file, i, c) for i, c in enumerate(_array(file, data, "criteria")))
    validators = _validators(file, data.get("validators", None))
    report = Table(file, "[report]", data.get("report", {}), ("rate",))
    report_rate = report.number("rate", 100.0, lo=0.0, lo_open=True)
    report.finish()
    render = _render(file, data.get("render", {}))
    walk = None
    if "walk" in data:
        from actionframes.scenario.walk_table import parse_walk

        walk = parse_walk(file, data["walk"])
    return Scenario(
        path,
        text,
        data,
        robot,
        simulation,
        solver,
        objects,
        tasks,
        criteria,
        validators,
        float(report_rate),
        render,
        walk,
    )


def _array(file: str, data: Mapping, key: str) -> list:
    v = data.get(key, [])
    if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
        raise ScenarioError(f"{file}: [[{key}]] must be an array of tables (write [[{key}]] above each entry)")
    return v


ROBOT_KEYS = ("name", "urdf", "floating_base", "initial", "package_dirs", "srdf", "home", "base_pose", "ankles")


def _robot(file: str, raw: Any, base: Path) -> RobotSpec:
    from actionframes import robots

    t = Table(file, "[robot]", raw, ROBOT_KEYS)
    t.finish()  # a misspelt key is named before any value is judged
    name = t.string("name")
    urdf = t.string("urdf")
    if (name is None) == (urdf is None):
        raise t.error("name", f"give either name (a shipped robot: {', '.join(robots.names())}) or urdf (a path)")
    if name is not None and name not in robots.names():
        raise t.error("name", f"unknown robot {name!r}{suggest(name, robots.names())}")
    urdf_path = None
    if urdf is not None:
        # package://PKG/... names a URDF inside a ROS package (a robot-description wheel)
        urdf_path = _package_file(t, urdf) if urdf.startswith("package://") else (base / urdf).resolve()
        if not urdf_path.is_file():
            raise t.error("urdf", f"no such file {str(urdf_path)!r}")
    floating = t.boolean("floating_base", False) if t.has("floating_base") else None
    dirs_raw = t.raw("package_dirs", [])
    if isinstance(dirs_raw, str):
        dirs_raw = [dirs_raw]
    if not isinstance(dirs_raw, list) or not all(isinstance(d, str) for d in dirs_raw):
        raise t.error("package_dirs", f"must be an array of folder paths (strings), got {dirs_raw!r}")
    package_dirs = []
    for d in dirs_raw:
        folder = (base / Path(d).expanduser()).resolve()
        if not folder.is_dir():
            what = "is a file, not a folder:" if folder.exists() else "no such folder"
            raise t.error("package_dirs", f"{what} {str(folder)!r}")
        package_dirs.append(folder)
    srdf = t.string("srdf")
    srdf_path = None
    if srdf is not None:
        srdf_path = _package_file(t, srdf, "srdf") if srdf.startswith("package://") else (base / srdf).resolve()
        if not srdf_path.is_file():
            raise t.error(
                "srdf", f"{'is a folder, not a file' if srdf_path.is_dir() else 'no such file'} {str(srdf_path)!r}"
            )
    home = t.string("home")
    if home is not None and srdf_path is None:
        raise t.error("home", f'names a group_state ({home!r}) of an SRDF: give srdf = "..." too')
    base_pose = t.vector("base_pose", 6)
    initial_raw = t.raw("initial", {})
    init = Table(file, "[robot.initial]", initial_raw)
    initial = {k: init.number(k, required=True) for k in init.data}
    ankles = t.raw("ankles", [])
    if not isinstance(ankles, list) or not all(isinstance(a, str) for a in ankles):
        raise t.error("ankles", f"must be an array of joint names, got {ankles!r}")
    return RobotSpec(name, urdf_path, floating, initial, tuple(package_dirs), srdf_path, home, base_pose, tuple(ankles))


def _simulation(file: str, raw: Any) -> SimulationSpec:
    keys = tuple(f.name for f in SimulationSpec.__dataclass_fields__.values())
    t = Table(file, "[simulation]", raw, keys)
    d = SimulationSpec()
    duration = t.number("duration", d.duration, lo=0.0, lo_open=True, hi=3600.0)
    control = t.number("control_rate", d.control_rate, lo=1.0, hi=100000.0)
    physics = t.number("physics_rate", d.physics_rate, lo=10.0, hi=100000.0)
    ratio = physics / control
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise t.error(
            "physics_rate", f"must be an integer multiple of control_rate ({control:g} Hz), got {physics:g} Hz"
        )
    if round(duration * control) < 1:
        raise t.error(
            "duration", f"must last at least one control tick (1/control_rate = {1 / control:g} s), got {duration:g} s"
        )
    validation = t.number("validation_rate", min(250.0, control), lo=0.0, lo_open=True)
    if validation > control:
        raise t.error("validation_rate", f"must be ≤ control_rate ({control:g} Hz), got {validation:g} Hz")
    spec = SimulationSpec(
        duration=duration,
        control_rate=control,
        physics_rate=physics,
        validation_rate=validation,
        solver_iterations=t.integer("solver_iterations", d.solver_iterations, hi=MAX_SOLVER_ITERATIONS),
        solver_residual=t.number("solver_residual", d.solver_residual, lo=0.0, lo_open=True),
        stiffness=t.number("stiffness", d.stiffness, lo=0.0, lo_open=True),
        position_gain=t.number("position_gain", None, lo=0.0, lo_open=True, hi=1.0),
        velocity_gain=t.number("velocity_gain", d.velocity_gain, lo=0.0),
        velocity_feedforward=t.boolean("velocity_feedforward", d.velocity_feedforward),
        friction=t.number("friction", d.friction, lo=0.0),
        gravity=t.number("gravity", d.gravity),
        self_collision=t.boolean("self_collision", d.self_collision),
        motors=t.boolean("motors", d.motors),
        inertia=t.string("inertia", d.inertia, choices=("repair", "strict")),
    )
    t.finish()
    return spec


def _package_file(t: Table, uri: str, key: str = "urdf") -> Path:
    """The file a ``package://PKG/...`` URI names (for ``[robot] urdf`` or ``srdf``)."""
    from actionframes.model.packages import resolve_uri

    try:
        return resolve_uri(uri, what=key.upper())
    except ActionFramesError as exc:
        raise t.error(key, str(exc)) from None


def _schedule_times(t: Table, key: str, entries: list, duration: float) -> None:
    last = -math.inf
    for i, e in enumerate(entries):
        time = e["time"]
        if time < last:
            raise t.error(f"{key}[{i}].time", f"times must not decrease, got {time:g} after {last:g}")
        if time > duration:
            raise t.error(f"{key}[{i}].time", f"is after the end of the run ({duration:g} s), got {time:g}")
        last = time


def _object(file: str, i: int, raw: Any, duration: float) -> ObjectSpec:
    name = raw.get("name") if isinstance(raw, dict) else None
    where = f"[[objects]] #{i + 1}" + (f" ({name!r})" if isinstance(name, str) else "")
    t = Table(
        file,
        where,
        raw,
        ("name", "shape", "size", "radius", "length", "position", "rpy", "free", "parent", "mass", "schedule"),
    )
    name = t.string("name", required=True)
    shape = t.string("shape", required=True, choices=SHAPES)
    size = radius = length = None
    if shape == "box":
        size = t.vector("size", 3, required=True)
        if min(size) <= 0:
            raise t.error("size", f"must be positive [m], got {list(size)}")
    else:
        radius = t.number("radius", required=True, lo=0.0, lo_open=True)
        if shape in ("cylinder", "capsule"):
            length = t.number("length", required=True, lo=0.0, lo_open=True)
    for key, needed in (
        ("size", shape == "box"),
        ("radius", shape != "box"),
        ("length", shape in ("cylinder", "capsule")),
    ):
        if t.has(key) and not needed:
            raise t.error(key, f"does not apply to a {shape}")
    position = t.vector("position", 3, (0.0, 0.0, 0.0))
    rpy = t.vector("rpy", 3, (0.0, 0.0, 0.0))
    free = t.boolean("free", False)
    if free and max(abs(x) for x in position) > FREE_OBJECT_REACH:
        raise t.error(
            "position",
            f"a free object stays within ±{FREE_OBJECT_REACH:g} m of the origin along each axis, got {list(position)}",
        )
    parent = t.string("parent")
    if free and parent is not None:
        raise t.error("parent", "a free object moves in the world; give free = true or a parent, not both")
    mass = t.number("mass", 0.0, lo=0.0)
    moves = []
    raw_schedule = t.raw("schedule", [])
    if not isinstance(raw_schedule, list):
        raise t.error("schedule", "must be an array of tables { time, position, rpy }")
    if raw_schedule and not free:
        raise t.error("schedule", "only a free object (free = true) can be moved")
    for k, e in enumerate(raw_schedule):
        if not isinstance(e, dict):
            raise t.error(f"schedule[{k}]", "must be a table { time, position, rpy }")
        et = Table(file, where, e)  # its keys are checked just below, with their full names
        unknown = [x for x in e if x not in ("time", "position", "rpy")]
        if unknown:
            raise t.error(
                f"schedule[{k}].{unknown[0]}", f"unknown key{suggest(unknown[0], ('time', 'position', 'rpy'))}"
            )
        tm = _sched_time(et, e, f"schedule[{k}]")
        pos = et.vector("", 3, value=e.get("position"), label=f"schedule[{k}].position") if "position" in e else None
        if pos is None:
            raise t.error(f"schedule[{k}].position", "is required")
        ang = (
            et.vector("", 3, value=e["rpy"], label=f"schedule[{k}].rpy", required=True)
            if "rpy" in e
            else (0.0, 0.0, 0.0)
        )
        if free and max(abs(x) for x in pos) > FREE_OBJECT_REACH:
            raise t.error(
                f"schedule[{k}].position",
                f"a free object stays within ±{FREE_OBJECT_REACH:g} m of the origin along each axis, got {list(pos)}",
            )
        moves.append(ObjectMove(tm, pos, ang))
    _schedule_times(t, "schedule", [{"time": m.time} for m in moves], duration)
    t.finish()
    return ObjectSpec(name, shape, size, radius, length, position, rpy, free, parent, mass, tuple(moves), where)


def _sched_time(t: Table, e: Mapping, label: str) -> float:
    if "time" not in e:
        raise t.error(f"{label}.time", "is required")
    v = e["time"]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise t.error(f"{label}.time", f"must be a number ≥ 0 [s], got {v!r}")
    return float(v)


_TASK_KEYS = ("name", "type", "target", "offset", "schedule", "activation", "gain", "trajectory", "priority", "goal")
#: Target generators a task may name (``trajectory``); see :mod:`actionframes.control.trajectory`.
TRAJECTORIES = ("step", "attractor", "min_jerk", "jerk", "approach")


def _target(t: Table, label: str, value: Any) -> tuple:
    """A task target: numbers, or with intervals ``[lo, hi]`` among them a (lo, hi) pair
    for every component (a plain one as (x, x)), which the controller takes as bounds."""
    if isinstance(value, list) and any(isinstance(v, list) for v in value):
        pairs = []
        for k, v in enumerate(value):
            if isinstance(v, list):
                lo, hi = t.vector("", 2, value=v, label=f"{label}[{k}]", required=True)
                if lo > hi:
                    raise t.error(f"{label}[{k}]", f"must be an interval [lo, hi] with lo <= hi, got {v!r}")
                pairs.append((lo, hi))
            else:
                (x,) = t.vector("", 1, value=v, label=f"{label}[{k}]", required=True)
                pairs.append((x, x))
        return tuple(pairs)
    return t.vector("", value=value, label=label, required=True)


def _task(file: str, i: int, raw: Any, duration: float) -> TaskSpec:
    name = raw.get("name") if isinstance(raw, dict) else None
    where = f"[[tasks]] #{i + 1}" + (f" ({name!r})" if isinstance(name, str) else "")
    t = Table(file, where, raw)
    ttype = t.string("type", required=True)
    name = t.string("name", f"{ttype}{i + 1}")
    target = _target(t, "target", t.raw("target")) if t.has("target") else None
    offset = _target(t, "offset", t.raw("offset")) if t.has("offset") else None
    activation = t.number("activation", 1.0, lo=0.0, hi=1.0)
    gain = t.number("gain", 1.0, lo=0.0, lo_open=True, hi=1.0)
    priority = t.integer("priority", 0, lo=0)
    trajectory = t.string("trajectory", None, choices=TRAJECTORIES)
    raw_schedule = t.raw("schedule", [])
    if not isinstance(raw_schedule, list):
        raise t.error("schedule", "must be an array of tables { time, target, duration }")
    points = []
    keys = ("time", "target", "offset", "duration", "activation")
    for k, e in enumerate(raw_schedule):
        if not isinstance(e, dict):
            raise t.error(f"schedule[{k}]", "must be a table { time, target, duration, activation }")
        unknown = [x for x in e if x not in keys]
        if unknown:
            raise t.error(f"schedule[{k}].{unknown[0]}", f"unknown key{suggest(unknown[0], keys)}")
        tm = _sched_time(t, e, f"schedule[{k}]")
        if "target" not in e and "offset" not in e and "activation" not in e:
            raise t.error(f"schedule[{k}].target", "is required (or an offset or an activation)")
        tg = _target(t, f"schedule[{k}].target", e["target"]) if "target" in e else None
        off = _target(t, f"schedule[{k}].offset", e["offset"]) if "offset" in e else None
        act = None
        if "activation" in e:
            av = e["activation"]
            if isinstance(av, bool) or not isinstance(av, (int, float)) or not 0.0 <= av <= 1.0:
                raise t.error(f"schedule[{k}].activation", f"must be a number in [0, 1], got {av!r}")
            act = float(av)
        dur = None
        if "duration" in e:
            dv = e["duration"]
            if isinstance(dv, bool) or not isinstance(dv, (int, float)) or not math.isfinite(dv) or dv < 0:
                raise t.error(f"schedule[{k}].duration", f"must be a number ≥ 0 [s], got {dv!r}")
            dur = float(dv)
        points.append(Waypoint(tm, tg, dur, act, off))
    _schedule_times(t, "schedule", [{"time": p.time} for p in points], duration)
    params = {k: v for k, v in t.data.items() if k not in _TASK_KEYS}
    if trajectory is None and points:
        trajectory = "min_jerk"
    goal = _goal(t, t.raw("goal", True))
    return TaskSpec(
        name,
        ttype,
        params,
        target,
        tuple(points),
        float(activation),
        float(gain),
        trajectory,
        where,
        priority,
        offset,
        goal,
    )


def _goal(t: Table, raw: Any) -> dict[str, float] | None:
    """A task's ``goal``: true (the defaults), false (not judged: None) or a table of
    tolerances (the keys of ``[validators] goals``)."""
    from actionframes.physics.validators.goals import TOLERANCE_KEYS

    if raw is True:
        return {}
    if raw is False:
        return None
    keys = tuple(TOLERANCE_KEYS)
    if not isinstance(raw, dict):
        raise t.error("goal", f"must be true, false or a table of {', '.join(keys)}, got {type_name(raw)} {raw!r}")
    out = {}
    for k, v in raw.items():
        if k not in keys:
            raise t.error(f"goal.{k}", f"unknown key{suggest(k, keys)}")
        if (
            isinstance(v, bool)
            or not isinstance(v, (int, float))
            or not math.isfinite(v)
            or v < 0
            or (v == 0 and k != "settling_time")
        ):
            unit = "[s]" if k == "settling_time" else "[m]" if k == "position_tolerance" else "[rad]"
            bound = "≥ 0" if k == "settling_time" else "> 0"
            raise t.error(f"goal.{k}", f"must be a number {bound} {unit}, got {v!r}")
        out[k] = float(v)
    return out


def _criterion(file: str, i: int, raw: Any) -> CriterionSpec:
    ctype = raw.get("type") if isinstance(raw, dict) else None
    where = f"[[criteria]] #{i + 1}" + (f" ({ctype!r})" if isinstance(ctype, str) else "")
    t = Table(file, where, raw)
    ctype = t.string("type", required=True)
    alpha = t.number("alpha", None, lo=0.0, hi=MAX_MAGNITUDE)
    params = {k: v for k, v in t.data.items() if k not in ("type", "alpha")}
    return CriterionSpec(ctype, params, alpha, where)


def _validators(file: str, raw: Any) -> dict[str, dict[str, Any]]:
    if raw is None:
        return {n: {} for n in VALIDATOR_NAMES}
    t = Table(file, "[validators]", raw, VALIDATOR_NAMES)
    out: dict[str, dict[str, Any]] = {}
    for name in VALIDATOR_NAMES:
        v = t.raw(name, None)
        if v is False:  # only a validator turned off by name is off
            continue
        if v is None or v is True:
            out[name] = {}
        elif isinstance(v, dict):
            out[name] = dict(v)
        else:
            raise t.error(name, f"must be true, false or a table of parameters, got {type_name(v)} {v!r}")
    t.finish()
    from actionframes.physics.validators import validator_class

    for name, params in out.items():
        valid = [p for p in inspect.signature(validator_class(name).__init__).parameters if p != "self"]
        for k in params:
            if k not in valid:
                raise ScenarioError(f"{file}: [validators] {name} key '{k}': unknown parameter{suggest(k, valid)}")
    return out


def _render(file: str, raw: Any) -> RenderSpec:
    keys = tuple(RenderSpec.__dataclass_fields__)
    t = Table(file, "[render]", raw, keys)
    d = RenderSpec()
    spec = RenderSpec(
        width=t.integer("width", d.width, lo=16, hi=4096),
        height=t.integer("height", d.height, lo=16, hi=4096),
        frames=t.integer("frames", d.frames, lo=1, hi=32),
        distance=t.number("distance", d.distance, lo=0.0, lo_open=True),
        yaw=t.number("yaw", d.yaw),
        pitch=t.number("pitch", d.pitch, lo=-89.0, hi=89.0),
        target=t.vector("target", 3, d.target),
    )
    t.finish()
    return spec


# ----------------------------------------------------------------------------------------
# building
# ----------------------------------------------------------------------------------------
@dataclass
class Built:
    """What a scenario builds: the robot with its objects, the controller, the tasks
    and criteria by name, and the initial q."""

    scenario: Scenario
    robot: Any
    controller: Any
    tasks: dict[str, Any]
    criteria: list[Any]
    q0: np.ndarray
    walk: Any = None  # the Walk driver of a [walk] table


def _located(spec_where: str, file: str, key: str | None, exc: Exception) -> ScenarioError:
    at = f" key '{key}'" if key else ""
    message = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
    return ScenarioError(f"{file}: {spec_where}{at}: {message}")


def build_robot(scenario: Scenario) -> tuple[Robot, NDArray[np.float64]]:
    """The robot of ``[robot]`` with the ``[[objects]]`` added, and its initial q."""
    from actionframes import load_robot
    from actionframes.model.geometry import Box, Capsule, Collision, Cylinder, Sphere

    file = scenario.label
    spec = scenario.robot
    source = spec.name if spec.name is not None else spec.urdf
    assert source is not None  # parsing requires name or urdf
    try:
        robot = load_robot(
            source,
            floating_base=spec.floating_base,
            base_pose=spec.base_pose,
            srdf=spec.srdf,
            home=spec.home,
            package_dirs=spec.package_dirs,
        )
    except ActionFramesError as exc:
        key = (
            "home"
            if spec.home is not None and f"no group_state {spec.home!r}" in str(exc)
            else "srdf"
            if spec.srdf is not None and str(spec.srdf) in str(exc)
            else "base_pose"
            if "base_pose" in str(exc)
            else "urdf"
            if spec.urdf
            else "name"
        )
        raise _located("[robot]", file, key, exc) from None
    for obj in scenario.objects:
        shape: Shape
        if obj.shape == "box":
            assert obj.size is not None  # parsing requires the keys of each shape
            shape = Box(obj.size)
        elif obj.shape == "sphere":
            assert obj.radius is not None
            shape = Sphere(obj.radius)
        else:
            assert obj.radius is not None and obj.length is not None
            shape = Cylinder(obj.radius, obj.length) if obj.shape == "cylinder" else Capsule(obj.radius, obj.length)
        if obj.parent is not None and obj.parent not in robot.body_names:
            raise ScenarioError(
                f"{file}: {obj.where} key 'parent': unknown body {obj.parent!r}{suggest(obj.parent, robot.body_names)}"
            )
        try:
            robot.add_object(
                obj.name,
                [Collision(shape)],
                parent=obj.parent,
                position=obj.position,
                rpy=obj.rpy,
                free=obj.free,
                mass=obj.mass,
            )
        except ActionFramesError as exc:
            raise _located(obj.where, file, "name", exc) from None
    q0 = robot.q_home.copy()
    for joint, value in spec.initial.items():
        if joint not in robot.joint_names:
            raise ScenarioError(
                f"{file}: [robot.initial] key '{joint}': unknown joint{suggest(joint, robot.joint_names)}"
            )
        i = robot.joint_index(joint)
        lo, hi = robot.q_min[i], robot.q_max[i]
        if not lo <= value <= hi:
            raise ScenarioError(
                f"{file}: [robot.initial] key '{joint}': {value:g} is outside the joint's range [{lo:g}, {hi:g}]"
            )
        q0[i] = value
    if robot.placed_standing and spec.initial and not any(j.startswith("base_") for j in spec.initial):
        from actionframes.model.placement import standing_configuration

        q0 = standing_configuration(robot, q0, level=False)  # the home's base orientation, new height
    if spec.ankles:
        q0 = _level_ankles(robot, q0, spec, file)
    return robot, q0


def _level_ankles(robot: Robot, q0: NDArray[np.float64], spec: RobotSpec, file: str) -> NDArray[np.float64]:
    """q0 with the soles made flat by the ``ankles`` joints, placed standing again."""
    from actionframes.model.placement import level_soles, standing_configuration

    for joint in spec.ankles:
        if joint not in robot.joint_names:
            raise ScenarioError(
                f"{file}: [robot] key 'ankles': unknown joint {joint!r}{suggest(joint, robot.joint_names)}"
            )
    if not robot.floating_base:
        raise ScenarioError(
            f"{file}: [robot] key 'ankles': levels the soles of a standing robot; this one has a "
            f"fixed base (floating_base = true?)"
        )
    q0 = level_soles(robot, q0, list(spec.ankles))
    return standing_configuration(robot, q0, level=False) if spec.base_pose is None else q0


def _check_params(cls: type, params: Mapping[str, Any], where: str, file: str, kind: str, extra: Sequence[str]) -> None:
    from actionframes import registry

    try:
        infos = registry.parameters(cls)
    except Exception:  # pragma: no cover - a plugin without a readable signature
        return
    valid = [p.name for p in infos]
    if any(p.kind == "positional" for p in infos):
        return
    for k in params:
        if k not in valid:
            raise ScenarioError(
                f"{file}: {where} key '{k}': unknown parameter of the {kind} {suggest(k, list(valid) + list(extra))}"
            )
    for p in infos:
        if p.required and p.name not in params and p.name not in ("target",):
            raise ScenarioError(f"{file}: {where} key '{p.name}': is required by the {kind}")


def build(scenario: Scenario) -> Built:
    """Build the robot, tasks, criteria and controller of a scenario.

    Raises:
        ScenarioError: an unknown task or criterion type (the message lists the installed
            ones), an unknown parameter or body, a target of the wrong length; each names
            the file, the table and the key.
    """
    file = scenario.label
    robot, q0 = build_robot(scenario)
    tasks: dict[str, Any] = {}
    for spec in scenario.tasks:
        task = _make_task(spec, robot, file)
        tasks[spec.name] = (task, _initial_and_schedule(_with_offsets_applied(spec, task, robot, q0, file)))
    criteria = [(spec, _make_criterion(spec, robot, file)) for spec in scenario.criteria]
    try:
        from actionframes.control.controller import Controller
    except ImportError as exc:  # pragma: no cover - during development
        raise ScenarioError(f"{file}: the controller (actionframes.control) is not available: {exc}") from None
    from actionframes.control.motion_limits import default_acceleration_limit
    from actionframes.control.solver import Solver

    _check_params(Solver, scenario.solver, "[solver]", file, "solver", ())
    params = {"acceleration_limit": default_acceleration_limit(robot), **scenario.solver}  # the robot's bound
    try:
        solver = Solver(robot, **params)
    except (ActionFramesError, TypeError, ValueError) as exc:
        raise _located("[solver]", file, _culprit(exc, scenario.solver), exc) from None
    try:
        controller = Controller(robot, solver=solver, q0=q0)
    except ActionFramesError as exc:
        raise _located("[robot]", file, None, exc) from None
    given: dict[str, list[tuple[float, ...]]] = {}  # the set-up check's: what each task is asked to reach
    for spec in scenario.tasks:
        task, (initial, rest) = tasks[spec.name]
        given[spec.name] = _plain_targets(initial, rest)
        try:
            controller.add_task(
                spec.name,
                task,
                target=None if initial is None else np.array(initial),
                trajectory=task_generator(spec, task),
                activation=spec.activation,
                gain=spec.gain,
                priority=spec.priority,
            )
        except ActionFramesError as exc:
            raise _located(spec.where, file, None, exc) from None
        tasks[spec.name] = (task, rest)
    for cspec, criterion in criteria:
        kwargs: dict[str, Any] = {} if cspec.alpha is None else {"alpha": cspec.alpha}
        try:
            controller.add_criterion(criterion, **kwargs)
        except ActionFramesError as exc:
            raise _located(cspec.where, file, "alpha", exc) from None
    from actionframes.scenario.setup_checks import warn_setup

    warn_setup(controller, q0 if robot.floating_base else None, where=file, targets=given)
    walk = None
    if scenario.walk is not None:
        from actionframes.scenario.walk_table import build_walk

        walk = build_walk(
            scenario.walk,
            controller,
            q0,
            file,
            scenario.simulation.duration,
            {spec.name: spec.priority for spec in scenario.tasks},
        )
    return Built(scenario, robot, controller, tasks, [c for _, c in criteria], q0, walk)


def task_generator(spec: TaskSpec, task: Task) -> Any:
    """The trajectory a task of a scenario follows: its ``trajectory`` kind, or (none given,
    no schedule) an :class:`~actionframes.control.trajectory.Approach` at the default peak
    accelerations of its length and angle components, so that a target that would jump
    (the initial ``target``) is approached."""
    if spec.trajectory is not None or task.velocity_level:  # (a rate target: a step)
        return spec.trajectory
    from actionframes.control.trajectory import APPROACH_ANGLE_ACCELERATION, APPROACH_LENGTH_ACCELERATION, Approach
    from actionframes.physics.validators.goals import component_units

    return Approach(
        [APPROACH_ANGLE_ACCELERATION if u == "rad" else APPROACH_LENGTH_ACCELERATION for u in component_units(task)]
    )


def _make_task(spec: TaskSpec, robot: Robot, file: str) -> Task:
    """The task of one ``[[tasks]]`` entry, its targets checked against its dimension."""
    from actionframes import registry
    from actionframes.errors import UnknownNameError

    try:
        cls = registry.load_task(spec.type)
    except UnknownNameError as exc:
        raise ScenarioError(
            f"{file}: {spec.where} key 'type': unknown task type {spec.type!r}{suggest(spec.type, exc.choices)}"
        ) from None
    except ActionFramesError as exc:
        raise _located(spec.where, file, "type", exc) from None
    _check_params(cls, spec.params, spec.where, file, f"{spec.type} task", _TASK_KEYS)
    try:
        task = cls(robot, **spec.params)
    except (ActionFramesError, TypeError, ValueError) as exc:
        raise _located(spec.where, file, _culprit(exc, spec.params), exc) from None
    targets = (
        ([("target", spec.target)] if spec.target is not None else [])
        + [(f"schedule[{k}].target", p.target) for k, p in enumerate(spec.schedule) if p.target is not None]
        + ([("offset", spec.offset)] if spec.offset is not None else [])
        + [(f"schedule[{k}].offset", p.offset) for k, p in enumerate(spec.schedule) if p.offset is not None]
    )
    for key, target in targets:
        if len(target) != task.dim:
            comps = ", ".join(task.component_names)
            raise ScenarioError(
                f"{file}: {spec.where} key '{key}': must have {task.dim} element(s) "
                f"({comps}) for the {spec.type} task, got {len(target)}"
            )
    return task


def _offset_target(
    start: NDArray[np.float64], target: tuple | None, offset: tuple, key: str, where: str, file: str
) -> tuple:
    """start + offset (component by component; an interval offset [lo, hi] gives the interval
    [start + lo, start + hi]), checked against a target given beside it."""

    def fmt(v: tuple) -> str:
        return "[" + ", ".join(f"[{x[0]:.6g}, {x[1]:.6g}]" if isinstance(x, tuple) else f"{x:.6g}" for x in v) + "]"

    if offset and isinstance(offset[0], tuple):
        absolute: tuple = tuple((float(s + lo), float(s + hi)) for s, (lo, hi) in zip(start, offset))
    else:
        absolute = tuple(float(s + o) for s, o in zip(start, offset))
    if target is not None:
        same = len(target) == len(absolute) and all(
            np.allclose(np.ravel(a), np.ravel(b), rtol=0.0, atol=1e-9) for a, b in zip(target, absolute)
        )
        if not same:
            raise ScenarioError(
                f"{file}: {where} key '{key}': the target {fmt(target)} and the offset {fmt(offset)} "
                f"disagree: the value at the start is {fmt(tuple(float(v) for v in start))}, so the "
                f"offset gives {fmt(absolute)}; give one of them"
            )
    return absolute


def _with_offsets_applied(spec: TaskSpec, task: Task, robot: Robot, q0: NDArray[np.float64], file: str) -> TaskSpec:
    """The spec with its offsets turned into targets: the task's value at q0 plus the offset."""
    import dataclasses

    if spec.offset is None and all(p.offset is None for p in spec.schedule):
        return spec
    start = np.asarray(task.value(robot.kinematics(q0)), dtype=float)
    target = spec.target
    if spec.offset is not None:
        target = _offset_target(start, spec.target, spec.offset, "offset", spec.where, file)
    schedule = tuple(
        p
        if p.offset is None
        else dataclasses.replace(
            p, target=_offset_target(start, p.target, p.offset, f"schedule[{k}].offset", spec.where, file), offset=None
        )
        for k, p in enumerate(spec.schedule)
    )
    return dataclasses.replace(spec, target=target, schedule=schedule, offset=None)


def _plain_targets(initial: Any, rest: Sequence[Waypoint]) -> list[tuple[float, ...]]:
    """The plain targets (no intervals) of a task: its initial one, its schedule's."""
    given = [initial] + [w.target for w in rest]
    return [tuple(float(v) for v in t) for t in given if t is not None and all(isinstance(v, (int, float)) for v in t)]


def _initial_and_schedule(
    spec: TaskSpec,
) -> tuple[tuple[float, ...] | tuple[tuple[float, float], ...] | None, tuple[Waypoint, ...]]:
    """The target given to the controller at the start, and the later waypoints."""
    initial = spec.target
    rest = list(spec.schedule)
    if (
        rest
        and rest[0].time == 0.0
        and rest[0].duration in (None, 0.0)
        and initial is None
        and rest[0].target is not None
        and rest[0].activation is None
    ):
        initial = rest.pop(0).target
    return initial, tuple(rest)


def _make_criterion(spec: CriterionSpec, robot: Robot, file: str) -> Criterion:
    from actionframes import registry
    from actionframes.errors import UnknownNameError

    try:
        cls = registry.load_criterion(spec.type)
    except UnknownNameError as exc:
        raise ScenarioError(
            f"{file}: {spec.where} key 'type': unknown criterion type {spec.type!r}{suggest(spec.type, exc.choices)}"
        ) from None
    except ActionFramesError as exc:
        raise _located(spec.where, file, "type", exc) from None
    _check_params(cls, spec.params, spec.where, file, f"{spec.type} criterion", ("type", "alpha"))
    try:
        return cls(robot, **spec.params)
    except (ActionFramesError, TypeError, ValueError) as exc:
        raise _located(spec.where, file, _culprit(exc, spec.params), exc) from None


def _culprit(exc: Exception, params: Mapping[str, Any]) -> str | None:
    """The parameter an error message talks about, if one is named in it."""
    text = str(exc)
    for k in sorted(params, key=len, reverse=True):
        if f"{k} " in text or f"'{k}'" in text or f"{k}:" in text or f"{k}=" in text:
            return k
    return None


__all__ = [
    "Scenario",
    "RobotSpec",
    "SimulationSpec",
    "ObjectSpec",
    "ObjectMove",
    "TaskSpec",
    "Waypoint",
    "CriterionSpec",
    "RenderSpec",
    "Built",
    "load",
    "parse",
    "build",
    "build_robot",
    "task_generator",
    "SHAPES",
    "VALIDATOR_NAMES",
]
