"""The ``actionframes`` command line tool.

Each subcommand is one small pair of functions: ``add_<name>_parser(subparsers)`` declares
its arguments and sets ``func``; ``cmd_<name>(args) -> int`` does the work and returns the
exit status. To add a subcommand, write that pair and append the first function to
:data:`SUBCOMMANDS`.

Exit status (:data:`EXIT_STATUSES`): 0 every check passed; 1 the command ran and a check
failed (a physics verdict, a broken plugin, or no check ran at all); 2 bad input: usage
errors and every :class:`~actionframes.errors.ActionFramesError`, printed as one line
``actionframes: error: <message>`` naming the culprit; 3 an internal error (a bug), one
line saying so, with the traceback under ``--debug`` or ``ACTIONFRAMES_DEBUG=1``; 130
interrupted (Ctrl-C), one line. Never a bare traceback, and a crash never exits 1.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import traceback
import warnings
from collections.abc import Callable, Sequence
from typing import Any, TextIO

import numpy as np

from actionframes import registry
from actionframes.errors import ActionFramesError

PROG = "actionframes"

#: Most key frames in one picture (``--frames``, like ``[render] frames``).
MAX_FRAMES = 32

#: The environment variable that, set to 1, shows tracebacks (like ``--debug``).
DEBUG_ENV = "ACTIONFRAMES_DEBUG"

#: What each exit status means (also in ``--help`` and the README).
EXIT_STATUSES: dict[int, str] = {
    0: "every check passed",
    1: "a check failed (or, with physics, no check ran)",
    2: "bad input: the message names the file, table, key, body, joint or parameter",
    3: f"internal error (a bug): run again with --debug or {DEBUG_ENV}=1 for the traceback",
    130: "interrupted (Ctrl-C)",
}


# ----------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------
def one_line(message: object) -> str:
    """A message folded onto one line."""
    return "; ".join(part.strip() for part in str(message).splitlines() if part.strip())


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON data where that is lossless, else its repr."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else repr(float(value))
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        items = [jsonable(v) for v in value]
        return items
    if isinstance(value, dict) and all(isinstance(k, str) for k in value):
        return {k: jsonable(v) for k, v in value.items()}
    return repr(value)


def _write_json(data: Any, out: TextIO) -> None:
    json.dump(data, out, indent=2, allow_nan=False, ensure_ascii=False)
    out.write("\n")


# ----------------------------------------------------------------------------------------
# actionframes plugins [--json]
# ----------------------------------------------------------------------------------------
def add_plugins_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "plugins",
        help="list the installed task, criterion and frame plugins",
        description=(
            "List every installed plugin by group (actionframes.tasks, actionframes.criteria, "
            "actionframes.frames) with its distribution, version, module:attr and parameters. "
            "Exit status 1 when a plugin cannot be loaded. "
            f"{registry.DISABLE_ENV}=1 keeps only the built-ins; "
            f"{registry.ALLOW_ENV}=dist1,dist2 is an allow-list of third-party distributions."
        ),
    )
    p.add_argument("--json", action="store_true", help="print JSON (with per-parameter descriptions)")
    p.set_defaults(func=cmd_plugins)


def _plugin_json(info: registry.PluginInfo) -> dict[str, Any]:
    r = info.record
    return {
        "name": r.name,
        "distribution": r.distribution,
        "version": r.version,
        "value": r.target,
        "builtin": r.builtin,
        "summary": info.summary,
        "parameters": [
            {
                "name": p.name,
                "kind": p.kind,
                "required": p.required,
                "default": None if p.required else jsonable(p.default),
                "annotation": p.annotation,
                "description": p.description,
            }
            for p in info.parameters
        ],
        "error": info.error or None,
    }


def _record_json(r: registry.PluginRecord) -> dict[str, Any]:
    return {"group": r.group, "name": r.name, "distribution": r.distribution, "version": r.version, "value": r.target}


def cmd_plugins(args: argparse.Namespace, out: TextIO | None = None) -> int:
    out = sys.stdout if out is None else out
    registry.refresh()
    policy = registry.AutoloadPolicy.from_environment()
    listing = {group: registry.describe(group, policy=policy) for group in registry.GROUPS}
    hidden = registry.excluded(policy=policy)
    errors = sum(not i.ok for infos in listing.values() for i in infos)
    if args.json:
        _write_json(
            {
                "groups": {g: [_plugin_json(i) for i in infos] for g, infos in listing.items()},
                "excluded": [_record_json(r) for r in hidden],
                "autoload": policy.describe() or None,
                "errors": errors,
            },
            out,
        )
    else:
        for n, (group, infos) in enumerate(listing.items()):
            if n:
                out.write("\n")
            out.write(f"{group} ({len(infos)})\n")
            if not infos:
                out.write("  (none installed)\n")
                continue
            w_name = max(len(i.record.name) for i in infos)
            w_dist = max(len(f"{i.record.distribution} {i.record.version}") for i in infos)
            for i in infos:
                r = i.record
                out.write(f"  {r.name:<{w_name}}  {f'{r.distribution} {r.version}':<{w_dist}}  {r.target}\n")
                if i.error:
                    out.write(f"      ERROR: {one_line(i.error)}\n")
                    continue
                if i.summary:
                    out.write(f"      {i.summary}\n")
                params = ", ".join(p.format() for p in i.parameters) or "(none)"
                out.write(f"      parameters: {params}\n")
        if hidden:
            out.write(f"\nnot loaded because {policy.describe()}: {', '.join(r.label for r in hidden)}\n")
    if errors:
        print(f"{PROG}: {errors} plugin(s) could not be loaded", file=sys.stderr)
        return 1
    return 0


# ----------------------------------------------------------------------------------------
# actionframes info ROBOT
# ----------------------------------------------------------------------------------------
def add_info_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "info",
        help="describe a robot: joints with their ranges, bodies with their joints, masses and shapes, frames",
        description="Describe a robot given by a shipped name or a URDF path: what its loading warned about, "
        "its joints (ranges, home), its bodies (parent, the joint attaching it, mass, collision "
        "shapes), its named frames (massless bodies on fixed joints, e.g. soles and hand tips), every "
        "body's position at the home pose and, floating, the feet it stands on.",
    )
    p.add_argument(
        "robot", metavar="ROBOT", help="a shipped robot's name, the path of a URDF file or its package://PKG/... URI"
    )
    p.add_argument(
        "--srdf", metavar="FILE", help="an SRDF file (path or package:// URI): named poses and collision exclusions"
    )
    p.add_argument("--home", metavar="NAME", help="a group_state of the SRDF as the home pose (e.g. half_sitting)")
    p.add_argument(
        "--floating-base",
        action="store_true",
        default=None,
        help="float the root (placed standing on z = 0; default: the shipped robot's setting, fixed for a plain URDF)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_info)


def _joint_types(robot: Any) -> list[str]:
    joints = getattr(robot, "joints", None)
    if joints is None:
        return [""] * robot.dof
    return [str(getattr(j, "type", "")) for j in joints]


def _range_text(lo: float, hi: float, jtype: str) -> str:
    unit = "m" if jtype == "prismatic" else "rad"
    text = f"{lo:9.4g} .. {hi:<9.4g} {unit}"
    if unit == "rad" and math.isfinite(lo) and math.isfinite(hi):
        text += f"  ({math.degrees(lo):.1f}° .. {math.degrees(hi):.1f}°)"
    return text


def shape_text(shape: Any) -> str:
    """A collision shape in a few words, sizes in metres."""
    from actionframes.model.geometry import Box, Capsule, ConvexMesh, Cylinder, Mesh, Sphere

    if isinstance(shape, Box):
        return "box " + "×".join(f"{v:.3g}" for v in shape.size)
    if isinstance(shape, Sphere):
        return f"sphere r {shape.radius:.3g}"
    if isinstance(shape, (Capsule, Cylinder)):
        return f"{type(shape).__name__.lower()} r {shape.radius:.3g} l {shape.length:.3g}"
    if isinstance(shape, Mesh):
        return f"mesh {os.path.basename(shape.filename)}"
    if isinstance(shape, ConvexMesh):
        return f"convex hull of {len(shape.vertices)} vertices"
    return type(shape).__name__.lower()


def shape_json(collision: Any) -> dict[str, Any]:
    """A collision shape as JSON: its kind, its dimensions [m] and its pose in the body frame."""
    shape = collision.shape
    data: dict[str, Any] = {"shape": type(shape).__name__.lower()}
    for key in ("size", "radius", "length", "filename", "scale"):
        if hasattr(shape, key):
            data[key] = jsonable(getattr(shape, key))
    data["position"] = jsonable(np.asarray(collision.p, dtype=float))
    data["rotation"] = jsonable(np.asarray(collision.R, dtype=float))
    return data


def body_rows(robot: Any) -> list[dict[str, Any]]:
    """Per body of the robot (objects left out): name, parent body, the joint that attaches it
    (name and type; URDF fixed joints included), mass [kg], collision shapes, and whether it is
    a named frame (a massless body without shapes on a fixed joint, e.g. a sole or a tool tip)."""
    bodies = [b for b in getattr(robot, "bodies", ()) if not b.is_object]
    urdf_joints: dict[str, tuple[str, str]] = {}
    if getattr(robot, "urdf_path", None) is not None:
        from actionframes.model.urdf import parse_urdf

        urdf_joints = {j.child: (j.name, j.type) for j in parse_urdf(robot.urdf_path).joints}
    moving: dict[int, list[Any]] = {}
    for j in robot.joints:
        moving.setdefault(j.body, []).append(j)
    rows = []
    for b in bodies:
        joints = moving.get(b.index, [])
        if joints and all(j.virtual for j in joints):
            joint, jtype = "", "floating base"
        elif b.name in urdf_joints:
            joint, jtype = urdf_joints[b.name]
        elif joints:
            joint, jtype = joints[0].name, joints[0].type
        else:
            joint, jtype = "", "root"
        rows.append(
            {
                "name": b.name,
                "parent": robot.bodies[b.parent].name if b.parent >= 0 else None,
                "joint": joint or None,
                "joint_type": jtype,
                "mass": float(b.mass),
                "collisions": [shape_json(c) for c in b.collisions],
                "frame": jtype == "fixed" and b.mass == 0.0 and not b.collisions,
                "_shapes": ", ".join(shape_text(c.shape) for c in b.collisions),
            }
        )
    return rows


def cmd_info(args: argparse.Namespace, out: TextIO | None = None) -> int:
    from actionframes import load_robot

    out = sys.stdout if out is None else out
    if getattr(args, "home", None) is not None and getattr(args, "srdf", None) is None:
        raise ActionFramesError(f"--home {args.home!r} names a group_state of an SRDF: give --srdf FILE too")
    from actionframes.model.packages import resolve_uri

    def path(value: str | None, what: str) -> str | None:  # package:// URIs as a scenario takes them
        return str(resolve_uri(value, what=what)) if value is not None and value.startswith("package://") else value

    options: dict[str, Any] = {
        k: v
        for k, v in (
            ("srdf", path(getattr(args, "srdf", None), "SRDF")),
            ("home", getattr(args, "home", None)),
            ("floating_base", getattr(args, "floating_base", None)),
        )
        if v is not None
    }
    robot = load_robot(path(args.robot, "URDF") or args.robot, **options)
    warnings_ = [
        {
            "file": str(getattr(w, "file", "")),
            "element": str(getattr(w, "element", "")),
            "message": str(getattr(w, "message", w)),
        }
        for w in getattr(robot, "load_warnings", ())
    ]
    described = hasattr(robot, "bodies") and hasattr(robot, "kinematics")  # a Robot (a stand-in may lack them)
    home = home_rows(robot) if described else []
    feet = feet_rows(robot) if described else []
    names = list(robot.joint_names)
    q_min, q_max, q_home = (np.asarray(a, dtype=float) for a in (robot.q_min, robot.q_max, robot.q_home))
    controlled = np.asarray(getattr(robot, "controlled", np.ones(robot.dof, dtype=bool)), dtype=bool)
    types = _joint_types(robot)
    bodies = list(robot.body_names)
    rows = body_rows(robot) if hasattr(robot, "bodies") else []
    if args.json:
        _write_json(
            {
                "name": robot.name,
                "dof": int(robot.dof),
                "controlled_dof": int(controlled.sum()),
                "bodies": len(bodies),
                "body_names": bodies,
                "mass": float(robot.mass),
                "joints": [
                    {
                        "name": names[i],
                        "type": types[i],
                        "min": jsonable(q_min[i]),
                        "max": jsonable(q_max[i]),
                        "home": jsonable(q_home[i]),
                        "controlled": bool(controlled[i]),
                    }
                    for i in range(robot.dof)
                ],
                "body_details": [{k: v for k, v in r.items() if not k.startswith("_")} for r in rows],
                "frames": [{"name": r["name"], "parent": r["parent"]} for r in rows if r["frame"]],
                "load_warnings": warnings_,
                "home_positions": {r["name"]: r["position"] for r in home},
                "feet": feet,
            },
            out,
        )
        return 0
    out.write(f"robot:   {robot.name}\n")
    if warnings_:
        out.write(f"load warnings ({len(warnings_)}):\n")
        for w in warnings_:
            where = ", ".join(x for x in (os.path.basename(w["file"]), w["element"]) if x)
            out.write(f"  {where}: {w['message']}\n" if where else f"  {w['message']}\n")
    out.write(f"dof:     {robot.dof} ({int(controlled.sum())} controlled)\n")
    out.write(f"bodies:  {len(bodies)}\n")
    out.write(f"mass:    {float(robot.mass):.3f} kg\n")
    out.write("joints:\n")
    width = max((len(n) for n in names), default=4)
    for i, name in enumerate(names):
        flag = "" if controlled[i] else "  (not controlled)"
        out.write(
            f"  {i:3d}  {name:<{width}}  {_range_text(q_min[i], q_max[i], types[i])}  home {q_home[i]:.4g}{flag}\n"
        )
    if rows:
        out.write("bodies (name, parent, the joint attaching it, mass, collision shapes [m]):\n")
        w_name = max(len(r["name"]) for r in rows)
        w_parent = max(len(r["parent"] or "-") for r in rows)
        w_joint = max(len(f"{r['joint']} ({r['joint_type']})") for r in rows)
        for r in rows:
            joint = f"{r['joint']} ({r['joint_type']})" if r["joint"] else f"({r['joint_type']})"
            out.write(
                f"  {r['name']:<{w_name}}  {r['parent'] or '-':<{w_parent}}  {joint:<{w_joint}}  "
                f"{r['mass']:7.3f} kg  {r['_shapes'] or '-'}\n".rstrip()
                + "\n"
            )
        frames = [f"{r['name']} (on {r['parent']})" for r in rows if r["frame"]]
        out.write(f"frames:  {', '.join(frames) if frames else '(none)'}\n")
    if home:
        out.write("bodies at home (world position [m]):\n")
        w_name = max(len(r["name"]) for r in home)
        for r in home:
            x, y, z = r["position"]
            out.write(f"  {r['name']:<{w_name}}  {x:8.4f} {y:8.4f} {z:8.4f}\n")
    if described and robot.floating_base:
        if feet:
            out.write("feet (the bodies it stands on at home; sole tilt from flat):\n")
            for f in feet:
                tilt = "point foot" if f["tilt"] is None else f"tilt {f['tilt']:.4f} rad"
                out.write(f"  {f['name']}  {tilt}\n")
        else:
            out.write("feet:    (none: no collision geometry)\n")
    return 0


def home_rows(robot: Any) -> list[dict[str, Any]]:
    """Every body's world position [m] at the home pose (objects left out)."""
    kin = robot.kinematics(robot.q_home)
    return [
        {"name": b.name, "position": [float(v) for v in kin.position(b.index)]} for b in robot.bodies if not b.is_object
    ]


