"""The plugin registry, with fake distributions built in tmp_path.

Every error case asserts the exact message a user sees.
"""

from __future__ import annotations

import importlib.metadata as md
import sys
from pathlib import Path

import pytest

from actionframes import registry
from actionframes.descriptors.criterion import Criterion
from actionframes.descriptors.frame import Frame
from actionframes.descriptors.task import Task
from actionframes.errors import ActionFramesError, PluginError, UnknownNameError
from actionframes.registry import CRITERIA, FRAMES, TASKS, AutoloadPolicy, PluginRecord
from actionframes.testing import fake_distribution

EVERYTHING = AutoloadPolicy.everything()

TASK_MODULE = '''
    import numpy as np
    from actionframes.descriptors.task import Task


    class Height(Task):
        """Height of a body above the floor [m].

        Args:
            body: name of the body.
            offset (float): added to the height [m],
                e.g. a sole thickness.
        """

        dim = 1

        def __init__(self, robot, *, body: str = "head", offset: float = 0.0, **kwargs):
            super().__init__(robot, **kwargs)
            self.body = body
            self.offset = offset

        def value(self, kin):
            return np.zeros(1)

        def jacobian(self, kin):
            return np.zeros((1, 1))


    class Half(Task):
        """Forgot the Jacobian."""

        dim = 1

        def value(self, kin):
            return np.zeros(1)


    class NotATask:
        """Looks like a task, is not one."""

        dim = 1


    def make_task(robot):
        return None
'''


@pytest.fixture
def site(tmp_path, monkeypatch):
    """A fake site-packages on sys.path; modules imported from it are forgotten afterwards."""
    root = tmp_path / "site"
    root.mkdir()
    monkeypatch.syspath_prepend(str(root))
    before = set(sys.modules)
    yield root
    for name in set(sys.modules) - before:
        file = getattr(sys.modules[name], "__file__", None) or ""
        if file.startswith(str(root)):
            del sys.modules[name]


@pytest.fixture(autouse=True)
def _clean_environment(monkeypatch):
    monkeypatch.delenv(registry.DISABLE_ENV, raising=False)
    monkeypatch.delenv(registry.ALLOW_ENV, raising=False)
    registry.refresh()
    yield
    registry.refresh()


def one_plugin(site: Path, dist: str, name: str, attr: str, module: str, group: str = TASKS, version: str = "1.0"):
    return fake_distribution(site, dist, version, {group: {name: f"{module}:{attr}"}}, {module: TASK_MODULE})


# -- find: metadata only ----------------------------------------------------------------------
def test_find_reads_metadata_only_and_sorts(site):
    d1 = fake_distribution(
        site, "zeta-plugins", "2.0", {TASKS: {"zz": "never_imported_a:X", "aa": "never_imported_b:Y"}}
    )
    d2 = fake_distribution(
        site, "alpha-plugins", "0.3", {TASKS: {"mm": "never_imported_c:Z"}, CRITERIA: {"c": "never_imported_d:W"}}
    )
    records = registry.find(TASKS, [d1, d2], policy=EVERYTHING)
    assert records == (
        PluginRecord(TASKS, "aa", "never_imported_b:Y", "zeta-plugins", "2.0"),
        PluginRecord(TASKS, "mm", "never_imported_c:Z", "alpha-plugins", "0.3"),
        PluginRecord(TASKS, "zz", "never_imported_a:X", "zeta-plugins", "2.0"),
    )
    assert not any(m.startswith("never_imported") for m in sys.modules)
    assert registry.available(CRITERIA, [d1, d2], policy=EVERYTHING) == ("c",)
    assert registry.find(FRAMES, [d1, d2], policy=EVERYTHING) == ()


