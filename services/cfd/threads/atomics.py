"""Atomic operations on int64 array elements, for numba kernels whose threads wait on
each other (time/shared_sweeps.py).

numba has no atomics of its own, and a plain load in a spin loop may be hoisted out of
it by the compiler. These intrinsics emit LLVM's atomic instructions: a load with
acquire order (no later load or store moves before it), a store with release order
(no earlier one moves after it), fetch-add and compare-exchange, sequentially
consistent. On x86 the first two are plain moves; what they buy is the compiler's
promise, and the pairing of a release store with an acquire load makes every write
before the store visible to the thread that loaded it.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


def _element_pointer(context, builder, array_type, array, index):
    ary = context.make_array(array_type)(context, builder, array)
    return cgutils.get_item_pointer(context, builder, array_type, ary, [index])


@intrinsic
def load_acquire(typingctx, array, index):
    """array[index] (int64), read atomically with acquire order."""
    def codegen(context, builder, signature, args):
        pointer = _element_pointer(context, builder, signature.args[0], args[0], args[1])
        return builder.load_atomic(pointer, "acquire", 8)
    return types.int64(array, index), codegen


@intrinsic
def store_release(typingctx, array, index, value):
    """array[index] = value (int64), written atomically with release order."""
    def codegen(context, builder, signature, args):
        pointer = _element_pointer(context, builder, signature.args[0], args[0], args[1])
        builder.store_atomic(args[2], pointer, "release", 8)
        return context.get_dummy_value()
    return types.void(array, index, types.int64), codegen


@intrinsic
def fetch_add(typingctx, array, index, value):
    """array[index] += value atomically; returns the value before (int64)."""
    def codegen(context, builder, signature, args):
        pointer = _element_pointer(context, builder, signature.args[0], args[0], args[1])
        return builder.atomic_rmw("add", pointer, args[2], "seq_cst")
    return types.int64(array, index, types.int64), codegen


@intrinsic
def compare_exchange(typingctx, array, index, expected, new):
    """array[index] = new if it equals expected, atomically; returns the value found."""
    def codegen(context, builder, signature, args):
        pointer = _element_pointer(context, builder, signature.args[0], args[0], args[1])
        pair = builder.cmpxchg(pointer, args[2], args[3], "seq_cst", "seq_cst")
        return builder.extract_value(pair, 0)
    return types.int64(array, index, types.int64, types.int64), codegen


@intrinsic
def spin_pause(typingctx):
    """A spin-wait hint to the core (x86 PAUSE; nothing elsewhere)."""
    def codegen(context, builder, signature, args):
        if "x86" in builder.module.triple or "i686" in builder.module.triple:
            signature_void = ir.FunctionType(ir.VoidType(), [])
            builder.call(builder.module.declare_intrinsic("llvm.x86.sse2.pause", fnty=signature_void), [])
        return context.get_dummy_value()
    return types.void(), codegen


@intrinsic
def yield_cpu(typingctx):
    """Give the core to another runnable thread (libc's sched_yield; a PAUSE where there
    is none): a thread that waits long lets a partner that shares its core run."""
    def codegen(context, builder, signature, args):
        triple = builder.module.triple
        if "linux" in triple or "darwin" in triple:
            function = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.IntType(32), []),
                                                      "sched_yield")
            builder.call(function, [])
        return context.get_dummy_value()
    return types.void(), codegen
