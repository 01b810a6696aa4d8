"""Our own sine, cosine and arctangent, in plain float arithmetic (no libm call).

For the one-period reply's kernels (:mod:`._period_kernel`, :mod:`._period_rotation`,
:mod:`._period_batch`), which numba compiles and CPython runs with the same bits (plain
arithmetic and ``math.sqrt`` are correctly rounded in both). A call of libm's sin, cos, asin
or atan2 costs about what these do for one point, but it is a call: a loop that makes one
does not vectorise, and the batched rotation solve of the fused step
(:func:`ddr_escape.envs._period_batch.rotation_pass`) is such a loop.

* :func:`sincos_poly` (and :func:`sincos`): sin x and cos x together, one reduction by π/2
  (Cody and Waite's), within an ulp of libm's;
* :func:`atan_pos`, :func:`atan2_pos`, :func:`acos_poly`: fdlibm's arctangent
  (Sun's ``s_atan.c``, under an ulp), the first quadrant's atan2 from it, and acos r on
  [0, 1]; without a branch, so that a loop over many points vectorises.
"""

from __future__ import annotations

import math

__all__ = ["SINCOS_LIMIT", "acos_poly", "atan2_pos", "atan_pos", "sincos", "sincos_poly"]

SINCOS_LIMIT = 1.0e5
"""|x| (rad) up to which :func:`sincos` reduces x by π/2 in plain arithmetic (the quotient
below 2^16, so that its products with the three parts of π/2 are exact); beyond it, libm."""
# Cody and Waite's reduction by π/2 with π/2 in three parts (its digits split here: the first
# two of 33 bits, so that their products with the quotient n, |n| < 2^16, are exact), then
# the Taylor polynomials of sin and cos on [-π/4, π/4] (the terms left out below 1e-19)
_INV_PIO2 = 0.6366197723675814  # 2/π
_PIO2_1 = 1.5707963267341256  # π/2 to 33 bits
_PIO2_2 = 6.077100506303966e-11  # the next 33 bits
_PIO2_3 = 2.0222662487959506e-21  # the rest, to double precision
_TO_INT = 6755399441055744.0  # 1.5 * 2**52: (x + _TO_INT) - _TO_INT rounds x to an integer
_SIN_R = tuple((-1.0) ** k / math.factorial(2 * k + 1) for k in range(1, 9))  # r^3 .. r^17
_COS_R = tuple((-1.0) ** k / math.factorial(2 * k) for k in range(2, 10))  # r^4 .. r^18
# fdlibm's atan (s_atan.c): atan of the breakpoints 0.5, 1, 1.5 and inf in two parts, and
# the odd polynomial's coefficients
_ATAN_HI = (4.63647609000806093515e-01, 7.85398163397448278999e-01,
            9.82793723247329054082e-01, 1.57079632679489655800e+00)
_ATAN_LO = (2.26987774529616870924e-17, 3.06161699786838301793e-17,
            1.39033110312309984516e-17, 6.12323399573676603587e-17)
_AT = (3.33333333333329318027e-01, -1.99999999998764832476e-01, 1.42857142725034663711e-01,
       -1.11111104054623557880e-01, 9.09088713343650656196e-02, -7.69187620504482999495e-02,
       6.66107313738753120669e-02, -5.83357013379057348645e-02, 4.97687799461593236017e-02,
       -3.65315727442169155270e-02, 1.62858201153657823623e-02)


