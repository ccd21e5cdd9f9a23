"""Which array arguments a kernel may write: read from its source, conservatively.

A kernel called from Python with read-only inputs and from another kernel with writable
ones would be compiled twice, once per combination of write flags (numba types an array's
write flag). :mod:`actionframes._jit.cache` types the calls between kernels with the
parameters a kernel never writes read-only, so that both callers share one compiled
version; this module says which parameters those are.

A parameter counts as written when anything that may alias it (itself, a view, a name
assigned from an expression that mentions it, a loop variable over it) is

- the target of an item assignment (``a[i] = ...``, ``a[i] += ...``) or of ``a += ...``;
- passed to a call that may write it: a kernel of ours that writes that parameter (read
  the same way), or any function not known to leave its arguments alone;
- the object of a method call other than a known reading one.

The reading is an over-approximation: a parameter it calls unwritten is never written, so
numba's own type check (no assignment to a read-only array) never fails because of it; a
parameter it calls written merely keeps the caller's write flag.
"""

from __future__ import annotations

import ast
import builtins
import inspect
import math
import textwrap
from typing import Any

import numpy as np

#: Functions that never write their arguments.
READING_FUNCTIONS: set[Any] = {
    len,
    range,
    min,
    max,
    abs,
    float,
    int,
    bool,
    enumerate,
    zip,
    *(getattr(math, n) for n in dir(math) if callable(getattr(math, n))),
    *(
        getattr(np, n)
        for n in (
            "abs", "absolute", "all", "any", "arccos", "arcsin", "arctan", "arctan2", "argmax", "argmin",
            "array", "asarray", "ascontiguousarray", "clip", "copy", "cos", "cross", "diag", "dot", "empty",
            "empty_like", "exp", "eye", "floor", "full", "full_like", "hypot", "isfinite", "isnan", "log", "max",
            "maximum", "min", "minimum", "ones", "outer", "sign", "sin", "sqrt", "sum", "tan", "trace", "zeros",
            "zeros_like",
        )
    ),
    *(getattr(np.linalg, n) for n in ("cholesky", "det", "eigh", "eigvalsh", "inv", "norm", "qr", "solve", "svd")),
}  # fmt: skip
#: Of those, the ones whose result may be (a view of) an argument.
_ALIASING_FUNCTIONS = {np.asarray, np.ascontiguousarray, enumerate, zip}
#: Of those, the position of an output argument (written); a ufunc's come after its inputs,
#: and an ``out=`` is one for any of them.
_OUTPUT_POSITION = {np.dot: 2, np.clip: 3}
#: Array methods that leave the array alone, and those of them whose result is a view of it.
_READING_METHODS = {
    "all", "any", "argmax", "argmin", "astype", "copy", "dot", "flatten", "max", "mean", "min", "ravel",
    "reshape", "sum", "transpose", "view",
}  # fmt: skip
_VIEW_METHODS = {"ravel", "reshape", "transpose", "view"}
#: Attributes that are numbers, not arrays.
_NUMBER_ATTRIBUTES = {"shape", "size", "ndim", "itemsize", "nbytes"}

_CACHE: dict[Any, tuple[frozenset[int], frozenset[int]]] = {}
_IN_PROGRESS: set[Any] = set()


def leaves_arguments_alone(func: Any) -> Any:
    """Register ``func`` (an intrinsic, say) as never writing its arguments; its result may
    alias them. Returns ``func``, so that it can decorate."""
    READING_FUNCTIONS.add(func)
    _ALIASING_FUNCTIONS.add(func)
    return func


def written_parameters(py_func: Any) -> frozenset[int]:
    """The positions of ``py_func``'s parameters it may write (all of them when its source
    cannot be read)."""
    return _read(py_func)[0]


def read_only_parameters(py_func: Any) -> frozenset[int]:
    """The positions of ``py_func``'s parameters that a caller may pass read-only whatever
    its own array's flag: those it neither writes nor returns (a view of), since the caller
    may write what it gets back."""
    written, returned = _read(py_func)
    return frozenset(range(len(inspect.signature(py_func).parameters))) - written - returned


def _read(py_func: Any) -> tuple[frozenset[int], frozenset[int]]:
    """The parameters ``py_func`` may write, and those its result may share memory with."""
    if py_func in _CACHE:
        return _CACHE[py_func]
    params = inspect.signature(py_func).parameters.values()
    everything = frozenset(range(len(params)))
    if py_func in _IN_PROGRESS or any(p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) for p in params):
        return everything, everything  # a recursion, or positions that do not say which parameter
    _IN_PROGRESS.add(py_func)
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(py_func)))
        fn = next(n for n in tree.body if isinstance(n, ast.FunctionDef))
        reader = _Reader(py_func)
        found = frozenset(reader.written(fn)), frozenset(reader.returned)
    except (OSError, TypeError, SyntaxError, StopIteration, _Unreadable):
        found = everything, everything
    finally:
        _IN_PROGRESS.discard(py_func)
    _CACHE[py_func] = found
    return found


def _ours(func: Any) -> Any:
    """The Python function of a kernel of ours, else None."""
    py_func = getattr(func, "py_func", None)
    return py_func if getattr(py_func, "__module__", "").startswith("actionframes") else None


def _reads(func: Any) -> bool:
    """Whether ``func`` is known to leave its arguments alone."""
    try:
        return func is not None and func in READING_FUNCTIONS
    except TypeError:  # unhashable: not a function
        return False


class _Unreadable(Exception):
    """A construct the reading does not follow (every parameter then counts as written)."""