def test_record_is_immutable_and_names_itself(site):
    rec = PluginRecord(TASKS, "height", "pkg.mod:Height [extra]", "my-dist", "1.2")
    assert rec.label == "my-dist[height] (actionframes.tasks)"
    assert (rec.module, rec.attr, rec.target) == ("pkg.mod", "Height", "pkg.mod:Height")
    with pytest.raises(AttributeError):
        rec.name = "other"  # type: ignore[misc]
    assert hash(rec) == hash(PluginRecord(TASKS, "height", "pkg.mod:Height [extra]", "my-dist", "1.2"))


def test_identical_duplicates_collapse_silently(site, tmp_path):
    d = one_plugin(site, "dup-dist", "height", "Height", "dup_mod")
    # the same distribution seen twice (editable installs), and a second copy of its dist-info elsewhere
    other = tmp_path / "other-site"
    d_copy = fake_distribution(other, "dup-dist", "1.0", {TASKS: {"height": "dup_mod:Height"}})
    records = registry.find(TASKS, [d, md.PathDistribution(d._path), d_copy], policy=EVERYTHING)
    assert records == (PluginRecord(TASKS, "height", "dup_mod:Height", "dup-dist", "1.0"),)
    cls = registry.load(TASKS, "height", [d, d, d_copy], policy=EVERYTHING)
    assert issubclass(cls, Task) and cls.__name__ == "Height"


# -- load: the error cases, exact messages ----------------------------------------------------
def test_plugin_that_cannot_be_imported(site):
    d = fake_distribution(site, "broken-dist", "0.1", {TASKS: {"broken": "missing_module_xyz:Thing"}})
    with pytest.raises(PluginError) as info:
        registry.load(TASKS, "broken", [d], policy=EVERYTHING)
    assert str(info.value) == (
        "broken-dist[broken] (actionframes.tasks): cannot import missing_module_xyz:Thing: "
        "ModuleNotFoundError: No module named 'missing_module_xyz'"
    )
    assert isinstance(info.value.__cause__, ModuleNotFoundError)


def test_plugin_whose_module_raises_on_import(site):
    d = fake_distribution(
        site,
        "raising-dist",
        "0.1",
        {FRAMES: {"boom": "raising_mod:Boom"}},
        {"raising_mod": "raise RuntimeError('no licence server')"},
    )
    with pytest.raises(PluginError) as info:
        registry.load_frame("boom", distributions=[d], policy=EVERYTHING)
    assert str(info.value) == (
        "raising-dist[boom] (actionframes.frames): cannot import raising_mod:Boom: RuntimeError: no licence server"
    )
    assert isinstance(info.value.__cause__, RuntimeError)


def test_plugin_whose_attribute_is_missing(site):
    d = one_plugin(site, "typo-dist", "height", "Hieght", "typo_mod")
    with pytest.raises(PluginError) as info:
        registry.load(TASKS, "height", [d], policy=EVERYTHING)
    assert str(info.value) == (
        "typo-dist[height] (actionframes.tasks): cannot import typo_mod:Hieght: "
        "AttributeError: module 'typo_mod' has no attribute 'Hieght'"
    )
    assert isinstance(info.value.__cause__, AttributeError)


def test_plugin_of_the_wrong_base_class(site):
    d = one_plugin(site, "wrong-dist", "nota", "NotATask", "wrong_mod")
    with pytest.raises(PluginError) as info:
        registry.load(TASKS, "nota", [d], policy=EVERYTHING)
    assert str(info.value) == (
        "wrong-dist[nota] (actionframes.tasks): wrong_mod.NotATask is not a subclass of actionframes.descriptors.task.Task"
    )


def test_task_registered_as_a_criterion_is_the_wrong_base_class(site):
    d = one_plugin(site, "mixed-dist", "height", "Height", "mixed_mod", group=CRITERIA)
    with pytest.raises(PluginError) as info:
        registry.load_criterion("height", distributions=[d], policy=EVERYTHING)
    assert str(info.value) == (
        "mixed-dist[height] (actionframes.criteria): mixed_mod.Height is not a subclass of "
        "actionframes.descriptors.criterion.Criterion"
    )


