"""``py.typed`` is honest: every public function and method of the package is annotated.

mypy (``mypy.ini``, run by ``.ci/run``) checks the code against the annotations; this test
checks that the public API has them, module by module, including the modules whose private
numba kernels stay unannotated (numba types them when it compiles).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import actionframes

#: Modules that are run as scripts or only hold kernels, not API.
SKIPPED = {"actionframes.model._kernels", "actionframes.physics._pybullet"}


def public_modules() -> list[str]:
    names = ["actionframes"]
    for info in pkgutil.walk_packages(actionframes.__path__, "actionframes."):
        if info.name not in SKIPPED and not info.name.rsplit(".", 1)[1].startswith("_"):
            names.append(info.name)
    return sorted(names)


def missing_annotations(function: object, where: str) -> list[str]:
    function = inspect.unwrap(function)  # type: ignore[arg-type]
    if not inspect.isfunction(function):
        return []  # compiled kernels (numba dispatchers) and builtins
    signature = inspect.signature(function)
    missing = [
        f"{where}({name})"
        for name, p in signature.parameters.items()
        if name not in ("self", "cls") and p.annotation is inspect.Parameter.empty
    ]
    if signature.return_annotation is inspect.Signature.empty and function.__name__ != "__init__":
        missing.append(f"{where} -> ?")
    return missing


def public_api_gaps(module_name: str) -> list[str]:
    module = importlib.import_module(module_name)
    gaps: list[str] = []
    for name, value in vars(module).items():
        if name.startswith("_") or getattr(value, "__module__", None) != module_name:
            continue
        if inspect.isclass(value):
            for attr, member in vars(value).items():
                if attr.startswith("_") and attr != "__init__":
                    continue
                if attr != "__init__" and any(attr in vars(base) for base in value.__mro__[1:-1]):
                    continue  # an override: typed where the base class declares it
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                elif isinstance(member, property):
                    member = member.fget
                if inspect.isfunction(member) and member.__module__ == module_name:  # not typing.Protocol's __init__
                    gaps += missing_annotations(member, f"{module_name}.{name}.{attr}")
        elif inspect.isfunction(value):
            gaps += missing_annotations(value, f"{module_name}.{name}")
    return gaps


def test_every_public_function_is_annotated():
    gaps = [gap for module in public_modules() for gap in public_api_gaps(module)]
    assert not gaps, "unannotated public API:\n" + "\n".join(gaps)


def test_the_check_finds_a_missing_annotation():
    def documented(x, y: int):  # noqa: ANN001 - the defect this test looks for
        return x

    assert missing_annotations(documented, "f") == ["f(x)", "f -> ?"]
