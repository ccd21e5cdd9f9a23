"""Every registered plugin passes the conformance checks of ``actionframes.testing``.

Parametrised over what the registry finds, so a plugin is tested the day it is
registered: the class contract (base class, no abstract method, documented keyword
parameters) for every one, and the numeric check (task Jacobian vs finite differences of
its own error function, criterion gradient vs finite differences of its cost, frame
Jacobians vs finite differences of its pose) for every one that has an example below.

To register a built-in plugin, add an entry to ``EXAMPLES``: a built-in without one is a
test failure (the table cannot go stale), and so is an entry for a name that is no longer
registered. Third-party plugins that happen to be installed are checked when
``THIRD_PARTY_EXAMPLES`` has an entry for them and skipped otherwise.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import pytest

import actionframes
from actionframes import registry
from actionframes.registry import CRITERIA, FRAMES, TASKS, PluginRecord
from actionframes.testing import check_conformance, check_plugin_class


@dataclass(frozen=True)
class Example:
    """One way to construct a plugin for the numeric check.

    Attributes:
        params: keyword parameters, or a function robot → keyword parameters.
        robot: shipped robot name (or URDF path) to check on.
        check: extra keyword arguments of the check (``configurations``, ``rtol``, ``atol``, ``delta``).
    """

    params: Mapping[str, Any] | Callable[[Any], Mapping[str, Any]] = field(default_factory=dict)
    robot: str = "humanoid"
    check: Mapping[str, Any] = field(default_factory=dict)


Entry = Mapping[str, Any] | Example | list

#: (group, entry point name) → parameters (a dict), an Example, or a list of Examples,
#: for every plugin of the ``actionframes`` distribution.
EXAMPLES: dict[tuple[str, str], Entry] = {
    # (TASKS, "position"): [Example({"body": "l_hand_tip"}), Example({"body": "head", "reference": "l_sole"})],
    # (CRITERIA, "joint_limits"): {},
    # (FRAMES, "body"): {"body": "head", "offset": (0.1, 0.0, 0.0)},
    # task descriptors and reference frames of issue 4 (paper §2, §4)
    (TASKS, "position"): [
        Example({"effector": "l_hand_tip"}),
        Example({"effector": "l_hand", "point": (0.05, 0.0, 0.0), "reference": "head", "components": "yz"}),
        Example({"effector": "l_hand", "reference": "r_hand", "expressed_in": "head"}),
        Example({"effector": "r_hand_tip", "reference": "support", "expressed_in": "gaze", "components": "xz"}),
        Example({"effector": "tip", "components": "xy"}, robot="planar_arm"),
    ],
    (TASKS, "euler"): [
        Example({"effector": "l_hand", "reference": "r_hand"}),
        Example({"effector": "head", "reference": "support"}),
    ],
    (TASKS, "polar"): [
        Example({"effector": "l_hand", "axis": "x", "reference": "head"}),
        Example({"effector": "r_hand", "axis": (0.0, 1.0, 1.0)}),
    ],
    (TASKS, "inclination"): [
        Example({"effector": "upper_body"}),
        Example({"effector": "l_hand", "axis": "x", "reference": "head", "reference_axis": "y"}),
    ],
    (TASKS, "com"): [
        Example({}),
        Example({"components": "xy", "reference": "support"}),
        Example({"root": "l_shoulder_pitch_link", "reference": "upper_body", "expressed_in": "head"}),
    ],
    (TASKS, "joint"): [Example({"joints": ["head_pan", "l_knee"]})],
    (TASKS, "linear_momentum"): [Example({}), Example({"root": "l_hip_yaw_link", "components": "z"})],
    (TASKS, "angular_momentum"): [Example({}), Example({"components": "xz", "expressed_in": "support"})],
    (TASKS, "pose"): [
        Example({"effector": "l_sole"}),
        Example({"effector": "l_hand", "point": (0.1, 0.0, 0.0), "reference": "r_hand"}),
    ],
    # whole-body control of issue 5: the distance task and the null-space criteria (paper §3)
    (TASKS, "distance"): [
        Example({"effector": "r_hand", "reference": "upper_body"}),
        Example({"effector": "l_forearm", "reference": "r_thigh", "target": 0.05}),
    ],
    (CRITERIA, "joint_limits"): [Example({}), Example({"joints": ["r_elbow", "l_knee"], "q0": {"r_elbow": -0.4}})],
    (CRITERIA, "rest_posture"): [Example({}), Example({"joint_weights": {"head_pan": 2.0}, "normalize": False})],
    (CRITERIA, "collision"): [
        Example(
            {
                "groups": [["r_upper_arm", "r_forearm", "r_hand"], ["upper_body", "l_thigh", "r_thigh", "head"]],
                "d_B": 0.3,
            },
            check={"configurations": 8},
        ),
        Example(
            {"pairs": [["l_hand", "r_hand", 2.0], ["l_foot", "r_foot"]], "d_B": 0.5, "s": 10.0, "center_weight": 1.0}
        ),
    ],
    (FRAMES, "world"): {},
    (FRAMES, "body"): [
        Example({"body": "l_hand", "position": (0.1, 0.0, 0.0), "rpy": (0.1, 0.2, 0.3)}),
        Example({"body": "tip"}, robot="planar_arm"),
    ],
    (FRAMES, "support"): {},
    (FRAMES, "gaze"): [Example({}), Example({"position": (0.05, 0.03, 0.0)})],
    (FRAMES, "com"): [Example({}), Example({"root": "r_shoulder_pitch_link"})],
}

#: The same for third-party plugins we know (checked when installed, never stale).
THIRD_PARTY_EXAMPLES: dict[tuple[str, str], Entry] = {
    (TASKS, "height"): [Example({"body": "head", "point": (0.06, 0.0, 0.05)}), Example({"body": "l_sole"})],
}


def _examples(entry: Entry) -> list[Example]:
    if isinstance(entry, Example):
        return [entry]
    if isinstance(entry, list):
        return [e if isinstance(e, Example) else Example(e) for e in entry]
    return [Example(entry)]


def _records() -> list[PluginRecord]:
    registry.refresh()
    return [r for g in registry.GROUPS for r in registry.find(g)]


RECORDS = _records()
IDS = [f"{r.group.rsplit('.', 1)[-1]}:{r.name}:{r.distribution}" for r in RECORDS]

_robots: dict[str, Any] = {}


def _robot(name: str):
    if name not in _robots:
        _robots[name] = actionframes.load_robot(name)
    return _robots[name]


@pytest.mark.parametrize("record", RECORDS, ids=IDS)
def test_plugin_class_contract(record: PluginRecord):
    cls = registry.load_record(record)
    check_plugin_class(cls, record.group)


@pytest.mark.parametrize("record", RECORDS, ids=IDS)
def test_plugin_numeric_conformance(record: PluginRecord):
    key = (record.group, record.name)
    if record.builtin:
        assert key in EXAMPLES, (
            f"built-in plugin {record.label} has no entry in EXAMPLES of tests/test_conformance.py; "
            f"add the keyword parameters to construct it with, so its derivatives are checked"
        )
        entry = EXAMPLES[key]
    elif key in THIRD_PARTY_EXAMPLES:
        entry = THIRD_PARTY_EXAMPLES[key]
    else:
        pytest.skip(f"third-party plugin {record.label} has no entry in THIRD_PARTY_EXAMPLES")
    cls = registry.load_record(record)
    examples = _examples(entry)
    assert examples, f"the EXAMPLES entry of {record.label} is empty"
    for example in examples:
        robot = _robot(example.robot)
        params = example.params(robot) if callable(example.params) else example.params
        plugin = cls(robot, **params)
        report = check_conformance(plugin, robot, **dict(example.check))
        assert report.passed and report.entries > 0


def test_examples_table_is_not_stale():
    builtin = {(r.group, r.name) for r in RECORDS if r.builtin}
    stale = sorted(set(EXAMPLES) - builtin)
    assert not stale, f"EXAMPLES has entries for plugins that are not registered built-ins: {stale}"
    assert all(g in registry.GROUPS for g, _ in THIRD_PARTY_EXAMPLES)
