"""Which parameters a kernel may write, read from its source; and a kernel called read-only
from Python and writable from another kernel compiles once."""

from __future__ import annotations

import sys

import numpy as np
from numba import njit

from actionframes._jit.written import read_only_parameters, written_parameters
from actionframes.parameters import read_only_view


def _written(f) -> set[str]:
    names = f.__code__.co_varnames[: f.__code__.co_argcount]
    return {names[i] for i in written_parameters(f)}


def _read_only(f) -> set[str]:
    names = f.__code__.co_varnames[: f.__code__.co_argcount]
    return {names[i] for i in read_only_parameters(f)}


def item(a, b):
    b[0] = a[0]


def through_a_view(a, b):
    v = b[1:].reshape((-1, 1))
    v[0, 0] = a[0]


def through_a_loop(a, b):
    for row in b:
        row[0] = a[0]


def in_place(a, b):
    b += a


def tuple_target(a, b, c):
    b[0], c[0] = a[0], a[1]


def by_method(a, b):
    b.fill(a[0])


def to_an_unknown_function(a, b):
    np.copyto(b, a)


def numbers_only(a, b):
    n = a.shape[0]
    for i in range(n):
        b[i] = len(a) + abs(a[i])


def returns_a_view(a, b):
    b[0] = 1.0
    return a[1:]


def returns_new(a, b):
    return a + b


def nested(a, b):
    def inner():
        return a

    return inner


def test_what_each_function_writes():
    assert _written(item) == {"b"}
    assert _written(through_a_view) == {"b"}
    assert _written(through_a_loop) == {"b"}
    assert _written(in_place) == {"b"}
    assert _written(tuple_target) == {"b", "c"}
    assert _written(by_method) == {"b"}
    assert _written(to_an_unknown_function) == {"a", "b"}  # not known to leave a alone
    assert _written(numbers_only) == {"b"}  # (a's shape and elements are numbers)
    assert _written(nested) == {"a", "b"}  # not followed: everything


def test_a_parameter_returned_is_not_read_only_for_the_caller():
    assert _written(returns_a_view) == {"b"}
    assert _read_only(returns_a_view) == set()  # a comes back (a view), b is written
    assert _read_only(returns_new) == {"a", "b"}


def test_a_kernel_of_ours_is_followed_into_the_kernels_it_calls():
    from actionframes.model import _kernels as K

    f = K.forward_packed.py_func  # passes R, p, axes_w and anchors_w on to forward, which writes them
    assert {"R", "p", "axes_w", "anchors_w"} <= _written(f)
    assert {"tree", "q"} <= _read_only(f)


def _inner(a, out):
    out[0] = a[0] + 1.0


def _outer(a, out):
    _probe_inner(a, out)


# two kernels "of ours" (their module is the package's), compiled here, not cached
_inner.__module__ = _outer.__module__ = "actionframes._probe"
_probe_inner = njit(_inner)
_probe_outer = njit(_outer)


def test_a_kernel_called_read_only_from_python_and_writable_from_a_kernel_compiles_once():
    a, out = np.arange(3.0), np.zeros(1)
    _probe_outer(a, out)  # from a kernel: a writable a
    _probe_inner(read_only_view(a), out)  # from Python: a read-only a
    assert out[0] == 1.0
    assert len(_probe_inner.signatures) == 1, _probe_inner.signatures
    a_type, out_type = _probe_inner.signatures[0]
    assert not a_type.mutable and out_type.mutable


def test_every_kernel_of_the_package_is_read():
    from numba.core.registry import CPUDispatcher

    import actionframes.control._tick  # noqa: F401  (imports most kernels)

    kernels = [
        v
        for name, module in list(sys.modules.items())
        if name.startswith("actionframes")
        for v in vars(module).values()
        if isinstance(v, CPUDispatcher) and v.py_func.__module__ == name
    ]
    assert len(kernels) > 100
    read = [k for k in kernels if read_only_parameters(k.py_func)]
    assert len(read) > 0.7 * len(kernels)  # most kernels have inputs the reading finds


def into_an_output_argument(a, b, c):
    np.sqrt(a, b)  # a ufunc's output after its input
    np.dot(a, a, c)


def test_a_known_function_writes_its_output_arguments():
    assert _written(into_an_output_argument) == {"b", "c"}


def _writes(a, out):
    out[0] = a[0] * 2.0


def _calls_writes(a, out):
    _probe_writes(a, out)


_writes.__module__ = _calls_writes.__module__ = "actionframes._probe"
_probe_writes = njit(_writes)
_probe_calls_writes = njit(_calls_writes)


def test_a_wrong_reading_costs_a_compile_not_a_wrong_result(monkeypatch):
    """Were the reading to call a written parameter unwritten, numba refuses the read-only
    version (no writes to a read-only array) and the call keeps the caller's flags."""
    from actionframes._jit import written

    monkeypatch.setitem(written._CACHE, _writes, (frozenset(), frozenset()))  # "writes nothing": wrong
    assert written.read_only_parameters(_writes) == {0, 1}
    a, out = np.arange(1.0, 4.0), np.zeros(1)
    _probe_calls_writes(a, out)
    assert out[0] == 2.0
    ((a_type, out_type),) = _probe_writes.signatures
    assert out_type.mutable  # the version of the caller's flags
