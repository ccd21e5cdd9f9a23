"""Walks judged in PyBullet: the balance check follows the contact schedule, and fails when it must."""

from __future__ import annotations

from pathlib import Path

import pytest

from actionframes.run.runner import run, summary
from actionframes.scenario.definition import load

HERE = Path(__file__).parent
SCENARIOS = HERE / "scenarios"
EXAMPLES = HERE.parent / "examples"


def _verdicts(path: Path):
    result = run(load(path))
    return result, {v.name: v for v in result.verdicts}


@pytest.fixture(scope="module")
def three_steps():
    return _verdicts(SCENARIOS / "walk_three_steps.toml")


def test_three_steps_land_where_planned(three_steps):
    result, v = three_steps
    balance = v["balance"].figures
    gait = balance["gait"]
    assert v["tracking"].passed and v["collisions"].passed
    assert not balance["fell"] and balance["unsupported_at"] is None
    assert balance["min_cop_margin"] > 0.0  # the CoP never leaves the scheduled support
    assert [s["index"] for s in gait["footsteps"]] == [0, 1, 2, 3]
    assert gait["max_placement_error"] < 0.005
    assert gait["max_touchdown_delay"] < 0.1
    assert balance["max_slip"] < 0.002 and balance["max_lift"] < 0.002  # stance feet planted
    labels = [p["phase"] for p in gait["phases"]]
    assert labels[:3] == ["start", "step 0", "double support 0"] and labels[-2:] == ["end", "settle"]
    assert all(p["min_cop_margin"] is not None for p in gait["phases"])
    assert "min CoP margin per phase" in summary(result)


def test_the_walk_with_motors_off_fails_balance():
    _, v = _verdicts(SCENARIOS / "walk_motors_off.toml")
    assert not v["balance"].passed and v["balance"].figures["fell"]


def test_steps_too_long_for_their_timing_fail_balance():
    _, v = _verdicts(SCENARIOS / "walk_step_too_long.toml")
    balance = v["balance"]
    assert not balance.passed
    assert balance.figures["fell"] or balance.figures["unsupported_at"] is not None
    assert balance.figures["gait"]["max_placement_error"] > 0.03


def test_the_schedule_tells_the_swing_foot_from_a_planted_one():
    """The feet that must be down, and those that may be, around a scheduled change of support."""
    from actionframes.physics.validators.balance import GaitRecord
    from actionframes.walking import ContactInterval, ContactSchedule

    both = ("l", "r")
    schedule = ContactSchedule(
        {"left": "l", "right": "r"},
        (
            ContactInterval(0.0, 1.0, both, "start"),
            ContactInterval(1.0, 1.6, ("l",), "step 0"),
            ContactInterval(1.6, float("inf"), both, "end"),
        ),
        (),
        {"left": 0.08, "right": 0.08},
    )
    gait = GaitRecord(schedule, ["l", "r"], transition=0.05)
    assert gait.meant(0.5) == ({"l", "r"}, {"l", "r"})
    assert gait.meant(1.3) == ({"l"}, {"l"})  # mid-swing: r may lift, and must not carry load
    assert gait.meant(0.97) == ({"l"}, {"l", "r"})  # lifting off: r may be up or down
    assert gait.meant(1.62) == ({"l"}, {"l", "r"})  # touching down
    with pytest.raises(Exception, match="not among the feet"):
        GaitRecord(schedule, ["l"], transition=0.05)


WALKING_EXAMPLES = [
    "walk_forward.toml",
    "walk_turn_in_place.toml",
    "walk_sideways.toml",
    pytest.param("g1_walk_forward.toml", marks=pytest.mark.real_robot),
    pytest.param("g1_walk_turn_in_place.toml", marks=pytest.mark.real_robot),
    pytest.param("g1_walk_sideways.toml", marks=pytest.mark.real_robot),
]


@pytest.mark.slow
@pytest.mark.physics
@pytest.mark.parametrize("name", WALKING_EXAMPLES)
def test_the_walking_examples_pass_every_check(name):
    """Each walking example starts from standing, walks, stops, and passes every default
    check; the report lists planned against actual footsteps and the CoP margin per phase."""
    result, v = _verdicts(EXAMPLES / name)
    assert set(v) == {"balance", "collisions", "tracking", "goals"}
    assert all(verdict.passed for verdict in v.values()), [f for verdict in v.values() for f in verdict.failures]
    balance = v["balance"].figures
    assert balance["min_cop_margin"] >= balance["thresholds"]["min_cop_margin"]
    gait = balance["gait"]
    assert gait["max_placement_error"] < 0.02
    assert all(s["touchdown"] is not None for s in gait["footsteps"])
    assert all(p["min_cop_margin"] is not None for p in gait["phases"])
    text = summary(result)
    assert "planned → actual" in text and "min CoP margin per phase" in text


@pytest.mark.slow
@pytest.mark.physics
def test_the_walk_without_the_legs_deflection_lands_early_and_fails_the_turn():
    """The deflection the turn allows for is what makes it pass: without it each swing foot
    lands while still descending, the weight jumps onto it and the CoP reaches an edge."""
    import tomllib

    from actionframes.scenario.definition import parse

    raw = (EXAMPLES / "walk_turn_in_place.toml").read_text()
    assert tomllib.loads(raw)["walk"]["deflection"] > 0
    rigid = "\n".join(line for line in raw.splitlines() if not line.startswith("deflection"))
    result = run(parse(rigid))
    balance = next(x for x in result.verdicts if x.name == "balance")
    assert not balance.passed
    assert balance.figures["min_cop_margin"] < 0.005
    delays = [s["touchdown_delay"] for s in balance.figures["gait"]["footsteps"]]
    assert max(delays) < 0.0  # every foot met the floor early
