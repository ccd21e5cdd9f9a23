"""The plugin registry: task descriptors, null-space criteria and reference frames.

Plugins are Python entry points in three groups:

=========================  ==========================================  ====================
group                      contract (base class)                       convenience loader
=========================  ==========================================  ====================
``actionframes.tasks``     :class:`actionframes.descriptors.task.Task`             :func:`load_task`
``actionframes.criteria``  :class:`actionframes.descriptors.criterion.Criterion`   :func:`load_criterion`
``actionframes.frames``    :class:`actionframes.descriptors.frame.Frame`           :func:`load_frame`
=========================  ==========================================  ====================

The entry point *name* is the name a user writes (``position``, ``height``, ...); the
built-in plugins are registered in the ``actionframes`` distribution's own ``setup.cfg``,
exactly as a third party's are.

The registry works in two phases:

1. **find** (:func:`find`, :func:`available`) reads installed metadata only, nothing is
   imported. It yields immutable, sorted :class:`PluginRecord` s carrying the
   distribution, its version and the entry point. Identical duplicates (the same
   distribution listed twice, as editable installs do) collapse silently.
2. **load** (:func:`load`, :func:`load_record`) imports the target and checks the contract:
   a class, a subclass of the group's base class, no abstract method left. A name claimed
   by two different targets is refused with both distributions named.

Every failure is a :class:`~actionframes.errors.PluginError` whose message starts with
``dist[name] (group)`` and whose ``__cause__`` is the original exception; an unknown
name raises :class:`~actionframes.errors.UnknownNameError` listing the valid names.
Nothing is skipped silently.

Results are cached in-process; :func:`refresh` forgets them (call it after installing a
plugin into a running interpreter).

Autoloading can be restricted, e.g. when the environment holds a broken plugin:

``ACTIONFRAMES_DISABLE_PLUGIN_AUTOLOAD=1``
    only the plugins of the ``actionframes`` distribution itself are found.
``ACTIONFRAMES_PLUGINS=dist1,dist2``
    allow-list: the built-ins plus the plugins of the listed distributions (names
    compared after PEP 503 normalisation, so ``actionframes_example`` matches
    ``actionframes-example``); takes precedence over the variable above.

Both are read at every call (the metadata cache holds the unfiltered scan), or pass an
explicit :class:`AutoloadPolicy` as ``policy=``.
"""

from __future__ import annotations

import importlib
import importlib.metadata as importlib_metadata
import inspect
import os
import re
import threading
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from actionframes.errors import PluginError, UnknownNameError

TASKS = "actionframes.tasks"
CRITERIA = "actionframes.criteria"
FRAMES = "actionframes.frames"

#: The plugin groups, in display order.
GROUPS: tuple[str, ...] = (TASKS, CRITERIA, FRAMES)

#: The base class (module, attribute) each group's plugins must subclass.
BASES: Mapping[str, tuple[str, str]] = {
    TASKS: ("actionframes.descriptors.task", "Task"),
    CRITERIA: ("actionframes.descriptors.criterion", "Criterion"),
    FRAMES: ("actionframes.descriptors.frame", "Frame"),
}

#: What one plugin of each group is called in messages.
KINDS: Mapping[str, str] = {TASKS: "task", CRITERIA: "criterion", FRAMES: "frame"}

#: The distribution that ships the built-in plugins.
BUILTIN_DISTRIBUTION = "actionframes"

DISABLE_ENV = "ACTIONFRAMES_DISABLE_PLUGIN_AUTOLOAD"
ALLOW_ENV = "ACTIONFRAMES_PLUGINS"

_FALSE_WORDS = frozenset({"", "0", "false", "no", "off"})


def normalize_distribution_name(name: str) -> str:
    """PEP 503 normalised distribution name: ``Foo_Bar.baz`` → ``foo-bar-baz``."""
    return re.sub(r"[-_.]+", "-", name).lower()


