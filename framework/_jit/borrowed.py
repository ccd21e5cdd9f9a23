"""Arrays that compiled code passes around without counting references: :func:`borrowed`.

numba counts references to every array it passes to a compiled function and to every view
it makes (an atomic increment and decrement each, a few ns). The compiled tick's kernels
passed and viewed arrays about 1100 times per tick, and the counting took about 40% of
its time. A borrowed array is the same array without an owner (a NULL meminfo, as
``numba.carray`` makes), which numba does not count; views of it are borrowed too.
"""

from __future__ import annotations

from numba import types
from numba.extending import intrinsic

from actionframes._jit import cache as _numba_cache
from actionframes._jit.written import leaves_arguments_alone

_numba_cache.configure()  # before the first @njit(cache=True)


@leaves_arguments_alone
@intrinsic
def borrowed(typingctx, a):
    """``a`` (an array, in compiled code) without its owner: the same data, shape, strides
    and type, not reference counted. Valid only while ``a`` itself is alive (an argument
    of the outermost compiled call, or an array that call holds); never return it to
    Python, nor keep it beyond that call."""
    if not isinstance(a, types.Array):
        return None

    def codegen(context, builder, signature, args):
        source = context.make_array(a)(context, builder, args[0])
        alias = context.make_array(a)(context, builder)
        context.populate_array(
            alias, data=source.data, shape=source.shape, strides=source.strides, itemsize=source.itemsize, meminfo=None
        )
        return alias._getvalue()

    return a(a), codegen


__all__ = ["borrowed"]