def feet_rows(robot: Any) -> list[dict[str, Any]]:
    """A floating robot's feet at home: the bodies it stands on, with their sole tilt [rad]
    (None for a point foot)."""
    if not robot.floating_base:
        return []
    from actionframes.model.placement import is_point_foot, sole_tilts, support_bodies

    names = support_bodies(robot, robot.q_home)
    tilts = {t.body: t.tilt for t in sole_tilts(robot, robot.q_home, [n for n in names if not is_point_foot(robot, n)])}
    return [{"name": n, "tilt": tilts.get(n)} for n in names]


# ----------------------------------------------------------------------------------------
# actionframes run SCENARIO / actionframes demo
# ----------------------------------------------------------------------------------------
def _add_run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--report", metavar="OUT.json", help="write the JSON report (verdicts, figures, time series)")
    p.add_argument(
        "--render",
        metavar="OUT.png|OUT.gif",
        action="append",
        help="write pictures (TinyRenderer, headless): .png a strip of key frames with their times, "
        ".gif an animation of the whole run with the time and the verdicts; may be repeated",
    )
    p.add_argument(
        "--html",
        metavar="OUT.html",
        help="write a self-contained HTML report: verdicts, figures, task-error and margin plots, "
        "the animation (opens offline)",
    )
    p.add_argument("--frames", type=int, metavar="N", help="key frames in the strip (default: the scenario's [render])")
    p.add_argument("--no-physics", action="store_true", help="run the controller only: no PyBullet, no checks")