# ----------------------------------------------------------------------------------------
# records
# ----------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True, order=True)
class PluginRecord:
    """One installed plugin entry point, as read from metadata (nothing imported).

    Attributes:
        group: entry point group, e.g. ``"actionframes.tasks"``.
        name: entry point name, the name users write, e.g. ``"height"``.
        value: the target ``"module:attr"`` (as written, extras included if any).
        distribution: name of the distribution that declares it, e.g. ``"actionframes-example"``.
        version: that distribution's version.
    """

    group: str
    name: str
    value: str
    distribution: str
    version: str

    @property
    def label(self) -> str:
        """``dist[name] (group)``, the prefix of every message about this plugin."""
        return f"{self.distribution}[{self.name}] ({self.group})"

    @property
    def entry_point(self) -> importlib_metadata.EntryPoint:
        """The entry point, for :meth:`~importlib.metadata.EntryPoint.load`."""
        return importlib_metadata.EntryPoint(name=self.name, value=self.value, group=self.group)

    @property
    def malformed(self) -> str:
        """Why :attr:`value` is not a valid ``module:attr`` reference ('' when it is)."""
        try:
            ep = self.entry_point
            ep.module, ep.attr  # noqa: B018 - importlib parses the value lazily, failing with AttributeError
        except Exception:
            return (
                f"{self.label}: malformed entry point value {self.value!r}; expected 'module' or "
                "'module:attr' (e.g. 'my_plugins.tasks:Height')"
            )
        return ""

    def _checked(self) -> importlib_metadata.EntryPoint:
        problem = self.malformed
        if problem:
            raise PluginError(problem)
        return self.entry_point

    @property
    def module(self) -> str:
        """The module part of :attr:`value`.

        Raises:
            PluginError: the value is malformed.
        """
        return self._checked().module

    @property
    def attr(self) -> str:
        """The attribute part of :attr:`value` (may be dotted).

        Raises:
            PluginError: the value is malformed.
        """
        return self._checked().attr

    @property
    def target(self) -> str:
        """``module:attr`` without extras (the value as written when it is malformed)."""
        if self.malformed:
            return self.value
        ep = self.entry_point
        return f"{ep.module}:{ep.attr}" if ep.attr else ep.module

    @property
    def builtin(self) -> bool:
        """True for the plugins of the ``actionframes`` distribution itself."""
        return normalize_distribution_name(self.distribution) == BUILTIN_DISTRIBUTION


@dataclass(frozen=True, slots=True)
class AutoloadPolicy:
    """Which distributions' plugins are found.

    The plugins of the ``actionframes`` distribution are always admitted.

    Attributes:
        disabled: admit no third-party distribution (unless listed in ``allow``).
        allow: normalised names of the third-party distributions to admit; ``None``
            means no allow-list (all admitted unless ``disabled``).
    """

    disabled: bool = False
    allow: frozenset[str] | None = None

    @classmethod
    def from_environment(cls, environ: Mapping[str, str] | None = None) -> AutoloadPolicy:
        """The policy set by ``ACTIONFRAMES_DISABLE_PLUGIN_AUTOLOAD`` and ``ACTIONFRAMES_PLUGINS``."""
        env = os.environ if environ is None else environ
        disabled = env.get(DISABLE_ENV, "").strip().lower() not in _FALSE_WORDS
        raw = env.get(ALLOW_ENV, "")
        names = [n for n in re.split(r"[,\s]+", raw) if n]
        allow = frozenset(normalize_distribution_name(n) for n in names) if names else None
        return cls(disabled=disabled, allow=allow)

    @classmethod
    def everything(cls) -> AutoloadPolicy:
        """Admit every installed distribution (ignore the environment)."""
        return cls()

    @property
    def restricted(self) -> bool:
        """True when some third-party distribution may be excluded."""
        return self.disabled or self.allow is not None

    def admits(self, distribution: str) -> bool:
        """Whether the plugins of ``distribution`` are found under this policy."""
        norm = normalize_distribution_name(distribution)
        if norm == BUILTIN_DISTRIBUTION:
            return True
        if self.allow is not None:
            return norm in self.allow
        return not self.disabled

    def describe(self) -> str:
        """Which variable restricts autoloading, for messages (empty when unrestricted)."""
        if self.allow is not None:
            return f"{ALLOW_ENV}={','.join(sorted(self.allow))}"
        if self.disabled:
            return f"{DISABLE_ENV}=1"
        return ""


# ----------------------------------------------------------------------------------------
# phase one: find (metadata only)
# ----------------------------------------------------------------------------------------
_lock = threading.RLock()
_scan_cache: tuple[PluginRecord, ...] | None = None
_class_cache: dict[PluginRecord, type] = {}


