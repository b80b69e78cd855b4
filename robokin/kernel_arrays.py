"""Arrays a kernel borrows from its caller: no reference counting inside the call.

numba counts a reference to an array (an atomic increment and decrement of
its meminfo) for every view, and for every array argument of every helper it
calls, inlined ones included, where its pruning pass cannot pair them up. In
the closed-form kernel, whose helpers take ``F`` and the scratch arrays
several times per branch, those atomic operations were ~15 % of a target's
time. An array with no meminfo is counted by nobody (numba's incref and
decref skip a null meminfo, as for :func:`numba.carray` arrays), and its views
have none either.

:func:`borrowed` gives such an array for an argument of the kernel's entry:
the Python caller holds the argument, and so its memory, for the whole call.
Never borrow an array the kernel allocates (numba frees it after its last use
in the code, not at the end of the call), and never return a borrowed array
or keep it beyond the call.

Needs numba (imported by the kernel modules only).
"""

from __future__ import annotations

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def borrowed(typingctx, arr):
    """``arr`` (an array argument of the entry) with no meminfo: views of it count nothing.

    The same data, shape and strides; its meminfo and parent are null.
    """
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        ary = context.make_array(arr)(context, builder, value=args[0])
        ary.meminfo = cgutils.get_null_value(ary.meminfo.type)
        ary.parent = cgutils.get_null_value(ary.parent.type)
        return ary._getvalue()

    return arr(arr), codegen