def add_run_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "run",
        help="run a scenario headless and check it in physics",
        description="Run a scenario file (TOML): the controller drives the robot in PyBullet (DIRECT mode) and "
        "the validators judge balance, collisions and tracking. Exit status 0 when every check "
        "passes, 1 when a physics check fails or none ran, 2 for bad input (checked before the run, "
        "output paths included), 3 for an internal error, 130 when interrupted. The file format: "
        "`actionframes run --help-format`.",
    )
    p.add_argument("scenario", metavar="SCENARIO", nargs="?", help="a scenario file (.toml)")
    p.add_argument(
        "--help-format",
        action="store_true",
        help="print the scenario file format (every table and key, with defaults and units) and exit",
    )
    _add_run_options(p)
    p.set_defaults(func=cmd_run)


_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`(~?)([^`<]*?)\s*(<[^`>]*>)?`")


def plain_text(doc: str) -> str:
    """reStructuredText as plain text: roles (:class:`~a.B` → B, :func:`text <a.f>` → text,
    :mod:`a.b` → a.b), ``literals`` → literals, a paragraph's closing "::" → ":"."""

    def role(m: re.Match) -> str:
        tilde, text, target = m.groups()
        return text.rsplit(".", 1)[-1] if tilde and not target else text

    out = _ROLE.sub(role, doc).replace("``", "")
    return re.sub(r"(\S)::$", r"\1:", out, flags=re.M)


def _toml(value: Any) -> str:
    """A default value as TOML writes it (lists for sequences, true / false)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return json.dumps(value) if isinstance(value, str) else repr(value)


def validator_keys() -> str:
    """Every validator's keys under [validators] with their defaults (thresholds) and meaning."""
    from actionframes import registry
    from actionframes.physics.validators import VALIDATORS

    lines = [
        "Validators: the keys of each table under [validators], with their defaults (e.g.",
        "balance = { min_cop_margin = 0.02 }):",
        "",
    ]
    for name, cls in VALIDATORS.items():
        lines.append(f"  {name}")
        for p in registry.parameters(cls):
            default = "(required)" if p.required else "(unset)" if p.default is None else _toml(p.default)
            lines.append(f"    {p.name} = {default}")
            words, line = plain_text(p.description).split(), "        "
            for w in words:
                if len(line) + len(w) > 90:
                    lines.append(line.rstrip())
                    line = "        "
                line += w + " "
            if words:
                lines.append(line.rstrip())
        lines.append("")
    return "\n".join(lines)


def scenario_format() -> str:
    """The scenario file format as plain text: the documentation of
    :mod:`actionframes.scenario.definition`, then every validator's keys and thresholds."""
    from actionframes.scenario import definition as scenario

    return plain_text((scenario.__doc__ or "").strip()) + "\n\n" + validator_keys().rstrip() + "\n"


def cmd_run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    from actionframes.run.runner import run_file

    if getattr(args, "help_format", False):
        (sys.stdout if out is None else out).write(scenario_format())
        return 0
    if args.scenario is None:
        raise ActionFramesError("run needs a SCENARIO file (or --help-format for the file format)")
    if args.frames is not None and not 1 <= args.frames <= MAX_FRAMES:  # as [render] frames
        raise ActionFramesError(f"--frames must be in [1, {MAX_FRAMES}], got {args.frames}")
    return run_file(
        args.scenario,
        report=args.report,
        render=args.render,
        physics=not args.no_physics,
        frames=args.frames,
        html=args.html,
    )


def add_demo_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "demo",
        help="run the showcase scenario shipped with the package",
        description="Run actionframes/scenarios/demo.toml: the humanoid looks at a ball and reaches for it "
        "while keeping its balance, checked in PyBullet. Same options and exit status as `run`.",
    )
    _add_run_options(p)
    p.set_defaults(func=cmd_demo)


def cmd_demo(args: argparse.Namespace) -> int:
    from importlib import resources

    args.scenario = str(resources.files("actionframes") / "scenarios" / "demo.toml")
    return cmd_run(args)


# ----------------------------------------------------------------------------------------
# actionframes sweep SWEEP.toml --out DIR
# ----------------------------------------------------------------------------------------
def add_sweep_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="run many variants of a scenario in parallel (Dask) and map the results",
        description="Run every variant of a sweep file (TOML: a scenario and axes of values for its keys) "
        "headless, in parallel on a local Dask cluster (default: one worker per core), on an existing "
        "cluster (--scheduler) or in this process (--workers 1). Writes DIR/results.csv (a row per "
        "variant), DIR/reports/<variant>.json and DIR/map.png. Exit status 0 when every variant "
        "passed, 1 when one failed a check, 2 for bad input (nothing runs) or a variant whose scenario "
        "was rejected, 3 when one crashed or timed out (each is recorded; the others still run).",
    )
    p.add_argument("sweep", metavar="SWEEP", help="a sweep file (.toml)")
    p.add_argument("--out", required=True, metavar="DIR", help="the results folder (made if missing)")
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of the local Dask cluster (default: one per core); 1 runs in-process",
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--resume", action="store_true", help="keep the variants DIR has verdicts for, run the rest")
    p.add_argument("--no-physics", action="store_true", help="run the controllers only: no PyBullet, no checks")
    p.set_defaults(func=cmd_sweep)