def test_plugin_that_is_not_a_class(site):
    d = one_plugin(site, "func-dist", "fn", "make_task", "func_mod")
    with pytest.raises(PluginError) as info:
        registry.load(TASKS, "fn", [d], policy=EVERYTHING)
    assert str(info.value) == (
        "func-dist[fn] (actionframes.tasks): make_task is not a class (got function); "
        "expected a subclass of actionframes.descriptors.task.Task"
    )


def test_plugin_with_abstract_methods_left(site):
    d = one_plugin(site, "half-dist", "half", "Half", "half_mod")
    with pytest.raises(PluginError) as info:
        registry.load(TASKS, "half", [d], policy=EVERYTHING)
    assert str(info.value) == (
        "half-dist[half] (actionframes.tasks): half_mod.Half leaves abstract method(s) unimplemented: jacobian"
    )


def test_name_clash_between_two_distributions(site):
    a = one_plugin(site, "dist-a", "height", "Height", "clash_a", version="1.0")
    b = one_plugin(site, "dist-b", "height", "Height", "clash_b", version="2.5")
    # both are found (nothing is dropped silently) ...
    assert [r.distribution for r in registry.find(TASKS, [a, b], policy=EVERYTHING)] == ["dist-a", "dist-b"]
    assert registry.available(TASKS, [a, b], policy=EVERYTHING) == ("height",)
    # ... and loading the name is refused, both distributions named
    with pytest.raises(PluginError) as info:
        registry.load_task("height", distributions=[b, a], policy=EVERYTHING)
    assert str(info.value) == (
        "name clash: dist-a[height] (actionframes.tasks) -> clash_a:Height and "
        "dist-b[height] (actionframes.tasks) -> clash_b:Height claim the same name for different targets; "
        "uninstall one of dist-a 1.0 and dist-b 2.5, or leave one out with ACTIONFRAMES_PLUGINS"
    )
    # the clash is not in the modules: neither was imported
    assert "clash_a" not in sys.modules and "clash_b" not in sys.modules


def test_name_clash_resolved_by_the_allow_list(site, monkeypatch):
    a = one_plugin(site, "dist-a", "height", "Height", "allow_a")
    b = one_plugin(site, "dist-b", "height", "Height", "allow_b")
    monkeypatch.setenv(registry.ALLOW_ENV, "dist_B")
    assert registry.load_task("height", distributions=[a, b]).__module__ == "allow_b"


def test_unknown_name_lists_the_available_ones(site):
    d = fake_distribution(site, "some-dist", "1.0", {TASKS: {"height": "m:A", "position": "m:B"}})
    with pytest.raises(UnknownNameError) as info:
        registry.load_task("hieght", distributions=[d], policy=EVERYTHING)
    assert (
        str(info.value)
        == "unknown task plugin 'hieght' in actionframes.tasks; did you mean 'height'? (valid: height, position)"
    )
    assert info.value.choices == ["height", "position"]
    assert isinstance(info.value, ActionFramesError) and isinstance(info.value, KeyError)


def test_unknown_name_in_an_empty_group(site):
    with pytest.raises(UnknownNameError) as info:
        registry.load_criterion("rest_posture", distributions=[], policy=EVERYTHING)
    assert str(info.value) == "unknown criterion plugin 'rest_posture' in actionframes.criteria (valid: none)"


def test_unknown_group():
    with pytest.raises(UnknownNameError) as info:
        registry.find("actionframes.task")
    assert str(info.value) == (
        "unknown plugin group 'actionframes.task'; "
        "did you mean 'actionframes.tasks', 'actionframes.frames', 'actionframes.criteria'? "
        "(valid: actionframes.criteria, actionframes.frames, actionframes.tasks)"
    )


