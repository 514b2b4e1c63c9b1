// SPDX-License-Identifier: Apache-2.0
//
// simd/math.h — elementary functions written once against the vector types, for any of
// vfloatx and vfloat_n<N> (a template, found by ADL). They use only exactly rounded
// operations (+, -, *, /, compares, selects, bit moves; no fmadd, no rcp), so every ISA
// gives the same lanes bit for bit, and the same as the scalar vfloat_n reference.
// Include after simd/simd.h, in *_isa.cpp units and their tests.
#pragma once

#include "simd/simd.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

/// x^e for x >= 0 and e >= 0, both finite: the specular power of Blinn-Phong (x = cos of the
/// half angle in [0, 1], e = the exponent in [1, 1e4]). pow(x, 0) = 1 (also 0^0, as powf),
/// pow(0, e > 0) = 0, pow(1, e) = 1 exactly; results below 2^-149 flush to 0, denormal results
/// are rounded once; never NaN or inf for x in [0, 1]. Max relative error against the exact
/// power (tests/simd/math_test_isa.cpp) is below 2e-7 * (1 + |e log2 x|) for normal results,
/// so about 3e-6 while the result is above 2^-20 (it is exp2 of a float y = e log2 x).
///
/// Method: x = m 2^k with m in [sqrt(1/2), sqrt(2)); log2 m = 2 atanh(s) / ln 2 with
/// s = (m - 1) / (m + 1), atanh's series to s^9 (|s| <= 0.172: truncation below 2e-9,
/// relative, also next to x = 1); y = e (k + log2 m); then 2^y = 2^n 2^r with n = round(y),
/// r = y - n in [-1/2, 1/2] (exact), 2^r by its Taylor series to r^7 (truncation 5e-9), and
/// 2^n applied in two halves so that a denormal result is rounded once. Both series in
/// Estrin's order, not Horner's: pow is one long chain of dependent operations, the longest
/// of the shading kernel, and Estrin's halves its polynomials' part of it (the same error).
template <class F>
    requires(F::kLanes > 0)
TESSERA_FORCEINLINE F pow(F x, F e) {
    using I = decltype(asInt(x));
    // log2 x. Denormal x: scaled by 2^24 first, so its exponent field is that of a normal.
    const auto denormal = x < F(0x1p-126f);
    const F xs = select(denormal, x * F(0x1p24f), x);
    I k = exponentField(xs) - select(denormal, I(127 + 24), I(127));
    F m = significand(xs);                       // [1, 2)
    const auto high = m > F(1.41421356f);
    m = select(high, m * F(0.5f), m);            // [sqrt(1/2), sqrt(2)), exact
    k = k + select(high, I(1), I(0));
    const F f = m - F(1.0f);                     // exact (Sterbenz)
    const F s = f / (f + F(2.0f));
    const F z = s * s;
    const F series = (F(1.0f / 3.0f) + F(1.0f / 5.0f) * z) + (z * z) * (F(1.0f / 7.0f) + F(1.0f / 9.0f) * z);
    const F t = s * F(2.8853900817779268f);      // 2 / ln 2
    const F log2x = toFloat(k) + (t + t * (z * series));

    // 2^y, y clamped to where the result is 0 (2^-160) or inf (2^130) anyway.
    F y = e * log2x;
    y = max(y, F(-160.0f));                      // also NaN (0 * inf) -> -160, see the selects below
    y = min(y, F(130.0f));
    const F n = round(y);
    const F r = y - n;                           // exact, in [-1/2, 1/2]
    // Taylor coefficients ln2^i / i!, in Estrin's order.
    const F r2 = r * r;
    const F p01 = F(1.0f) + F(6.9314718055994531e-1f) * r;
    const F p23 = F(2.4022650695910071e-1f) + F(5.5504108664821580e-2f) * r;
    const F p45 = F(9.6181291076284772e-3f) + F(1.3333558146428443e-3f) * r;
    const F p67 = F(1.5403530393381610e-4f) + F(1.5252733804059841e-5f) * r;
    const F p = (p01 + r2 * p23) + (r2 * r2) * (p45 + r2 * p67);
    const I ni = toInt(n);
    const I n1 = ni >> 1;                        // both halves in [-80, 65]: exact powers of two
    F result = (p * exp2i(n1)) * exp2i(ni - n1);  // the first product exact, the second rounds once

    result = select(x == F(0.0f), F(0.0f), result);
    return select(e == F(0.0f), F(1.0f), result);
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