def cmd_sweep(args: argparse.Namespace) -> int:
    from actionframes.sweep import definition as sweep
    from actionframes.sweep import execution as sweep_run

    loaded = sweep.load(args.sweep)
    result = sweep_run.run_sweep(
        loaded,
        args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        resume=args.resume,
        physics=not args.no_physics,
        progress=sys.stderr,
    )
    print(sweep_run.summary(result, loaded))
    return result.status


# ----------------------------------------------------------------------------------------
# the parser and main
# ----------------------------------------------------------------------------------------
#: One function per subcommand, each adding its parser (``run`` and ``demo`` go here too).
SUBCOMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    add_plugins_parser,
    add_info_parser,
    add_run_parser,
    add_demo_parser,
    add_sweep_parser,
]


def _exit_status_text() -> str:
    return "exit status:\n" + "\n".join(f"  {code:<4} {text}" for code, text in EXIT_STATUSES.items())


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand of :data:`SUBCOMMANDS`."""
    try:
        from actionframes import __version__ as version
    except ImportError:  # pragma: no cover - package __init__ not importable
        version = "unknown"
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Whole-body motion control of redundant robots in action-oriented frames of reference.",
        epilog=_exit_status_text(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {version}")
    parser.add_argument(
        "--debug",
        action="store_true",
        help=f"show the traceback of an internal error (also {DEBUG_ENV}=1); allowed anywhere",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", title="commands")
    sub.required = True
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def _debug_wanted(argv: list[str]) -> tuple[bool, list[str]]:
    """Whether ``--debug`` (anywhere before ``--``) or ``ACTIONFRAMES_DEBUG`` asks for
    tracebacks, and the arguments without ``--debug``."""
    end = argv.index("--") if "--" in argv else len(argv)
    flag = "--debug" in argv[:end]
    rest = [a for a in argv[:end] if a != "--debug"] + argv[end:]
    env = os.environ.get(DEBUG_ENV, "").strip().lower() not in ("", "0", "false", "no", "off")
    return flag or env, rest


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, so that Python's flush at exit raises no second error."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """Set-up warnings as ``actionframes: warning: ...`` lines on stderr; others as Python shows them."""
    from actionframes.scenario.setup_checks import SetupWarning

    if issubclass(category, SetupWarning):
        print(f"{PROG}: warning: {one_line(message)}", file=sys.stderr if file is None else file)
    else:
        (file or sys.stderr).write(warnings.formatwarning(message, category, filename, lineno, line))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line tool; returns the exit status (see :data:`EXIT_STATUSES`).

    Args:
        argv: the arguments after the program name (default: ``sys.argv[1:]``).
    """
    debug, argv = _debug_wanted(list(sys.argv[1:] if argv is None else argv))
    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help, --version, usage errors: argparse has printed
            return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning  # a set-up warning as one line
            return int(args.func(args) or 0)
    except ActionFramesError as exc:
        if debug:
            traceback.print_exc()
        print(f"{PROG}: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return main_interrupted()
    except BrokenPipeError:  # e.g. `actionframes plugins | head`: stop quietly
        _quiet_stdout()
        return 1
    except (Exception, SystemExit) as exc:  # a bug: one line, never the "check failed" status
        if _interrupted(exc):  # Ctrl-C inside a compiled kernel comes back as a SystemError
            return main_interrupted()
        if debug:
            traceback.print_exc()
        where = "" if debug else f"; run again with --debug (or {DEBUG_ENV}=1) for the traceback"
        print(
            f"{PROG}: internal error: {type(exc).__name__}: {one_line(exc) or '(no message)'}{where}; please report it",
            file=sys.stderr,
        )
        return 3


def _interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` was caused by a KeyboardInterrupt (numba's dispatcher turns one raised
    inside a compiled call into "SystemError: ... returned a result with an exception set")."""
    seen: set[int] = set()
    cause: BaseException | None = exc
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            return True
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
    return False


def main_interrupted() -> int:
    """Ctrl-C: one line on stderr (past a progress bar), status 130."""
    after_bar = "\n" if getattr(sys.stderr, "isatty", lambda: False)() else ""
    print(f"{after_bar}{PROG}: interrupted", file=sys.stderr)
    return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
