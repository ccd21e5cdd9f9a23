import inspect
import os
import re
import sys

import pytest

# the PyBullet reference helper lives beside the tests
sys.path.insert(0, os.path.dirname(__file__))

#: Tests that take more than about 5 s each with warm kernels on a 2-core machine, by file
#: and name prefix, besides those marked slow for what they do (:data:`SUBPROCESS`, physics,
#: real robots); ``pytest -m "not slow"`` leaves them out.
SLOW = {
    "test_kernel_cache.py": ("test_",),
}
#: A test that starts Python processes: each imports the package and loads (or compiles) its kernels.
SUBPROCESS = re.compile(r"\bsubprocess\.|sys\.executable|\bPopen\(|LocalCluster|--workers")

#: What in a test (its own source or its fixtures') says it runs the physics check, or
#: loads a third-party robot description (tests/real_robots.py).
PHYSICS = re.compile(r"\bSimulation\(|physics=True|pybullet|\bp\.connect\b|\brun_file\(|\brun_variant\(|"
                     r"\brun_sweep\(|\"run\", |'run', |\"demo\"|'demo'|\bsweep\(")
REAL_ROBOT = re.compile(r"\breal_robots\b|TALOS_|PANDA_|\bG1_|example-robot-data|example_robot_data")


def _sources(item) -> str:
    """The test function's source and that of the fixtures it uses (defined in tests/)."""
    texts = []
    for func in [getattr(item, "function", None)] + [
            d.func for defs in getattr(item, "_fixtureinfo", None).name2fixturedefs.values() for d in defs]:
        try:
            if func is not None and os.path.dirname(inspect.getfile(func)) == os.path.dirname(__file__):
                texts.append(inspect.getsource(func))
        except (OSError, TypeError):
            pass
    return "\n".join(texts)


def pytest_collection_modifyitems(config, items):
    """Mark each test ``slow``, ``physics`` or ``real_robot`` (setup.cfg lists the markers),
    so that a contributor can run a quick subset: ``pytest -m "not slow"``."""
    for item in items:
        name = os.path.basename(str(item.fspath))
        text = _sources(item)
        physics, real = PHYSICS.search(text), REAL_ROBOT.search(text)
        if physics:
            item.add_marker(pytest.mark.physics)
        if real:
            item.add_marker(pytest.mark.real_robot)
        if physics or real or SUBPROCESS.search(text) or any(item.name.startswith(p) for p in SLOW.get(name, ())):
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="module")
def humanoid():
    """The shipped humanoid (floating base, standing), one per test module: robots are
    mutable (objects are added, poses placed), so a module's changes stay in that module."""
    from actionframes import load_robot

    return load_robot("humanoid")


@pytest.fixture(scope="module")
def robot(humanoid):
    """The robot a module's tests use: the humanoid, unless the module defines its own."""
    return humanoid


@pytest.hookimpl(tryfirst=True)
def pytest_cmdline_main(config):
    """Benchmarks run in this one process: pytest-benchmark turns itself off in pytest-xdist's
    workers (setup.cfg's default ``-n auto``), and timings want a quiet core anyway."""
    if getattr(config.option, "benchmark_enable", False) and hasattr(config.option, "numprocesses"):
        config.option.numprocesses = 0
        config.option.dist = "no"
