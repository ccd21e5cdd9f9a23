"""Walking: the pattern generator's cost per tick, the driver's, and the closed loop's real-time factor.

- pattern: ``WalkPattern.at(t)`` (COM from the DCM closed form, the feet, the heading) at
  successive ticks of a 20-step walk of the humanoid;
- targets: the walk's four target generators stepped as the controller steps them (the
  pattern sampled once, the base target from the kinematics, the Euler angles);
- closed loop: the three-step walk scenario (tests/scenarios/walk_three_steps.toml: 240 Hz
  control, 480 Hz physics, 6.8 s) with its real-time factor and the controller's share
  (the same run without physics) in ``extra_info``.

Run: python -m pytest tests/benchmarks/test_bench_walking.py --benchmark-enable
"""

from __future__ import annotations

from pathlib import Path

import actionframes
from actionframes.control.controller import Controller
from actionframes.model.kinematics import Kinematics
from actionframes.run import runner
from actionframes.scenario import definition as scenario
from actionframes.walking import Timing, WalkPattern, feet_of, repeated_steps
from actionframes.walking.driver import Walk

DT = 1.0 / 240
SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "walk_three_steps.toml"


def _pattern():
    robot = actionframes.load_robot("humanoid")
    feet = feet_of(robot, robot.q_home, "l_foot", "r_foot")
    plan = repeated_steps(feet.standing, dx=0.1, steps=20)
    timing = Timing(single_support=0.8, double_support_ratio=0.3)
    return robot, WalkPattern(plan, feet, timing, Kinematics(robot, robot.q_home).com(), com_lower=0.02)


def test_bench_pattern_per_tick(benchmark):
    benchmark.group = "walking: per tick"
    _, pattern = _pattern()
    clock = {"t": 0.0}

    def tick():
        clock["t"] = (clock["t"] + DT) % pattern.duration
        return pattern.at(clock["t"])

    sample = benchmark(tick)
    assert sample.com.shape == (3,)


def test_bench_targets_per_tick(benchmark):
    benchmark.group = "walking: per tick"
    robot, pattern = _pattern()
    walk = Walk(Controller(robot), pattern, upper_body="upper_body")
    generators = [walk.targets] * 4
    clock = {"t": 0.0}

    def tick():
        clock["t"] = (clock["t"] + DT) % pattern.duration
        return [g.at(clock["t"]) for g in generators]

    out = benchmark(tick)
    assert set(out[0]) >= {"left", "right", "base", "upper_body"}


def test_bench_walk_closed_loop(benchmark):
    benchmark.group = "walking: closed loop, three steps"
    s = scenario.load(SCENARIO)
    results = []

    def closed_loop():
        results.append(runner.run(s))
        return results[-1]

    result = benchmark.pedantic(closed_loop, rounds=1, iterations=1, warmup_rounds=0)
    assert result.passed, runner.summary(result)
    controller_only = runner.run(s, physics=False)
    ticks = result.simulated_time * s.simulation.control_rate
    benchmark.extra_info["real_time_factor"] = result.real_time_factor
    benchmark.extra_info["controller_only_real_time_factor"] = controller_only.real_time_factor
    benchmark.extra_info["ms_per_tick"] = result.wall_time / ticks * 1e3
    benchmark.extra_info["controller_ms_per_tick"] = controller_only.wall_time / ticks * 1e3