# -- the autoload policy ----------------------------------------------------------------------
def test_policy_from_environment():
    assert AutoloadPolicy.from_environment({}) == AutoloadPolicy(False, None)
    for off in ("", "0", "false", "No", " off "):
        assert not AutoloadPolicy.from_environment({registry.DISABLE_ENV: off}).disabled
    for on in ("1", "true", "yes"):
        assert AutoloadPolicy.from_environment({registry.DISABLE_ENV: on}).disabled
    pol = AutoloadPolicy.from_environment({registry.ALLOW_ENV: "Foo_Bar, baz.qux"})
    assert pol.allow == frozenset({"foo-bar", "baz-qux"})
    assert pol.admits("foo-bar") and pol.admits("Baz_Qux") and pol.admits("actionframes")
    assert not pol.admits("other")
    assert AutoloadPolicy.from_environment({registry.ALLOW_ENV: " "}).allow is None


def test_disable_autoload_keeps_only_the_builtins(site, monkeypatch):
    ours = fake_distribution(site, "actionframes", "0.1.0", {TASKS: {"position": "builtin_mod:Position"}})
    theirs = one_plugin(site, "actionframes-example", "height", "Height", "policy_mod")
    monkeypatch.setenv(registry.DISABLE_ENV, "1")
    assert [r.name for r in registry.find(TASKS, [ours, theirs])] == ["position"]
    assert [r.label for r in registry.excluded(TASKS, [ours, theirs])] == [
        "actionframes-example[height] (actionframes.tasks)"
    ]
    with pytest.raises(UnknownNameError) as info:
        registry.load_task("height", distributions=[ours, theirs])
    assert str(info.value) == (
        "unknown task plugin 'height' in actionframes.tasks (valid: position); 'height' is provided by actionframes-example, "
        "which is not loaded because ACTIONFRAMES_DISABLE_PLUGIN_AUTOLOAD=1"
    )
    # the allow-list takes precedence over the opt-out
    monkeypatch.setenv(registry.ALLOW_ENV, "actionframes-example")
    assert registry.load_task("height", distributions=[ours, theirs]).__name__ == "Height"


def test_allow_list_excludes_unlisted_distributions(site, monkeypatch):
    theirs = one_plugin(site, "unlisted-dist", "height", "Height", "unlisted_mod")
    monkeypatch.setenv(registry.ALLOW_ENV, "some-other-dist")
    assert registry.find(TASKS, [theirs]) == ()
    with pytest.raises(UnknownNameError) as info:
        registry.load_task("height", distributions=[theirs])
    assert str(info.value) == (
        "unknown task plugin 'height' in actionframes.tasks (valid: none); 'height' is provided by unlisted-dist, "
        "which is not loaded because ACTIONFRAMES_PLUGINS=some-other-dist"
    )


# -- cache and refresh ------------------------------------------------------------------------
def test_cache_and_explicit_refresh(site, monkeypatch):
    calls = []
    dists = [one_plugin(site, "cached-dist", "height", "Height", "cached_mod")]

    def installed():
        calls.append(1)
        return list(dists)

    monkeypatch.setattr(registry, "_installed_distributions", installed)
    registry.refresh()
    assert registry.available(TASKS) == ("height",)
    cls = registry.load_task("height")
    assert registry.load_task("height") is cls
    assert len(calls) == 1  # one metadata scan for everything above
    dists.append(fake_distribution(site, "later-dist", "1.0", {TASKS: {"later": "cached_mod:Height"}}))
    assert registry.available(TASKS) == ("height",)  # not seen until refresh
    registry.refresh()
    assert registry.available(TASKS) == ("height", "later")
    assert len(calls) == 2


# -- describing plugins (for `actionframes plugins`) -----------------------------------------
def test_parameters_from_signature_and_docstring(site):
    d = one_plugin(site, "doc-dist", "height", "Height", "doc_mod")
    cls = registry.load_task("height", distributions=[d], policy=EVERYTHING)
    params = {p.name: p for p in registry.parameters(cls)}
    assert list(params) == ["body", "offset", "target", "weight"]  # robot left out; **kwargs followed to Task
    assert params["body"].format() == "body='head'" and params["body"].annotation == "str"
    assert params["body"].description == "name of the body."
    assert params["offset"].description == "added to the height [m], e.g. a sole thickness."
    assert params["target"].defined_in == "Task" and params["target"].description.startswith("desired task value")
    assert params["weight"].default == 1.0 and params["weight"].kind == "keyword"
    assert registry.summary(cls) == "Height of a body above the floor [m]."