def _check_group(group: str) -> None:
    if group not in BASES:
        raise UnknownNameError("plugin group", group, GROUPS)


def _distribution_name(dist: importlib_metadata.Distribution) -> str:
    try:
        name = dist.metadata["Name"]
    except Exception:  # a dist-info without readable METADATA
        name = None
    if not name:
        path = getattr(dist, "_path", None)
        return f"<unnamed distribution at {path}>" if path is not None else "<unnamed distribution>"
    return str(name)


def _scan(distributions: Iterable[importlib_metadata.Distribution]) -> tuple[PluginRecord, ...]:
    """All plugin records of our groups in ``distributions``, identical ones collapsed, sorted."""
    seen: dict[tuple[str, str, str], PluginRecord] = {}
    for dist in distributions:
        try:
            eps = dist.entry_points
        except Exception as exc:
            dname = _distribution_name(dist)
            raise PluginError(f"{dname}: cannot read its entry points: {type(exc).__name__}: {exc}") from exc
        ours = [ep for ep in eps if ep.group in BASES]
        if not ours:
            continue
        dname = _distribution_name(dist)
        version = str(dist.version or "")
        for ep in ours:
            rec = PluginRecord(
                group=ep.group, name=ep.name, value=ep.value.strip(), distribution=dname, version=version
            )
            key = (rec.group, rec.name, rec.target)
            old = seen.get(key)
            # the same target under the same name is one plugin, however often it is listed
            if old is None or rec < old:
                seen[key] = rec
    return tuple(sorted(seen.values()))


def _installed_distributions() -> Iterable[importlib_metadata.Distribution]:
    """Every installed distribution (the default search space)."""
    return importlib_metadata.distributions()


def _all_records(distributions: Iterable[importlib_metadata.Distribution] | None) -> tuple[PluginRecord, ...]:
    global _scan_cache
    if distributions is not None:
        return _scan(distributions)
    with _lock:
        if _scan_cache is None:
            _scan_cache = _scan(_installed_distributions())
        return _scan_cache


def _policy(policy: AutoloadPolicy | None) -> AutoloadPolicy:
    return AutoloadPolicy.from_environment() if policy is None else policy


def find(
    group: str,
    distributions: Iterable[importlib_metadata.Distribution] | None = None,
    *,
    policy: AutoloadPolicy | None = None,
) -> tuple[PluginRecord, ...]:
    """Phase one: the plugins installed in ``group``, read from metadata only.

    Args:
        group: one of :data:`GROUPS`.
        distributions: where to look; default: every installed distribution (cached
            until :func:`refresh`). Tests pass ``importlib.metadata.PathDistribution`` s.
        policy: which distributions are admitted; default: from the environment
            (``ACTIONFRAMES_DISABLE_PLUGIN_AUTOLOAD``, ``ACTIONFRAMES_PLUGINS``).

    Returns:
        The records sorted by (group, name, value, distribution, version). A name may appear more than once
        when two distributions claim it for different targets; :func:`load` refuses it.

    Raises:
        UnknownNameError: ``group`` is not a plugin group.
    """
    _check_group(group)
    pol = _policy(policy)
    return tuple(r for r in _all_records(distributions) if r.group == group and pol.admits(r.distribution))


def excluded(
    group: str | None = None,
    distributions: Iterable[importlib_metadata.Distribution] | None = None,
    *,
    policy: AutoloadPolicy | None = None,
) -> tuple[PluginRecord, ...]:
    """The installed plugins that the autoload policy leaves out (all groups by default)."""
    if group is not None:
        _check_group(group)
    pol = _policy(policy)
    return tuple(
        r for r in _all_records(distributions) if (group is None or r.group == group) and not pol.admits(r.distribution)
    )


def available(
    group: str,
    distributions: Iterable[importlib_metadata.Distribution] | None = None,
    *,
    policy: AutoloadPolicy | None = None,
) -> tuple[str, ...]:
    """The plugin names of ``group``, sorted and unique (metadata only)."""
    return tuple(sorted({r.name for r in find(group, distributions, policy=policy)}))


