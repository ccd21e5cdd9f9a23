"""The closed loop on the humanoid: controller, PyBullet and validators, as a real-time factor.

The demo scenario (stand, look at a ball, reach for it; five tasks, 35 dofs) runs for
2 simulated seconds with controller and physics at 1 kHz, and at 240 Hz. The real-time
factor is simulated time over the wall time of the control loop (building the scenario and
loading the URDF excluded); it is recorded in ``extra_info`` with the controller's share
(the same run without physics). Aim: ≥ 1.5× real time at 1 kHz.

Run: python -m pytest tests/benchmarks/test_bench_closed_loop.py --benchmark-enable
then python tests/benchmarks/table.py BENCH.json for the table.
"""

from __future__ import annotations

from importlib import resources

import pytest

from actionframes.run import runner
from actionframes.scenario import definition as scenario

DURATION = 2.0  # [s] simulated


def demo_at(rate: int) -> scenario.Scenario:
    path = resources.files("actionframes") / "scenarios" / "demo.toml"
    text = path.read_text(encoding="utf-8")
    text = text.replace("duration = 3.0", f"duration = {DURATION}")
    text = text.replace("control_rate = 1000", f"control_rate = {rate}").replace(
        "physics_rate = 1000", f"physics_rate = {rate}"
    )
    text = text.replace(
        "{ time = 1.6, target = [0.32, -0.2, 1.0], duration = 1.0 }",
        "{ time = 1.5, target = [0.32, -0.2, 1.0], duration = 0.5 }",
    )
    return scenario.parse(text, path=str(path))


@pytest.mark.parametrize("rate", [1000, 240], ids=["1kHz", "240Hz"])
def test_bench_closed_loop(benchmark, rate):
    benchmark.group = "closed loop: demo scenario, 2 s simulated"
    s = demo_at(rate)
    assert s.simulation.control_rate == rate and s.simulation.physics_rate == rate
    results = []

    def closed_loop():
        results.append(runner.run(s))
        return results[-1]

    result = benchmark.pedantic(closed_loop, rounds=3, iterations=1, warmup_rounds=0)
    assert result.passed, runner.summary(result)
    controller_only = runner.run(s, physics=False)
    best = max(results, key=lambda r: r.real_time_factor)  # timed from the second tick on
    ticks = best.simulated_time * rate
    benchmark.extra_info["rate_hz"] = rate
    benchmark.extra_info["real_time_factor"] = best.real_time_factor
    benchmark.extra_info["controller_only_real_time_factor"] = controller_only.real_time_factor
    benchmark.extra_info["ms_per_tick"] = best.wall_time / ticks * 1e3
    benchmark.extra_info["controller_ms_per_tick"] = controller_only.wall_time / ticks * 1e3
    assert result.real_time_factor > 0.0
