"""Each physics validator can fail and can pass (docs/design.md §7: a check that cannot fail proves nothing).

The motions are joint targets computed directly (no controller): the home pose held, the
motors off, a smooth lateral weight shift, a lateral sway far too fast for the humanoid, and
the right arm driven into the torso. The commanded floating base is the one that keeps the
left sole where it is, as a controller holding the feet would command.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import actionframes as af
from actionframes.errors import ParameterError, UnknownNameError
from actionframes.physics import Simulation
from actionframes.physics.validators import (
    VALIDATORS,
    BalanceValidator,
    CollisionValidator,
    TrackingValidator,
    Verdict,
)
from actionframes.physics.validators.balance import convex_hull, polygon_margin
from actionframes.scenario import definition as scenario
from actionframes.spatial import matrix_to_xyz_euler

ROBOT = af.load_robot("humanoid")
HOME = ROBOT.q_home
J = ROBOT.joint_index
_K0 = ROBOT.kinematics(HOME)
_SOLE = (_K0.rotation("l_sole").copy(), _K0.position("l_sole").copy())


def stance(q):
    """q with the floating base that keeps the left sole at its home pose."""
    q = q.copy()
    k = ROBOT.kinematics(q)
    Rs, ps = k.rotation("l_sole"), k.position("l_sole")
    R_rel, p_rel = Rs.T @ k.rotation("upper_body"), Rs.T @ (k.position("upper_body") - ps)
    R0, p0 = _SOLE
    q[:3] = p0 + R0 @ p_rel
    q[3:6] = matrix_to_xyz_euler(R0 @ R_rel)
    return q


def lateral(s, sd):
    """Hip roll s and ankle roll −s on both legs: the pelvis moves sideways over flat feet."""
    q, qd = HOME.copy(), np.zeros(ROBOT.dof)
    for side in "lr":
        q[J(f"{side}_hip_roll")] += s
        q[J(f"{side}_ankle_roll")] -= s
        qd[J(f"{side}_hip_roll")] += sd
        qd[J(f"{side}_ankle_roll")] -= sd
    return stance(q), qd


def weight_shift(t, amplitude=0.1, start=0.2, length=1.5):
    u = min(max((t - start) / length, 0.0), 1.0)
    s = amplitude * (0.5 - 0.5 * math.cos(math.pi * u))
    sd = amplitude * 0.5 * math.pi / length * math.sin(math.pi * u) if 0 < u < 1 else 0.0
    return lateral(s, sd)


def fast_sway(t, frequency=1.5, amplitude=0.12, ramp=0.5):
    u = min(t / ramp, 1.0)
    r, rd = u * u * (3 - 2 * u), (6 * u - 6 * u * u) / ramp if u < 1 else 0.0
    w = 2 * math.pi * frequency
    return lateral(amplitude * r * math.sin(w * t), amplitude * (rd * math.sin(w * t) + r * w * math.cos(w * t)))


def hand_into_torso(t):
    a = min(t, 1.0)
    q = HOME.copy()
    q[J("r_shoulder_pitch")] -= 0.6 * a
    q[J("r_shoulder_roll")] += 1.0 * a
    q[J("r_shoulder_yaw")] += 0.5 * a
    q[J("r_elbow")] = -0.5 - 1.5 * a
    return q, np.zeros(ROBOT.dof)


def hold(t):
    return HOME, np.zeros(ROBOT.dof)


def simulate(motion, duration, *, rate=1000, motors=True, validators=None, every=1):
    """Run joint targets through the simulation; the verdicts by validator name."""
    validators = validators or [BalanceValidator(), CollisionValidator(), TrackingValidator()]
    with Simulation(ROBOT, time_step=1.0 / rate) as sim:
        sim.reset(HOME)
        if not motors:
            sim.disable_motors()
        for v in validators:
            v.start(sim)
        for k in range(int(round(duration * rate))):
            q, qd = motion((k + 1) / rate)
            sim.command(q, qd)
            sim.step()
            if (k + 1) % every == 0:
                for v in validators:
                    v.update(sim, sim.t)
        return {v.name: v.verdict() for v in validators}


# -- the cases of the issue -------------------------------------------------------------
@pytest.mark.parametrize("rate", [1000, 240])
def test_quiet_stand_passes_every_check(rate):
    verdicts = simulate(hold, 2.0, rate=rate)
    for verdict in verdicts.values():
        assert verdict.passed, verdict.summary
    balance = verdicts["balance"].figures
    assert balance["min_cop_margin"] > 0.05
    assert balance["min_com_margin"] > 0.05
    assert balance["max_slip"] < 0.002 and balance["max_lift"] < 0.002
    assert verdicts["tracking"].figures["max_joint_error"] < 0.01


@pytest.mark.parametrize("rate", [1000, 240])
def test_slow_weight_shift_passes_every_check(rate):
    verdicts = simulate(weight_shift, 2.5, rate=rate, every=4 if rate == 1000 else 1)
    for verdict in verdicts.values():
        assert verdict.passed, verdict.summary
    series = verdicts["balance"].series
    assert series["com_y"].min() < -0.04  # the weight did shift, towards the right foot
    assert verdicts["balance"].figures["min_cop_margin"] > 0.03


def test_motors_off_fall_is_detected():
    verdicts = simulate(hold, 1.0, rate=240, motors=False)
    balance = verdicts["balance"]
    assert not balance.passed
    assert balance.figures["fell"] and balance.figures["fell_at"] < 0.5
    assert balance.figures["max_height_drop"] > 0.3
    assert any("fell" in f for f in balance.failures)
    assert not verdicts["tracking"].passed


def test_sway_too_fast_fails_the_margin_before_the_fall():
    verdicts = simulate(fast_sway, 3.0, rate=1000, every=4)
    balance = verdicts["balance"]
    assert not balance.passed
    f = balance.figures
    assert f["cop_margin_failed_at"] is not None and f["fell_at"] is not None
    assert f["cop_margin_failed_at"] < f["fell_at"] - 0.5, f
    assert f["min_cop_margin"] < 0.01


def test_hand_driven_into_the_torso_is_a_self_collision():
    verdicts = simulate(hand_into_torso, 1.5, rate=240)
    collisions = verdicts["collisions"]
    assert not collisions.passed
    pairs = {tuple(e["bodies"]) for e in collisions.events}
    assert any("upper_body" in p and any(b.startswith("r_") and b != "r_foot" for b in p) for p in pairs), pairs
    event = collisions.events[0]
    assert {"bodies", "first_time", "max_depth", "last_time"} <= set(event)
    assert 0.0 < event["first_time"] < 1.5 and event["max_depth"] >= 0.0
    assert collisions.figures["violating_pairs"] == len(collisions.events)
    # the arm is stopped by the torso, so it does not reach its targets either
    assert not verdicts["tracking"].passed
    assert verdicts["balance"].passed, verdicts["balance"].summary


# -- details -------------------------------------------------------------------------------
def test_allowed_pairs_and_monitored_distances():
    validators = [
        CollisionValidator(
            allowed=[["r_forearm", "*"], ["r_hand", "upper_body"]],
            pairs=[["r_hand", "upper_body"], ["l_hand", "l_thigh"]],
            min_distance=0.0,
        )
    ]
    verdict = simulate(hand_into_torso, 1.5, rate=240, validators=validators)["collisions"]
    bodies = {b for e in verdict.events for b in e["bodies"]}
    assert "r_forearm" not in bodies
    distances = verdict.figures["min_distances"]
    assert set(distances) == {"r_hand|upper_body", "l_hand|l_thigh"}
    assert distances["l_hand|l_thigh"] > 0.0
    assert len(verdict.series["distance:r_hand|upper_body"]) == len(verdict.series["t"])


def test_verdicts_are_typed_records():
    verdicts = simulate(hold, 0.1, rate=240)
    assert set(verdicts) == set(VALIDATORS)
    for verdict in verdicts.values():
        assert isinstance(verdict, Verdict)
        assert verdict.summary == "pass"
        assert all(len(v) == len(verdict.series["t"]) for v in verdict.series.values())


def test_validator_parameters_are_checked():
    with pytest.raises(ParameterError, match="max_tilt"):
        BalanceValidator(max_tilt=-1.0)
    with pytest.raises(ParameterError, match="allowed"):
        CollisionValidator(allowed=[["only_one"]])
    with pytest.raises(ParameterError, match="max_joint_error"):
        TrackingValidator(max_joint_error=math.nan)
    with Simulation(ROBOT, floor=True) as sim:
        sim.reset(HOME)
        with pytest.raises(UnknownNameError, match="r_hand"):
            CollisionValidator(pairs=[["r_hnad", "upper_body"]]).start(sim)
        with pytest.raises(UnknownNameError, match="foot"):
            BalanceValidator(feet=["l_feet"]).start(sim)
        shapeless = next(b.name for b in ROBOT.bodies if not b.collisions)
        with pytest.raises(ParameterError, match=f"feet \\['{shapeless}'\\] have no collision shape"):
            BalanceValidator(feet=[shapeless]).start(sim)


def test_support_polygon_geometry():
    square = convex_hull(np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [1, 0.5]], dtype=float))
    assert len(square) == 4
    assert polygon_margin(square, (0.5, 0.5)) == pytest.approx(0.5)
    assert polygon_margin(square, (0.9, 0.5)) == pytest.approx(0.1)
    assert polygon_margin(square, (1.5, 0.5)) == pytest.approx(-0.5)
    assert polygon_margin(square, (math.nan, 0.0)) == -math.inf
    assert polygon_margin(square[:2], (0.5, 0.5)) == -math.inf


@pytest.mark.parametrize(
    "table, on",
    [
        ("", ["balance", "collisions", "goals", "tracking"]),
        (
            "[validators]\ncollisions = { pairs = [['r_hand', 'upper_body']] }",
            ["balance", "collisions", "goals", "tracking"],
        ),
        ("[validators]\ntracking = { max_joint_error = 0.2 }\nbalance = false", ["collisions", "goals", "tracking"]),
        ("[validators]\nbalance = false\ncollisions = false\ntracking = false", ["goals"]),
        ("[validators]\nbalance = false\ncollisions = false\ntracking = false\ngoals = false", []),
    ],
)
def test_every_validator_runs_unless_turned_off_by_name(table, on):
    s = scenario.parse(f'[robot]\nname = "humanoid"\n{table}\n', path="s.toml")
    assert sorted(s.validators) == on
