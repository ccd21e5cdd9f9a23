"""The humanoid's whole-body step against mink, pink and placo (the ``peers`` extra:
``pip install ".[peers]"``; a library that is not installed is skipped).

Same URDF (a standard copy of the shipped humanoid), same tasks, limits and targets, with
and without the 20 collision pairs of ``bench_setups.GROUPS``; what differs between the
set-ups is listed in ``peers.py``. The timing is interleaved: every timed round of one
library follows one untimed step of each other library, so that all of them are measured
under the same load of this shared machine. Each library must make progress: within 330
ticks its hand tip comes within 0.1 mm of the target (it starts 0.19 m away).

The table's ratio of a peer's row is its median over ours: > 1 means the peer is slower.

Run: python -m pytest tests/benchmarks/test_bench_peers.py --benchmark-enable
"""

from __future__ import annotations

import pytest
from peers import PEERS, Setup, available, make

LIBRARIES = ("actionframes", *PEERS)
CASES = [(lib, pairs) for pairs in (0, 20) for lib in LIBRARIES]


@pytest.fixture(scope="module")
def setups(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("peers")
    s = Setup(tmp)
    out = {}
    for pairs in (0, 20):
        libs = {
            name: make(name, s, bool(pairs), tmp) for name in LIBRARIES if name == "actionframes" or available(name)
        }
        for lib in libs.values():  # compile, and leave the first transient
            for _ in range(30):
                lib.step()
        out[pairs] = libs
    return out


@pytest.mark.parametrize("library, pairs", CASES, ids=[f"{lib}-{pairs}" for lib, pairs in CASES])
def test_bench_peers(benchmark, setups, library, pairs):
    if library not in setups[pairs]:
        pytest.skip(f"{library} is not installed (pip install '.[peers]')")
    libs = setups[pairs]
    me = libs[library]
    others = [lib for name, lib in libs.items() if name != library]

    def interleave():
        for lib in others:
            lib.step()

    benchmark.group = f"humanoid step vs peers, {pairs} pairs"
    benchmark.extra_info["pairs"] = pairs
    if library != "actionframes":
        benchmark.extra_info["peer"] = f"test_bench_peers[actionframes-{pairs}]"
    benchmark.pedantic(me.step, setup=interleave, rounds=100, iterations=1, warmup_rounds=2)
    for _ in range(300):  # with the benchmarks disabled only one round ran: finish the motion
        if me.hand_error() < 1e-5:
            break
        me.step()
    error = me.hand_error()
    benchmark.extra_info["hand_error_m"] = error
    assert error < 1e-4, f"{library}: the hand is {error:.3g} m from its target"
