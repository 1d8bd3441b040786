"""The exact Ornstein-Uhlenbeck transition, compiled and inlined into the kernels.

Over a time ``dt`` a velocity component of species ``a`` goes to

.. math:: v \\to v e^{-\\Gamma_a dt}
          + \\sqrt{(T_b / m_a)(1 - e^{-2 \\Gamma_a dt})}\\, W,

computed from ``em = expm1(-Gamma_a dt)`` (:func:`expm1_nonpositive`) as
``v + em v + sqrt(-em (2 + em) T_b / m_a) W``, so that a tiny
:math:`\\Gamma_a dt` keeps full precision; with :math:`\\Gamma = 0` (white
noise), :math:`v \\to v + \\sqrt{2 D_a dt}\\, W`. :func:`ou_step` does one
particle; :func:`ou_pair` does two in 2-wide vectors with the same
operations in the same order (the same bits). See :mod:`.intrinsics` for
numba's cache after a change here.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from .intrinsics import fused_multiply_add

__all__ = ["expm1_nonpositive", "ou_constants", "ou_factors_pair", "ou_pair", "ou_step"]


_LOG2_E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01  # fdlibm's split of ln 2: k * _LN2_HI is exact
_LN2_LO = 1.90821492927058770002e-10
_C2, _C3, _C4, _C5, _C6, _C7, _C8, _C9, _C10, _C11, _C12, _C13 = (
    1.0 / math.factorial(k) for k in range(2, 14))
#: 2^-k, k = 0..63 (the scale of the range reduction of expm1_nonpositive)
_POW2_NEG = np.array([2.0**-k for k in range(64)])


@njit(inline="always")
def expm1_nonpositive(x):
    """``e^x - 1`` for ``x <= 0``, to within 2.3e-16 relative of the exact value.

    Inlined (a libm call costs about a quarter of a collision): ``x = k ln 2 + r``,
    ``|r| <= ln 2 / 2``, ``e^x - 1 = 2^k expm1(r) + (2^k - 1)`` with the Taylor
    series of ``expm1(r)`` to ``r^13`` (truncation < 1.3e-17 relative). Below
    -40 the result is -1 to double precision.
    """
    x = max(x, -40.0)
    k = np.floor(fused_multiply_add(x, _LOG2_E, 0.5))
    r = fused_multiply_add(k, -_LN2_LO, fused_multiply_add(k, -_LN2_HI, x))
    r2 = r * r
    r4 = r2 * r2
    # expm1(r) = r + r^2 (C2 + C3 r + ... + C13 r^11), Estrin's scheme
    q0 = fused_multiply_add(fused_multiply_add(_C5, r, _C4), r2, fused_multiply_add(_C3, r, _C2))
    q1 = fused_multiply_add(fused_multiply_add(_C9, r, _C8), r2, fused_multiply_add(_C7, r, _C6))
    q2 = fused_multiply_add(fused_multiply_add(_C13, r, _C12), r2, fused_multiply_add(_C11, r, _C10))
    p = fused_multiply_add(r2, fused_multiply_add(fused_multiply_add(q2, r4, q1), r4, q0), r)
    scale = _POW2_NEG[int(-k)]
    return fused_multiply_add(scale, p, scale - 1.0)


#: the constants of ou_pair, each once (the 0.5 of its rounding is _C2 = 1/2!)
_OU_CONSTANTS = (-40.0, _LOG2_E, -_LN2_LO, -_LN2_HI, _C2, _C3, _C4, _C5, _C6, _C7, _C8,
                 _C9, _C10, _C11, _C12, _C13, 1.0, 2.0)
assert len(set(_OU_CONSTANTS)) == len(_OU_CONSTANTS) and 0.5 in _OU_CONSTANTS


@intrinsic
def ou_constants(typingctx):
    """The constants of :func:`ou_pair` as values LLVM cannot fold (an empty
    inline asm), so that the loop keeps them in registers instead of
    reloading each from the constant pool (two instructions with numba's
    large code model)."""
    sig = types.UniTuple(types.float64, len(_OU_CONSTANTS))()

    def codegen(context, builder, signature, args):
        double = ir.DoubleType()
        barrier = ir.FunctionType(double, [double])
        values = [builder.asm(barrier, "", "=x,0", [ir.Constant(double, c)], False)
                  for c in _OU_CONSTANTS]
        return context.make_tuple(builder, signature.return_type, values)

    return sig, codegen


@intrinsic
def ou_pair(typingctx, state, i, j, t, friction_i, friction_j, var_i, var_j, z_i, z_j,
             constants):
    """The exact OU transitions (with friction) of particles i and j up to time t,
    as 2-wide vector operations; returns ``(v_i', v_j', kick_i, kick_j)``.

    Reads the rows ``state[i] = (v_i, t_i)`` and ``state[j]`` with one 16-byte
    load each (``state`` C-contiguous, shape (n, 2), ``0 <= i, j < n``). Lane
    by lane the same IEEE operations, in the same order, as
    :func:`expm1_nonpositive` and :func:`ou_step` (so the same bits, tested);
    the scale ``2^k`` is built from its exponent bits instead of read from a
    table. Two particles in one vector halve the instructions of the dearest
    part of a collision (the two expm1 and sqrt were about 30 of 75 cycles).
    ``constants`` is :func:`ou_constants`.
    """
    if not (isinstance(state, types.Array) and state.ndim == 2 and state.layout == "C"
            and state.dtype == types.float64):
        return None
    f64 = types.float64
    sig = types.UniTuple(f64, 4)(state, types.intp, types.intp, *([f64] * 7), constants)

    def codegen(context, builder, signature, args):
        vector = ir.VectorType(ir.DoubleType(), 2)
        i32 = ir.IntType(32)
        pack, splat, fma, intrinsic_call = _vector_helpers(context, builder, args[10])

        def row(index):
            view = context.make_array(signature.args[0])(context, builder, args[0])
            pointer = cgutils.get_item_pointer(
                context, builder, signature.args[0], view,
                [index, context.get_constant(types.intp, 0)], wraparound=False,
                boundscheck=False)
            return builder.load(builder.bitcast(pointer, vector.as_pointer()), align=8)

        row_i, row_j = row(args[1]), row(args[2])
        two = ir.VectorType(i32, 2)
        v = builder.shuffle_vector(row_i, row_j, ir.Constant(two, [0, 2]))
        last = builder.shuffle_vector(row_i, row_j, ir.Constant(two, [1, 3]))
        dt = builder.fsub(pack(args[3], args[3]), last)
        friction, var, z = (pack(args[k], args[k + 1]) for k in range(4, 10, 2))
        em, root = _em_and_root(builder, intrinsic_call, splat, fma, friction, dt, var)
        kick = builder.fmul(root, z)
        v_new = builder.fadd(fma(em, v, v), kick)
        out = [builder.extract_element(vec, i32(lane)) for vec in (v_new, kick)
               for lane in (0, 1)]
        return context.make_tuple(builder, signature.return_type, [out[0], out[1], out[2],
                                                                   out[3]])

    return sig, codegen


def _em_and_root(builder, intrinsic_call, splat, fma, friction, dt, var):
    """LLVM code of ``em = expm1(-friction dt)`` (as :func:`expm1_nonpositive`) and
    ``sqrt(-em (2 + em) var)`` in 2-wide vectors, for :func:`ou_pair` and
    :func:`ou_factors_pair` (the same instructions in both)."""
    vector = ir.VectorType(ir.DoubleType(), 2)
    ivector = ir.VectorType(ir.IntType(64), 2)
    x = builder.fmul(builder.fneg(friction), dt)
    # max(x, -40.0) as numba's max: x if x >= -40 (never NaN here)
    x = builder.select(builder.fcmp_ordered(">=", x, splat(-40.0)), x, splat(-40.0))
    k = intrinsic_call("llvm.floor.v2f64", 1, fma(x, splat(_LOG2_E), splat(0.5)))
    r = fma(k, splat(-_LN2_LO), fma(k, splat(-_LN2_HI), x))
    r2 = builder.fmul(r, r)
    r4 = builder.fmul(r2, r2)
    q0 = fma(fma(splat(_C5), r, splat(_C4)), r2, fma(splat(_C3), r, splat(_C2)))
    q1 = fma(fma(splat(_C9), r, splat(_C8)), r2, fma(splat(_C7), r, splat(_C6)))
    q2 = fma(fma(splat(_C13), r, splat(_C12)), r2, fma(splat(_C11), r, splat(_C10)))
    p = fma(r2, fma(fma(q2, r4, q1), r4, q0), r)
    # 2^k for the integer k in [-58, 0]: exponent field 1023 + k
    exponent = builder.add(builder.fptosi(k, ivector), ir.Constant(ivector, [1023, 1023]))
    scale = builder.bitcast(builder.shl(exponent, ir.Constant(ivector, [52, 52])), vector)
    em = fma(scale, p, builder.fsub(scale, splat(1.0)))
    variance = builder.fmul(builder.fmul(builder.fneg(em), builder.fadd(splat(2.0), em)), var)
    return em, intrinsic_call("llvm.sqrt.v2f64", 1, variance)


def _vector_helpers(context, builder, constants):
    """``(pack, splat, fma, intrinsic_call)`` for 2-wide double vectors; ``splat`` reads
    the constants tuple of :func:`ou_constants`."""
    double = ir.DoubleType()
    vector = ir.VectorType(double, 2)
    i32 = ir.IntType(32)
    module = builder.module

    def intrinsic_call(name, arity, *operands):
        function = cgutils.get_or_insert_function(
            module, ir.FunctionType(vector, [vector] * arity), name)
        return builder.call(function, operands)

    def pack(a, b):
        low = builder.insert_element(ir.Constant(vector, ir.Undefined), a, i32(0))
        return builder.insert_element(low, b, i32(1))

    index = {c: k for k, c in enumerate(_OU_CONSTANTS)}
    undefined = ir.Constant(vector, ir.Undefined)
    zeros = ir.Constant(ir.VectorType(i32, 2), [0, 0])

    def splat(c):
        scalar = builder.extract_value(constants, index[c])
        return builder.shuffle_vector(builder.insert_element(undefined, scalar, i32(0)),
                                      undefined, zeros)

    def fma(a, b, c):
        return intrinsic_call("llvm.fma.v2f64", 3, a, b, c)

    return pack, splat, fma, intrinsic_call


@intrinsic
def ou_factors_pair(typingctx, dt_i, dt_j, friction_i, friction_j, var_i, var_j, constants):
    """``(em_i, em_j, sd_i, sd_j)`` of two exact OU transitions with friction over
    ``dt_i`` and ``dt_j``: ``em = expm1(-friction dt)``, ``sd = sqrt(-em (2 + em) var)``,
    in one 2-wide vector computation, lane by lane the same IEEE operations as
    :func:`expm1_nonpositive` and :func:`ou_step` (the same bits, tested). For the
    d-vector kernels, which apply one pair of factors to every component.
    ``constants`` is :func:`ou_constants`.
    """
    f64 = types.float64
    sig = types.UniTuple(f64, 4)(*([f64] * 6), constants)

    def codegen(context, builder, signature, args):
        i32 = ir.IntType(32)
        pack, splat, fma, intrinsic_call = _vector_helpers(context, builder, args[6])
        dt, friction, var = (pack(args[k], args[k + 1]) for k in range(0, 6, 2))
        em, root = _em_and_root(builder, intrinsic_call, splat, fma, friction, dt, var)
        out = [builder.extract_element(vec, i32(lane)) for vec in (em, root)
               for lane in (0, 1)]
        return context.make_tuple(builder, signature.return_type, out)

    return sig, codegen


@njit(inline="always")
def ou_step(v, dt, friction, stat_var, noise, has_friction, z):
    """Exact OU transition over ``dt``; returns (new v, noise increment)."""
    if has_friction:
        em = expm1_nonpositive(-friction * dt)  # e^{-G dt} - 1, exact for tiny G dt
        kick = math.sqrt(-em * (2.0 + em) * stat_var) * z
        return fused_multiply_add(em, v, v) + kick, kick
    kick = math.sqrt(2.0 * noise * dt) * z
    return v + kick, kick
