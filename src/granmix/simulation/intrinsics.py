"""LLVM helpers of the compiled kernels (numba ``@intrinsic``): code numba does not emit.

Each is inlined into the kernels that call it, so it costs no call:

* :func:`prefetch_row`, :func:`prefetch_item`: cache prefetch hints (no effect on results);
* :func:`store_row`: one 16-byte store of a particle's ``(v, t)``;
* :func:`fused_multiply_add`: ``llvm.fma`` (one rounding: the same bits on every machine);
* :func:`power_sums_x4`: the unrolled power sums of the measurement, in a fixed order;
* :func:`unlikely`: a branch hint (no effect on results).

Numba's cache (``cache=True``) keys a kernel on its own source file only: a
change here, in :mod:`.ou` or in :mod:`.rng` is not seen by the kernels that
inline it, so clear the cache after such a change (delete the ``__pycache__``
``*.nbi``/``*.nbc`` files of :mod:`granmix.simulation`, or point
``NUMBA_CACHE_DIR`` at a fresh directory).
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["fused_multiply_add", "power_sums_x4", "prefetch_item", "prefetch_row", "store_row",
           "unlikely"]


def _emit_prefetch(context, builder, array_type, array, indices):
    """Emit ``llvm.prefetch`` of the item of ``array`` at ``indices`` (no bounds check)."""
    view = context.make_array(array_type)(context, builder, array)
    pointer = cgutils.get_item_pointer(context, builder, array_type, view, indices,
                                       wraparound=False, boundscheck=False)
    byte_pointer = ir.IntType(8).as_pointer()
    i32 = ir.IntType(32)
    function_type = ir.FunctionType(ir.VoidType(), [byte_pointer, i32, i32, i32])
    function = cgutils.get_or_insert_function(builder.module, function_type, "llvm.prefetch.p0")
    # (address, write, locality 3 = keep, data cache)
    builder.call(function, [builder.bitcast(pointer, byte_pointer), i32(1), i32(3), i32(1)])


@intrinsic
def prefetch_row(typingctx, array, row):
    """Hint the CPU to fetch ``array[row, 0]`` into cache (no effect on results)."""
    if not isinstance(array, types.Array) or array.ndim != 2:
        return None
    sig = types.void(array, row)

    def codegen(context, builder, signature, args):
        zero = context.get_constant(types.intp, 0)
        _emit_prefetch(context, builder, signature.args[0], args[0], [args[1], zero])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def store_row(typingctx, array, row, v, t):
    """``array[row] = (v, t)`` as one 16-byte store (``array`` C-contiguous, (n, 2))."""
    if not (isinstance(array, types.Array) and array.ndim == 2 and array.layout == "C"):
        return None
    sig = types.void(array, types.intp, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        view = context.make_array(signature.args[0])(context, builder, args[0])
        pointer = cgutils.get_item_pointer(
            context, builder, signature.args[0], view,
            [args[1], context.get_constant(types.intp, 0)], wraparound=False,
            boundscheck=False)
        vector = ir.VectorType(ir.DoubleType(), 2)
        i32 = ir.IntType(32)
        value = builder.insert_element(ir.Constant(vector, ir.Undefined), args[2], i32(0))
        value = builder.insert_element(value, args[3], i32(1))
        builder.store(value, builder.bitcast(pointer, vector.as_pointer()), align=8)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def fused_multiply_add(typingctx, a, b, c):
    """``a * b + c`` rounded once (``llvm.fma``: the same bits on every machine)."""
    if not all(isinstance(x, types.Float) for x in (a, b, c)):
        return None
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        double = ir.DoubleType()
        function = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(double, [double] * 3), "llvm.fma.f64")
        return builder.call(function, args)

    return sig, codegen


@intrinsic
def power_sums_x4(typingctx, values, blocks, scale, out):
    """``out[o] += sum_k (values[k] scale)^(2 o + 2)`` for ``o < 8``, ``k < 4 blocks``.

    Four lanes (lane ``l`` takes ``k = 4 q + l``) in explicit 4-wide vectors,
    combined as ``(l0 + l1) + (l2 + l3)``: plain IEEE products and sums in a
    fixed order, so the result depends on the values only, not on the
    machine (numba does not vectorise a floating-point reduction itself).
    """
    if not (isinstance(values, types.Array) and values.ndim == 1 and values.layout == "C"
            and isinstance(out, types.Array) and out.ndim == 1 and out.layout == "C"):
        return None
    sig = types.void(values, types.intp, types.float64, out)

    def codegen(context, builder, signature, args):
        data = context.make_array(signature.args[0])(context, builder, args[0]).data
        target = context.make_array(signature.args[3])(context, builder, args[3]).data
        count, factor = args[1], args[2]
        double = ir.DoubleType()
        vector = ir.VectorType(double, 4)
        i32 = ir.IntType(32)
        splat = builder.shuffle_vector(
            builder.insert_element(ir.Constant(vector, ir.Undefined), factor, i32(0)),
            ir.Constant(vector, ir.Undefined), ir.Constant(ir.VectorType(i32, 4), [0] * 4))
        lanes = [cgutils.alloca_once_value(builder, ir.Constant(vector, [0.0] * 4))
                 for _ in range(8)]
        base = builder.bitcast(data, vector.as_pointer())
        with cgutils.for_range(builder, count) as loop:
            c = builder.fmul(builder.load(builder.gep(base, [loop.index]), align=8), splat)
            c2 = builder.fmul(c, c)
            c4 = builder.fmul(c2, c2)
            c6 = builder.fmul(c4, c2)
            c8 = builder.fmul(c4, c4)
            powers = (c2, c4, c6, c8, builder.fmul(c8, c2), builder.fmul(c8, c4),
                      builder.fmul(c8, c6), builder.fmul(c8, c8))
            for lane, power in zip(lanes, powers):
                builder.store(builder.fadd(builder.load(lane), power), lane)
        for order, lane in enumerate(lanes):
            v = builder.load(lane)
            e = [builder.extract_element(v, i32(k)) for k in range(4)]
            total = builder.fadd(builder.fadd(e[0], e[1]), builder.fadd(e[2], e[3]))
            pointer = builder.gep(target, [context.get_constant(types.intp, order)])
            builder.store(builder.fadd(builder.load(pointer), total), pointer)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def unlikely(typingctx, condition):
    """``condition``, marked as rarely true for LLVM (``llvm.expect``): the block it
    guards (a call, say) is laid out, and its register spills placed, off the hot path.
    No effect on results."""
    if not isinstance(condition, types.Boolean):
        return None
    sig = types.boolean(types.boolean)

    def codegen(context, builder, signature, args):
        bit = ir.IntType(1)
        function = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(bit, [bit, bit]), "llvm.expect.i1")
        return builder.call(function, [args[0], ir.Constant(bit, 0)])

    return sig, codegen


@intrinsic
def prefetch_item(typingctx, array, row, column):
    """Hint the CPU to fetch ``array[row, column]`` into cache (no effect on results): with
    :func:`prefetch_row`, the line of a row's last item, for rows that can straddle two
    cache lines (numpy aligns a large array to 16 bytes, not to its 32-byte rows)."""
    if not isinstance(array, types.Array) or array.ndim != 2:
        return None
    sig = types.void(array, row, column)

    def codegen(context, builder, signature, args):
        _emit_prefetch(context, builder, signature.args[0], args[0], [args[1], args[2]])
        return context.get_dummy_value()

    return sig, codegen