def test_parse_docstring_args_sections():
    doc = """Summary.

    Args:
        a: first,
            continued.
        b (int): second.

    Returns:
        c: not a parameter.

    Keyword Args:
        **d: fourth.
    """
    assert registry.parse_docstring_args(doc) == {"a": "first, continued.", "b": "second.", "d": "fourth."}
    assert registry.parse_docstring_args(None) == {}


def test_describe_collects_errors_instead_of_raising(site):
    good = one_plugin(site, "good-dist", "height", "Height", "desc_mod")
    bad = fake_distribution(site, "bad-dist", "1.0", {TASKS: {"broken": "desc_missing:X"}})
    infos = registry.describe(TASKS, [good, bad], policy=EVERYTHING)
    assert [(i.record.name, i.ok) for i in infos] == [("broken", False), ("height", True)]
    assert infos[0].error.startswith("bad-dist[broken] (actionframes.tasks): cannot import desc_missing:X")
    assert infos[1].summary == "Height of a body above the floor [m]."


# -- the real installation --------------------------------------------------------------------
@pytest.mark.parametrize("group", registry.GROUPS)
def test_every_installed_plugin_loads(group):
    """Whatever is installed loads and fulfils its group's contract (no clash, no import error)."""
    registry.refresh()
    infos = registry.describe(group)
    problems = [i.error for i in infos if not i.ok]
    assert not problems, "\n".join(problems)
    for i in infos:
        assert issubclass(i.cls, {TASKS: Task, CRITERIA: Criterion, FRAMES: Frame}[group])


# -- one broken distribution breaks only its own plugins ------------------------------------------
def test_a_malformed_entry_point_value_is_reported_when_used_not_at_find(site):
    bad = fake_distribution(site, "malformed-dist", "0.1", {TASKS: {"oops": "not a module path!"}})
    good = one_plugin(site, "fine-dist", "height", "Height", "fine_mod")
    records = registry.find(TASKS, [bad, good], policy=EVERYTHING)  # no AttributeError from importlib
    assert [r.name for r in records] == ["height", "oops"]
    assert registry.load(TASKS, "height", [bad, good], policy=EVERYTHING).__name__ == "Height"
    with pytest.raises(PluginError) as info:
        registry.load(TASKS, "oops", [bad, good], policy=EVERYTHING)
    assert str(info.value) == (
        "malformed-dist[oops] (actionframes.tasks): malformed entry point value 'not a module path!'; "
        "expected 'module' or 'module:attr' (e.g. 'my_plugins.tasks:Height')"
    )
    listed = {i.record.name: i for i in registry.describe(TASKS, [bad, good], policy=EVERYTHING)}
    assert listed["height"].ok and not listed["oops"].ok
    assert listed["oops"].error.startswith("malformed-dist[oops] (actionframes.tasks): malformed")
    with pytest.raises(PluginError, match=r"malformed-dist\[oops\]"):
        _ = records[1].module


def test_sys_exit_at_import_is_a_broken_plugin_not_the_end_of_the_program(site):
    d = fake_distribution(
        site, "exiting-dist", "0.1", {TASKS: {"quit": "exiting_mod:Quit"}}, {"exiting_mod": "import sys\nsys.exit(0)"}
    )
    with pytest.raises(PluginError) as info:
        registry.load(TASKS, "quit", [d], policy=EVERYTHING)
    assert str(info.value) == (
        "exiting-dist[quit] (actionframes.tasks): cannot import exiting_mod:Quit: "
        "the module called sys.exit(0) while being imported"
    )
    assert isinstance(info.value.__cause__, SystemExit)
    (entry,) = registry.describe(TASKS, [d], policy=EVERYTHING)
    assert not entry.ok and "sys.exit(0)" in entry.error
