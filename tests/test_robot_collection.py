"""Robots of many kinds from the example-robot-data collection, beyond the G1, Talos and the
Panda: each stands (or holds its fixed base) and moves under every default physics check, and
the legged ones fail balance with their motors off.

Each is a scenario written as a new user would (the recipe of the user guide): the URDF by
``package://`` URI, floating or not, the feet held by ``position`` tasks (point feet) or
``pose`` tasks (soles), the COM (x y) over the ``support`` frame between the feet, and a
motion given as an ``offset`` from the start value, so no start value is looked up.
"""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from actionframes.run import runner
from actionframes.scenario import definition as sc

ERD = "package://example-robot-data/robots/"


@dataclass(frozen=True)
class Case:
    """One robot and what it does: ``feet`` held (point feet by position, soles by pose), the
    body ``moved`` by ``offset`` [m] from where it starts (its task's components ``xyz`` or
    ``z``), ``robot`` lines for the [robot] table and ``extra`` TOML lines."""

    kind: str
    urdf: str
    moved: str
    offset: tuple[float, ...]
    floating: bool = False
    feet: tuple[str, ...] = ()
    soles: bool = False
    components: str = "xyz"
    robot: str = ""
    extra: str = ""
    duration: float = 2.5


CASES = {
    "quadruped": Case(
        "quadruped (ANYmal B, 30 kg)",
        "anymal_b_simple_description/robots/anymal.urdf",
        "base",
        (0.0, 0.0, -0.04),
        floating=True,
        feet=("LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"),
    ),
    "legged_manipulator": Case(
        "legged manipulator (ANYmal B with a Kinova arm)",
        "anymal_b_simple_description/robots/anymal-kinova.urdf",
        "j2s6s200_end_effector",
        (0.1, 0.0, 0.05),
        floating=True,
        feet=("LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"),
    ),
    # iCub's root_link has x backward: the collection's SRDF pose turns it to face +x (and holds the arms
    # off the thighs, into which they hang at q = 0). Not up: leaning back 0.03 rad, the lap belt's collision
    # hull (torso_1) enters the hips' (l_hip_1, r_hip_1), 40 mm deep at torso_pitch's lower limit.
    "child_humanoid": Case(
        "child-size humanoid (iCub, 1 m)",
        "icub_description/robots/icub_reduced.urdf",
        "r_gripper",
        (0.06, 0.0, 0.0),
        floating=True,
        feet=("l_sole", "r_sole"),
        soles=True,
        robot=f'srdf = "{ERD}icub_description/srdf/icub.srdf"\nhome = "half_sitting"',
    ),
    "mobile_manipulator": Case(
        "mobile manipulator (TIAGo Pro, base held)",
        "tiago_pro_description/robots/tiago_pro.urdf",
        "arm_right_tool_link",
        (0.0, -0.06, 0.06),
    ),
    "hand": Case(
        "hand (the TriFinger edu finger)",
        "finger_edu_description/robots/finger_edu.urdf",
        "finger_tip_link",
        (0.03, 0.02, 0.03),  # bent as it works, its tip above the floor (straight it reaches into it)
        robot="[robot.initial]\nfinger_upper_to_middle_joint = 0.9\nfinger_middle_to_lower_joint = -1.7",
    ),
    "arm": Case("arm (Unitree Z1)", "z1_description/urdf/z1.urdf", "gripperMover", (0.08, 0.05, 0.06)),
    # bent: a straight finger cannot move its tip sideways or along itself (the Jacobian's rows are zero)
    "allegro_hand": Case(
        "hand (Allegro, right)",
        "allegro_hand_description/urdf/allegro_right_hand.urdf",
        "link_3.0_tip",
        (0.0, 0.01, 0.01),
        robot='base_pose = [0, 0, 0.3, 0, 0, 0]\n[robot.initial]\n"joint_1.0" = 0.5\n'
        '"joint_2.0" = 0.5\n"joint_3.0" = 0.5',
    ),
}


def scenario_text(case: Case, *, motors: bool = True, duration: float | None = None) -> str:
    """The scenario of a case: stand (or hold the base) 0.5 s, move over 1 s, hold."""
    lines = [
        "[robot]",
        f'urdf = "{ERD}{case.urdf}"',
        f"floating_base = {str(case.floating).lower()}",
        case.robot,
        "",
        "[simulation]",
        f"duration = {duration or case.duration}",
        "control_rate = 250",
        "physics_rate = 1000",
    ]
    if not motors:
        lines.append("motors = false")
    for foot in case.feet:
        lines += [
            "",
            "[[tasks]]",
            f'name = "{foot}"',
            f'type = "{"pose" if case.soles else "position"}"',
            f'effector = "{foot}"',
        ]
    if case.feet:
        feet = ", ".join(f'"{f}"' for f in case.feet)
        pair = f', heading = ["{case.feet[0]}", "{case.feet[1]}"]' if len(case.feet) > 2 else ""
        lines += [
            "",
            "[[tasks]]",
            'name = "balance"',
            'type = "com"',
            f'reference = {{ frame = "support", feet = [{feet}]{pair} }}',
            'components = "xy"',
        ]
    offset = ", ".join(repr(v) for v in case.offset)
    lines += [
        "",
        "[[tasks]]",
        'name = "move"',
        'type = "position"',
        f'effector = "{case.moved}"',
        f'components = "{case.components}"',
        f"schedule = [{{ time = 0.5, offset = [{offset}], duration = 1.0 }}]",
    ]
    lines += ["", "[[criteria]]", 'type = "joint_limits"', 'q0 = "home"', "alpha = 1.0", case.extra]
    return "\n".join(lines) + "\n"


def run(case: Case, **kwargs) -> runner.RunResult:
    return runner.run(sc.parse(scenario_text(case, **kwargs), path=f"{case.urdf.split('/')[-1]}.toml"))


@pytest.mark.parametrize("name", CASES)
def test_stands_or_holds_its_base_and_moves_under_every_check(name):
    case = CASES[name]
    result = run(case)
    assert [v.name for v in result.verdicts] == ["balance", "collisions", "tracking", "goals"]
    for v in result.verdicts:
        assert v.passed, (case.kind, v.name, v.failures)
    move = result.report["tasks"]["move"]
    size = sum(v * v for v in case.offset) ** 0.5
    assert move["max_error"] == pytest.approx(size, rel=0.05) and move["final_error"] < 0.005, move  # it moved
    if name == "allegro_hand":  # the URDF's finger damping, PyBullet's explicit step would spin them away
        caps = {d["joint"] for d in result.report["simulation"]["damping_caps"]}
        assert {"joint_1.0", "joint_2.0", "joint_3.0"} <= caps, caps
    balance = result.verdicts[0].figures
    if case.floating:
        assert balance["min_cop_margin"] > 0.01 and balance["max_slip"] < 0.01
    else:
        assert balance["applicable"] is False  # a fixed base has nothing to balance


@pytest.mark.parametrize("name", [n for n, c in CASES.items() if c.floating])
def test_with_its_motors_off_the_balance_check_fails(name):
    result = run(CASES[name], motors=False, duration=1.5)
    balance = result.verdicts[0]
    assert balance.name == "balance" and not balance.passed, balance.figures