def _join(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def clash_message(records: Iterable[PluginRecord]) -> str:
    """The message for one name claimed by several different targets."""
    recs = sorted(records)
    parts = [f"{r.label} -> {r.target}" for r in recs]
    dists = sorted({f"{r.distribution} {r.version}".strip() for r in recs})
    return (
        f"name clash: {_join(parts)} claim the same name for different targets; "
        f"uninstall one of {_join(dists)}, or leave one out with {ALLOW_ENV}"
    )


def resolve(
    group: str,
    name: str,
    distributions: Iterable[importlib_metadata.Distribution] | None = None,
    *,
    policy: AutoloadPolicy | None = None,
) -> PluginRecord:
    """The one record for ``name`` in ``group`` (metadata only).

    Raises:
        UnknownNameError: no admitted plugin of that name; the message lists the valid
            names (and says so when the name exists but the autoload policy leaves it out).
        PluginError: two distributions claim the name for different targets.
    """
    dists = None if distributions is None else list(distributions)
    pol = _policy(policy)
    records = find(group, dists, policy=pol)
    matches = [r for r in records if r.name == name]
    if not matches:
        err = UnknownNameError(f"{KINDS[group]} plugin", name, {r.name for r in records}, where=group)
        hidden = [r for r in excluded(group, dists, policy=pol) if r.name == name]
        if hidden:
            who = _join(sorted({r.distribution for r in hidden}))
            err.args = (f"{err.args[0]}; {name!r} is provided by {who}, which is not loaded because {pol.describe()}",)
        raise err
    if len(matches) > 1:
        raise PluginError(clash_message(matches))
    return matches[0]


# ----------------------------------------------------------------------------------------
# phase two: load (import and check)
# ----------------------------------------------------------------------------------------
def base_class(group: str) -> type:
    """The contract (base class) of ``group``'s plugins."""
    _check_group(group)
    module, attr = BASES[group]
    return getattr(importlib.import_module(module), attr)


def _qualname(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def check_class(obj: object, group: str, label: str | None = None) -> type:
    """Check that ``obj`` fulfils ``group``'s contract and return it.

    A class, a subclass of the group's base, no abstract method left unimplemented.

    Args:
        obj: the loaded entry point target.
        group: one of :data:`GROUPS`.
        label: message prefix, normally ``dist[name] (group)``.

    Raises:
        PluginError: the contract is not fulfilled.
    """
    base = base_class(group)
    prefix = f"{label}: " if label else ""
    what = getattr(obj, "__qualname__", None) or repr(obj)
    if not inspect.isclass(obj):
        raise PluginError(
            f"{prefix}{what} is not a class (got {type(obj).__name__}); expected a subclass of {_qualname(base)}"
        )
    if not issubclass(obj, base):
        raise PluginError(f"{prefix}{_qualname(obj)} is not a subclass of {_qualname(base)}")
    abstract = sorted(getattr(obj, "__abstractmethods__", ()))
    if abstract:
        raise PluginError(f"{prefix}{_qualname(obj)} leaves abstract method(s) unimplemented: {', '.join(abstract)}")
    return obj


def load_record(record: PluginRecord, *, cache: bool = True) -> type:
    """Phase two for one record: import its target and check the contract.

    Raises:
        PluginError: the entry point value is malformed, the target cannot be imported
            (``cannot import ...``, original exception chained; a ``sys.exit()`` at
            import included), or fails :func:`check_class`.
    """
    if cache:
        with _lock:
            hit = _class_cache.get(record)
        if hit is not None:
            return hit
    entry_point = record._checked()
    try:
        obj = entry_point.load()
    except SystemExit as exc:  # sys.exit() at import must not end the program that loads it
        raise PluginError(
            f"{record.label}: cannot import {record.target}: the module called sys.exit({exc.code!r}) "
            "while being imported"
        ) from exc
    except Exception as exc:
        raise PluginError(f"{record.label}: cannot import {record.target}: {type(exc).__name__}: {exc}") from exc
    cls = check_class(obj, record.group, record.label)
    if cache:
        with _lock:
            _class_cache[record] = cls
    return cls


def load(
    group: str,
    name: str,
    distributions: Iterable[importlib_metadata.Distribution] | None = None,
    *,
    policy: AutoloadPolicy | None = None,
) -> type:
    """Phase two: the checked plugin class called ``name`` in ``group``.

    Args:
        group: one of :data:`GROUPS`.
        name: the entry point name.
        distributions: as for :func:`find`; when given, nothing is cached.
        policy: as for :func:`find`.

    Raises:
        UnknownNameError: no such plugin (the message lists the valid names).
        PluginError: a name clash, an import failure or a broken contract; the message
            starts with ``dist[name] (group)`` and the cause is chained.
    """
    record = resolve(group, name, distributions, policy=policy)
    return load_record(record, cache=distributions is None)


def load_task(name: str, **kwargs: Any) -> type:
    """The task descriptor class registered as ``name`` (see :func:`load`)."""
    return load(TASKS, name, **kwargs)


def load_criterion(name: str, **kwargs: Any) -> type:
    """The null-space criterion class registered as ``name`` (see :func:`load`)."""
    return load(CRITERIA, name, **kwargs)


def load_frame(name: str, **kwargs: Any) -> type:
    """The reference frame class registered as ``name`` (see :func:`load`)."""
    return load(FRAMES, name, **kwargs)


def refresh() -> None:
    """Forget the cached metadata scan and loaded classes (e.g. after ``pip install``)."""
    global _scan_cache
    with _lock:
        _scan_cache = None
        _class_cache.clear()
    importlib.invalidate_caches()


# ----------------------------------------------------------------------------------------
# describing a plugin class: parameters from the constructor signature and docstring
# ----------------------------------------------------------------------------------------
_SECTION_HEADERS = frozenset({"args", "arguments", "parameters", "keyword args", "keyword arguments", "attributes"})
_PARAM_SECTIONS = frozenset({"args", "arguments", "parameters", "keyword args", "keyword arguments"})
_ANY_HEADER = re.compile(r"^([A-Z][A-Za-z ]*):\s*$")
_ENTRY = re.compile(r"^\*{0,2}(?P<name>[A-Za-z_]\w*)\s*(?:\((?P<type>[^)]*)\))?\s*:\s*(?P<text>.*)$")

_EMPTY = inspect.Parameter.empty


def parse_docstring_args(doc: str | None) -> dict[str, str]:
    """Parameter descriptions from the Google-style ``Args:`` section(s) of ``doc``.

    ``name: text`` and ``name (type): text`` entries are recognised; continuation lines
    (indented further) are joined with single spaces.
    """
    if not doc:
        return {}
    lines = inspect.cleandoc(doc).expandtabs().splitlines()
    out: dict[str, str] = {}
    section_indent: int | None = None  # indent of the current Args: header, None outside
    entry_indent: int | None = None
    current: str | None = None
    for line in lines:
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        header = _ANY_HEADER.match(stripped)
        if section_indent is not None and stripped and indent <= section_indent:
            section_indent = None  # dedent: the section ended
            current = None
        if section_indent is None:
            if header and header.group(1).lower() in _PARAM_SECTIONS:
                section_indent, entry_indent, current = indent, None, None
            continue
        if not stripped:
            continue
        if entry_indent is None:
            entry_indent = indent
        if indent <= entry_indent:
            m = _ENTRY.match(stripped)
            current = m.group("name") if m else None
            if m:
                out[m.group("name")] = m.group("text").strip()
        elif current is not None:
            out[current] = f"{out[current]} {stripped}".strip()
    return out


def _own_doc(cls: type) -> str:
    doc = vars(cls).get("__doc__")
    return inspect.cleandoc(doc) if isinstance(doc, str) else ""


def summary(cls: type) -> str:
    """The first line of the class's own docstring ('' when it has none)."""
    doc = _own_doc(cls)
    return doc.splitlines()[0].strip() if doc else ""


@dataclass(frozen=True, slots=True)
class ParameterInfo:
    """One constructor parameter of a plugin.

    Attributes:
        name: keyword name.
        kind: ``"keyword"`` (keyword-only), ``"positional-or-keyword"`` or ``"positional"``.
        required: True when it has no default.
        default: the default value (``None`` when required; see ``required``).
        annotation: the annotation as text ('' when none).
        description: from the ``Args:`` section of the class docstring (or a base
            class's, for inherited parameters); '' when undocumented.
        defined_in: qualified name of the class whose ``__init__`` declares it.
    """

    name: str
    kind: str
    required: bool
    default: Any = None
    annotation: str = ""
    description: str = ""
    defined_in: str = ""

    def format(self) -> str:
        """``name`` or ``name=default``."""
        return self.name if self.required else f"{self.name}={self.default!r}"


_KIND_NAMES = {
    inspect.Parameter.KEYWORD_ONLY: "keyword",
    inspect.Parameter.POSITIONAL_OR_KEYWORD: "positional-or-keyword",
    inspect.Parameter.POSITIONAL_ONLY: "positional",
}


def parameters(cls: type) -> tuple[ParameterInfo, ...]:
    """The user-facing constructor parameters of a plugin class.

    The leading ``robot`` parameter (given by the framework) is left out. When an
    ``__init__`` forwards ``**kwargs``, the parameters of the next ``__init__`` up the MRO
    are included too (e.g. a task's inherited ``target`` and ``weight``).
    """
    docs = [parse_docstring_args(_own_doc(k)) for k in cls.__mro__ if k is not object]
    out: list[ParameterInfo] = []
    seen: set[str] = set()
    for klass in cls.__mro__:
        if klass is object:
            break
        init = vars(klass).get("__init__")
        if init is None:
            continue
        try:
            sig = inspect.signature(init)
        except (TypeError, ValueError):
            break
        params = list(sig.parameters.values())[1:]  # drop self
        if params and params[0].name == "robot" and params[0].kind is not inspect.Parameter.KEYWORD_ONLY:
            params = params[1:]
        forwards = False
        for p in params:
            if p.kind is inspect.Parameter.VAR_KEYWORD:
                forwards = True
                continue
            if p.kind is inspect.Parameter.VAR_POSITIONAL or p.name in seen:
                continue
            seen.add(p.name)
            description = next((d[p.name] for d in docs if p.name in d), "")
            annotation = (
                ""
                if p.annotation is _EMPTY
                else (p.annotation if isinstance(p.annotation, str) else inspect.formatannotation(p.annotation))
            )
            out.append(
                ParameterInfo(
                    name=p.name,
                    kind=_KIND_NAMES[p.kind],
                    required=p.default is _EMPTY,
                    default=None if p.default is _EMPTY else p.default,
                    annotation=annotation,
                    description=description,
                    defined_in=klass.__qualname__,
                )
            )
        if not forwards:
            break
    return tuple(out)


@dataclass(frozen=True, slots=True)
class PluginInfo:
    """A plugin record with what loading it told us (for listings).

    Attributes:
        record: the metadata record.
        cls: the loaded, checked class; ``None`` when loading failed.
        summary: first line of the class docstring.
        parameters: the constructor parameters.
        error: the loading error message ('' when it loaded).
    """

    record: PluginRecord
    cls: type | None = None
    summary: str = ""
    parameters: tuple[ParameterInfo, ...] = field(default=())
    error: str = ""

    @property
    def ok(self) -> bool:
        return not self.error


def describe(
    group: str,
    distributions: Iterable[importlib_metadata.Distribution] | None = None,
    *,
    policy: AutoloadPolicy | None = None,
) -> tuple[PluginInfo, ...]:
    """Find and load every plugin of ``group``, collecting errors instead of raising.

    A clashing name gives one entry per claimant, each with the clash message.
    """
    dists = None if distributions is None else list(distributions)
    records = find(group, dists, policy=policy)
    by_name: dict[str, list[PluginRecord]] = {}
    for r in records:
        by_name.setdefault(r.name, []).append(r)
    out: list[PluginInfo] = []
    for r in records:
        claimants = by_name[r.name]
        if len(claimants) > 1:
            out.append(PluginInfo(record=r, error=clash_message(claimants)))
            continue
        try:
            cls = load_record(r, cache=dists is None)
        except PluginError as exc:
            out.append(PluginInfo(record=r, error=str(exc)))
            continue
        out.append(PluginInfo(record=r, cls=cls, summary=summary(cls), parameters=parameters(cls)))
    return tuple(out)


__all__ = [
    "TASKS",
    "CRITERIA",
    "FRAMES",
    "GROUPS",
    "BASES",
    "KINDS",
    "BUILTIN_DISTRIBUTION",
    "DISABLE_ENV",
    "ALLOW_ENV",
    "PluginRecord",
    "AutoloadPolicy",
    "PluginInfo",
    "ParameterInfo",
    "find",
    "excluded",
    "available",
    "resolve",
    "load",
    "load_record",
    "load_task",
    "load_criterion",
    "load_frame",
    "refresh",
    "base_class",
    "check_class",
    "clash_message",
    "normalize_distribution_name",
    "parse_docstring_args",
    "parameters",
    "summary",
    "describe",
]
