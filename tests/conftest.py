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
    # hypothesis runs of 1000 and 2000 examples
    "test_solver.py": (
        "test_solver_output_is_finite_and_inside_the_limits",
        "test_inputs_whose_products_overflow_are_refused_and_named",
        "test_a_shared_solver_gives_every_state_the_step_of_a_fresh_one",
    ),
    "test_walking_physics.py": ("test_",),  # walks through the runner imported by name
    "test_sweep.py": ("test_unknown_scheduler_address_exits_2",),  # waits out Dask's connect timeout
}
#: A test that runs a whole scenario (the runner, with or without physics, or a paper
#: experiment of examples/): seconds each.
SCENARIO_RUN = re.compile(r"\brunner\.run\(|\bclaims\.run\(")
#: Folders whose every test is slow: the benchmark suite (its timed calls run once each,
#: benchmarks disabled, in the full run; ``pytest tests/benchmarks --benchmark-enable`` times them).
SLOW_FOLDERS = ("benchmarks",)
#: A test that starts Python processes: each imports the package and loads (or compiles) its kernels.
SUBPROCESS = re.compile(r"\bsubprocess\.|sys\.executable|\bPopen\(|LocalCluster|--workers")

#: What in a test (its own source or its fixtures') says it runs the physics check, or
#: loads a third-party robot description (tests/real_robots.py).
PHYSICS = re.compile(
    r"\bSimulation\(|physics=True|pybullet|\bp\.connect\b|\brun_file\(|\brun_variant\(|"
    r"\brun_sweep\(|\"run\", |'run', |\"demo\"|'demo'|\bsweep\("
)
REAL_ROBOT = re.compile(r"\breal_robots\b|TALOS_|PANDA_|\bG1_|example-robot-data|example_robot_data")


def _kinds(item) -> tuple[bool, bool, bool]:
    """Whether the test runs the physics check, loads a third-party robot, and is slow for
    what it does (processes, whole scenarios), from :func:`_sources`: once per test function
    and fixtures (the cases of a parametrised test share them)."""
    funcs = (getattr(item, "function", None),) + tuple(
        d.func for defs in getattr(item, "_fixtureinfo", None).name2fixturedefs.values() for d in defs
    )
    key = (getattr(item, "module", None), funcs)
    if key not in _KINDS:
        text = _sources(item, list(funcs))
        physics, real = bool(PHYSICS.search(text)), bool(REAL_ROBOT.search(text))
        _KINDS[key] = physics, real, bool(SUBPROCESS.search(text) or SCENARIO_RUN.search(text))
    return _KINDS[key]


_KINDS: dict = {}


def _sources(item, funcs: list) -> str:
    """The source of the test function and of the fixtures it uses, ``funcs`` (those defined
    in tests/), and that of the test module's functions they call, however deep (a test that
    runs the physics through a helper of its file runs the physics)."""
    texts = []
    module = getattr(item, "module", None)
    helpers = {n: f for n, f in vars(module).items() if inspect.isfunction(f)} if module is not None else {}
    seen: set = set()
    while funcs:
        func = funcs.pop()
        if func is None or func in seen:
            continue
        seen.add(func)
        text, names = _source_and_names(func)
        if text is None:
            continue
        texts.append(text)
        funcs += [helpers[n] for n in names if n in helpers]
    return "\n".join(texts)


_SOURCES: dict = {}


def _source_and_names(func) -> tuple[str | None, frozenset[str]]:
    """A function's source (None when it is not one of tests/) and the names in it, once per
    function (most tests share their fixtures and helpers: collecting read them thousands of times)."""
    if func not in _SOURCES:
        try:
            if os.path.dirname(inspect.getfile(func)) != os.path.dirname(__file__):
                raise OSError
            text = inspect.getsource(func)
            _SOURCES[func] = text, frozenset(re.findall(r"\b\w+\b", text))
        except (OSError, TypeError):
            _SOURCES[func] = None, frozenset()
    return _SOURCES[func]


def pytest_collection_modifyitems(config, items):
    """Mark each test ``slow``, ``physics`` or ``real_robot`` (setup.cfg lists the markers),
    so that a contributor can run a quick subset: ``pytest -m "not slow"``."""
    for item in items:
        name = os.path.basename(str(item.fspath))
        physics, real, runs = _kinds(item)
        if physics:
            item.add_marker(pytest.mark.physics)
        if real:
            item.add_marker(pytest.mark.real_robot)
        folder = os.path.basename(os.path.dirname(str(item.fspath)))
        if (
            physics
            or real
            or runs
            or folder in SLOW_FOLDERS
            or any(item.name.startswith(p) for p in SLOW.get(name, ()))
        ):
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
