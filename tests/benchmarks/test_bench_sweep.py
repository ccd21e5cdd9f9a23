"""Sweeps on Dask: the speed-up of 2 workers over 1, and the scheduler's cost per variant.

Speed-up: 8 variants of a short humanoid scenario with physics (a reach over a 4 × 2 grid
of targets, 0.6 s simulated at 240 Hz, ~0.3 s each) on a local Dask cluster of 1 and of 2
single-threaded worker processes, each record written to disk as it comes (the final map
is left out: it is drawn once, whatever the workers); the 2-worker run names the 1-worker run as its peer, so
the table's ratio is 1 / speed-up (aim: speed-up ≥ 1.7× on 2 cores), also recorded as
``speedup``. Overhead: 16 variants of one control tick each (no physics) through a
1-worker Dask cluster; ``overhead_ms_per_variant`` is the wall time of
submitting them and gathering their records, less the runs' own time on the worker, per
variant (serialising the scenario and the report, scheduling, the round trips; writing
the results is left out, it is the same in-process). Clusters start (and load the
kernels) outside the timed rounds.

Run: python -m pytest tests/benchmarks/test_bench_sweep.py --benchmark-enable
then python tests/benchmarks/table.py BENCH.json for the table.
"""

from __future__ import annotations

import logging
import time

import pytest

from actionframes.sweep import definition as sweep
from actionframes.sweep import execution as sweep_run

distributed = pytest.importorskip("distributed")

SCENARIO = """
[robot]
name = "humanoid"
[simulation]
duration = {duration}
control_rate = 240
physics_rate = 240
[[tasks]]
name = "left_foot"
type = "pose"
effector = "l_sole"
[[tasks]]
name = "right_foot"
type = "pose"
effector = "r_sole"
[[tasks]]
name = "cog"
type = "com"
reference = "support"
components = "xy"
[[tasks]]
name = "reach"
type = "position"
effector = "r_hand_tip"
schedule = [{{ time = 0.0, target = [0.25, -0.22, 0.85], duration = {reach} }}]
"""
SWEEP = """
[sweep]
scenario = "scenario.toml"
[[sweep.axes]]
key = "tasks.reach.schedule.0.target.0"
grid = {{ start = 0.2, stop = 0.29, num = {nx} }}
[[sweep.axes]]
key = "tasks.reach.schedule.0.target.2"
grid = {{ start = 0.8, stop = 0.9, num = 2 }}
"""
_seconds: dict[int, float] = {}  # workers → median [s], for the speed-up


def make_sweep(folder, duration: float, reach: float, nx: int) -> sweep.Sweep:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scenario.toml").write_text(SCENARIO.format(duration=duration, reach=reach), encoding="utf-8")
    (folder / "sweep.toml").write_text(SWEEP.format(nx=nx), encoding="utf-8")
    return sweep.load(folder / "sweep.toml")


@pytest.fixture(scope="module")
def clusters():
    """workers → a client of a local cluster of that many workers, warmed up."""
    made = {}

    def get(n: int):
        if n not in made:
            cluster = distributed.LocalCluster(
                n_workers=n, threads_per_worker=1, dashboard_address=":0", silence_logs=logging.ERROR
            )
            client = distributed.Client(cluster)
            client.register_plugin(sweep_run._warm_up_plugin(), name=sweep_run.WARM_UP_NAME)
            made[n] = (cluster, client)
        return made[n][1]

    yield get
    for cluster, client in made.values():
        client.close()
        cluster.close()


@pytest.mark.parametrize("workers", [1, 2], ids=["1worker", "2workers"])
def test_bench_sweep_workers(benchmark, clusters, tmp_path, workers):
    benchmark.group = "sweep: 8 variants with physics on Dask"
    s = make_sweep(tmp_path, duration=0.6, reach=0.4, nx=4)
    tasks = sweep_run._tasks(s, s.variants, physics=True)
    cols = sweep_run.columns(s, True)
    client = clusters(workers)
    rounds = iter(range(1000))

    def sweep_once():  # the variants through Dask, each record written as it comes (no map)
        results = sweep_run.Results(tmp_path / f"out{next(rounds)}", s, True, cols, resume=False)
        sweep_run._on_dask(client, tasks, results.add)
        results.finish()
        return results.records

    records = benchmark.pedantic(sweep_once, rounds=3, iterations=1)
    assert len(records) == 8 and all(r["status"] in (0, 1) for r in records.values())
    benchmark.extra_info["workers"] = workers
    benchmark.extra_info["variant_s"] = sum(r["wall_time"] for r in records.values()) / len(records)
    if benchmark.stats:
        median = benchmark.stats.stats.median
        _seconds[workers] = median
        if workers == 2:
            benchmark.extra_info["peer"] = "test_bench_sweep_workers[1worker]"
            if 1 in _seconds:
                benchmark.extra_info["speedup"] = _seconds[1] / median


def test_bench_sweep_scheduler_overhead(benchmark, clusters, tmp_path):
    benchmark.group = "sweep: scheduler overhead, 16 one-tick variants"
    s = make_sweep(tmp_path, duration=1 / 240, reach=0.0, nx=8)
    assert len(s.variants) == 16
    tasks = sweep_run._tasks(s, s.variants, physics=False)
    client = clusters(1)
    records: list = []

    def through_dask():
        records.clear()
        sweep_run._on_dask(client, tasks, records.append)
        return list(records)

    result = benchmark.pedantic(through_dask, rounds=5, iterations=1, warmup_rounds=1)
    assert len(result) == 16 and all(r["status"] == 0 for r in result)
    in_variant = sum(r["wall_time"] for r in result)  # the runs themselves, timed on the worker
    start = time.perf_counter()
    sweep_run._one_by_one(tasks, records.append)
    in_process = time.perf_counter() - start
    if benchmark.stats:
        benchmark.extra_info["variant_ms"] = in_variant / 16 * 1e3
        benchmark.extra_info["in_process_ms_per_variant"] = in_process / 16 * 1e3
        benchmark.extra_info["overhead_ms_per_variant"] = (benchmark.stats.stats.median - in_variant) / 16 * 1e3