class _Reader:
    def __init__(self, py_func: Any):
        self.globals = py_func.__globals__
        # the parameters each name may alias
        self.aliases: dict[str, set[int]] = {p: {i} for i, p in enumerate(inspect.signature(py_func).parameters)}
        self.out: set[int] = set()
        self.returned: set[int] = set()

    def written(self, fn: ast.FunctionDef) -> set[int]:
        nodes = [n for n in ast.walk(fn) if n is not fn]
        if any(isinstance(n, (ast.FunctionDef, ast.Lambda, ast.Global, ast.Nonlocal, ast.With)) for n in nodes):
            raise _Unreadable("a nested function, a with block or a global")
        while True:  # the aliases, to a fixed point (a loop's later line may make one)
            before = {k: set(v) for k, v in self.aliases.items()}
            for node in nodes:
                self._alias(node)
            if before == self.aliases:
                break
        for node in nodes:
            self._write(node)
        return self.out

    def _touched(self, e: ast.AST | None) -> set[int]:
        """The parameters whose memory the value of expression ``e`` may share."""
        if e is None or isinstance(e, (ast.Constant, ast.BinOp, ast.UnaryOp, ast.Compare)):
            return set()  # arithmetic makes new arrays, or numbers
        if isinstance(e, ast.Name):
            return set(self.aliases.get(e.id, ()))
        if isinstance(e, (ast.Subscript, ast.Starred)):
            return self._touched(e.value)  # (an index is a number or a slice)
        if isinstance(e, ast.Attribute):
            return set() if e.attr in _NUMBER_ATTRIBUTES else self._touched(e.value)
        if isinstance(e, ast.Call):
            func = e.func
            if isinstance(func, ast.Attribute) and self._touched(func.value) and func.attr in _READING_METHODS:
                return self._touched(func.value) if func.attr in _VIEW_METHODS else set()
            callee = self._resolve(func)
            if _reads(callee) and callee not in _ALIASING_FUNCTIONS:
                return set()
            py_func = _ours(callee)
            if py_func is not None and not any(isinstance(a, ast.Starred) for a in e.args):
                # a kernel of ours: what its result may share
                shared = _read(py_func)[1]
                return {p for i, a in enumerate(e.args) if i in shared for p in self._touched(a)} | {
                    p for k in e.keywords for p in self._touched(k.value)
                }
        found: set[int] = set()  # anything else may share any memory it mentions
        for n in ast.iter_child_nodes(e):
            found |= self._touched(n)
        return found

    def _bind(self, target: ast.AST, params: set[int]) -> None:
        if not params:
            return
        for n in ast.walk(target):
            if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store):
                self.aliases.setdefault(n.id, set()).update(params)

    def _alias(self, node: ast.AST) -> None:
        if isinstance(node, ast.Assign):
            touched = self._touched(node.value)
            for t in node.targets:
                self._bind(t, touched)
        elif isinstance(node, (ast.AnnAssign, ast.NamedExpr)):
            self._bind(node.target, self._touched(node.value))
        elif isinstance(node, (ast.For, ast.comprehension)):
            self._bind(node.target, self._touched(node.iter))

    def _write(self, node: ast.AST) -> None:
        if isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign)):
            for t in node.targets if isinstance(node, ast.Assign) else [node.target]:
                for n in ast.walk(t):
                    if isinstance(n, ast.Subscript) and isinstance(n.ctx, ast.Store):
                        self.out |= self._touched(n.value)
            if isinstance(node, ast.AugAssign) and isinstance(node.target, ast.Name):
                self.out |= self._touched(node.target)  # a += b is in place for an array
        elif isinstance(node, ast.Call):
            self._call(node)
        elif isinstance(node, ast.Return):
            self.returned |= self._touched(node.value)

    def _call(self, node: ast.Call) -> None:
        func = node.func
        if isinstance(func, ast.Attribute) and self._resolve(func.value) is None:
            # a method of an array: it may change the array (not its arguments), unless a reading one
            if func.attr not in _READING_METHODS:
                self.out |= self._touched(func.value)
            return
        callee = self._resolve(func)
        py_func = _ours(callee)
        if _reads(callee):  # only its outputs
            first = callee.nin if isinstance(callee, np.ufunc) else _OUTPUT_POSITION.get(callee, len(node.args))
            outputs = [*node.args[first:], *(k.value for k in node.keywords if k.arg in ("out", None))]
        elif py_func is None or any(isinstance(a, ast.Starred) for a in node.args):
            outputs = [*node.args, *(k.value for k in node.keywords)]  # not known to leave them alone
        else:  # a kernel of ours: what it writes
            writes = written_parameters(py_func)
            names = list(inspect.signature(py_func).parameters)
            outputs = [a for i, a in enumerate(node.args) if i in writes]
            outputs += [k.value for k in node.keywords if k.arg not in names or names.index(k.arg) in writes]
        for a in outputs:
            self.out |= self._touched(a)

    def _resolve(self, func: ast.AST) -> Any:
        """What a call's function expression names in the kernel's module (None when it is
        not a global name or an attribute chain of one)."""
        if isinstance(func, ast.Name):
            if func.id in self.aliases:
                return None
            if func.id in self.globals:
                return self.globals[func.id]
            return getattr(builtins, func.id, None)
        if isinstance(func, ast.Attribute):
            base = self._resolve(func.value)
            return None if base is None else getattr(base, func.attr, None)
        return None


__all__ = ["leaves_arguments_alone", "read_only_parameters", "written_parameters"]