def atan_pos(t: float) -> float:
    """atan t (rad) for t >= 0 or inf, by fdlibm's method (``s_atan.c``), without a branch
    (selects): under an ulp of it.

    t is reduced by the breakpoints 7/16, 11/16, 19/16 and 39/16 to |t'| <= 7/16 (atan t =
    atan c + atan t' with c 0, 1/2, 1, 3/2 or ∞: t' = t, (2t - 1)/(2 + t), (t - 1)/(t + 1),
    (t - 1.5)/(1 + 1.5t) or -1/t, fdlibm's operations), then atan t' = t' - t' z P(z),
    z = t'², P to degree 22 in t' (its even and odd powers of z in two Horner chains), and
    atan c added in two parts."""
    k3 = t >= 2.4375
    k2 = (t >= 1.1875) & (t < 2.4375)
    k1 = (t >= 0.6875) & (t < 1.1875)
    k0 = (t >= 0.4375) & (t < 0.6875)
    num = -1.0 if k3 else (t - 1.5 if k2 else (t - 1.0 if k1 else (
        2.0 * t - 1.0 if k0 else t)))
    den = t if k3 else (1.0 + 1.5 * t if k2 else (t + 1.0 if k1 else (
        2.0 + t if k0 else 1.0)))
    u = num / den  # (t / 1.0 is t)
    z = u * u
    w = z * z
    a = _AT
    s1 = z * (a[0] + w * (a[2] + w * (a[4] + w * (a[6] + w * (a[8] + w * a[10])))))
    s2 = w * (a[1] + w * (a[3] + w * (a[5] + w * (a[7] + w * a[9]))))
    p = u * (s1 + s2)
    h = _ATAN_HI
    lo = _ATAN_LO
    hi = h[3] if k3 else (h[2] if k2 else (h[1] if k1 else h[0]))
    low = lo[3] if k3 else (lo[2] if k2 else (lo[1] if k1 else lo[0]))
    return hi - ((p - low) - u) if (k0 | k1 | k2 | k3) else u - p


def atan2_pos(y: float, x: float) -> float:
    """atan2(y, x) (rad, in [0, π/2]) for y >= 0, x >= 0 finite, not both 0: atan of y/x
    (:func:`atan_pos`; inf where x is 0), as fdlibm's atan2 in this quadrant."""
    return atan_pos(y / x if x > 0.0 else math.inf)


def acos_poly(r: float) -> float:
    """acos r (rad) for r in [0, 1]: atan2(√((1 − r)(1 + r)), r)."""
    return atan2_pos(math.sqrt((1.0 - r) * (1.0 + r)), r)


def sincos_poly(x: float):
    """(sin x, cos x) of x (rad), |x| <= ``SINCOS_LIMIT``, without a branch (selects).

    x = n π/2 + r with n the nearest integer to 2x/π and r in [-π/4, π/4] to about 2^-100
    relative: x - n P1 is exact (n P1 is, and the two are within a factor 2: Sterbenz's
    lemma), n P2 is exact, and the rounding of their difference is kept as a tail t with the
    third part n P3 (Dekker's two-sum). Then sin r and cos r by their Taylor polynomials in
    z = r² (Horner), the tail by its first-order term, the leading 1 of cos r added last with
    the rounding of 1 - z/2 kept; and the quadrant of n picks ±sin, ±cos. Within an ulp of
    libm's (random x up to the limit, and next to the multiples of π/2:
    tests/envs/test_period_reply.py). Plain float arithmetic, so CPython and the compiled
    code give the same bits."""
    n = (x * _INV_PIO2 + _TO_INT) - _TO_INT  # the nearest integer to 2x/π
    a = x - n * _PIO2_1  # exact
    b = n * _PIO2_2  # exact
    hi = a - b
    tail = ((a - hi) - b) - n * _PIO2_3  # a - b's rounding, and the third part
    r = hi + tail
    t = (hi - r) + tail  # r + t = the reduced argument
    z = r * r
    ks = _SIN_R
    ps = ks[0] + z * (ks[1] + z * (ks[2] + z * (ks[3] + z * (ks[4] + z * (ks[5] + z * (
        ks[6] + z * ks[7]))))))
    s = r + (r * z * ps + t * (1.0 - 0.5 * z))  # sin(r + t) = sin r + t cos r
    kc = _COS_R
    pc = kc[0] + z * (kc[1] + z * (kc[2] + z * (kc[3] + z * (kc[4] + z * (kc[5] + z * (
        kc[6] + z * kc[7]))))))
    half = 0.5 * z
    w = 1.0 - half
    c = w + (((1.0 - w) - half) + (z * z * pc - r * t))  # cos(r + t) = cos r - t sin r
    q = n - 4.0 * ((n * 0.25 + _TO_INT) - _TO_INT)  # n mod 4, in -2 .. 2 (-1 is 3)
    odd = (q == 1.0) | (q == -1.0)
    sv = c if odd else s
    cv = s if odd else c
    return (-sv if (q > 1.5) | (q < -0.5) else sv), (-cv if (q > 0.5) | (q < -1.5) else cv)


def sincos(x: float):
    """(sin x, cos x) of x (rad): :func:`sincos_poly` where it holds, else libm's."""
    if abs(x) <= SINCOS_LIMIT:
        return sincos_poly(x)
    return math.sin(x), math.cos(x)
