"""Compile what a first run compiles into this machine's kernel cache (run by the build backend).

Run with the unpacked wheel first on ``PYTHONPATH``: the package then computes the same
kernel folder and key as once installed. The control tick compiles in a second process
(the package's compile-ahead) while this one runs the shipped demo scenario as
``actionframes demo`` does, without output (3 s simulated, in PyBullet): it compiles the
Python path's kernels (loading the robot, each task's first value, the goals judged on the
physics's state); at its first tick it waits for the second process and loads its tick.
Stepping the controller alone missed the goal check's kernels (2 s of a first demo).
The demo uses the built-in frames (world, support, gaze) and the pose, com and position
tasks; the tick's kernels are the same for every scenario. Before the demo, this process
compiles the tick of the controllers with collision potentials or distance tasks, which
the demo does not use (most scenarios with collision avoidance do). The second process,
once its tick is compiled, compiles the kernels of calls from Python the demo does not
make (``compile_ahead.compile_python_path``: a script's or a test's first ``task.value``,
``Solver.solve``, ``closest_points``); this process waits for it before the marker. The
second process is started even when the kernel folder has the tick already (earlier runs
of the same sources, from a checkout, compiled into it); without one (turned off), this
process compiles the Python path's kernels itself after the demo.

Exit status 0 when the kernels are in the cache (a marker file in the kernel folder then
records it, so a second build on the machine skips the compile), non-zero otherwise.
"""

from __future__ import annotations

import importlib
import sys
import time

#: The package's modules this script uses, by name in one place (they may move).
CACHE_MODULE = "actionframes._jit.cache"
AHEAD_MODULE = "actionframes.control.compile_ahead"
KERNELS_MODULE = "actionframes.model._kernels"  # importing it configures the kernel folder

#: The marker written into the kernel folder once the kernels are compiled.
MARKER = ".compiled-at-install"


def _say(message: str) -> None:
    sys.stderr.write(f"actionframes-build: {message}\n")
    sys.stderr.flush()


def main() -> int:
    importlib.import_module(KERNELS_MODULE)
    cache = importlib.import_module(CACHE_MODULE)
    folder = cache.kernel_folder()
    if folder is None:
        _say("no kernel folder of the package's (NUMBA_CACHE_LOCATOR_CLASSES set?): nothing compiled ahead")
        return 0
    marker = folder / MARKER
    if marker.exists():
        _say(f"kernels already in {folder}: nothing to compile")
        return 0
    _say(f"compiling the kernels into {folder} (about 200 s of CPU in two processes: two minutes on two cores)")
    start = time.perf_counter()
    ahead = importlib.import_module(AHEAD_MODULE)
    second = ahead.start(and_python_path=True)  # the tick, then the Python path's kernels, in a second process
    ahead.compile_tick_with_potentials()  # meanwhile here: the tick with collision potentials
    from importlib import resources

    from actionframes.run.runner import run
    from actionframes.scenario.definition import load

    run(load(str(resources.files("actionframes") / "scenarios" / "demo.toml")), physics=True)
    if second is None:  # no second process (ACTIONFRAMES_COMPILE_AHEAD=0): the Python path here
        ahead.compile_python_path()
    elif second.wait() != 0:
        _say("the second process failed: a first run compiles what it did not")
    marker.write_text(f"compiled in {time.perf_counter() - start:.0f} s by the build of the wheel\n")
    _say(f"compiled in {time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
