// SPDX-License-Identifier: Apache-2.0
//
// vfloat_test_isa.cpp — tests simd/<isa>/vfloat*.h, compiled once per ISA: every op on this
// TU's vfloatx against vfloat_n<kLanes> on edge and random inputs, bit for bit (fmadd and
// rcp against their own contracts), plus the documented semantics spelled out.
#include <sstream>
#include <vector>

#include "isa_test.h"

namespace tessera::TESSERA_ISA_NS {
namespace {

constexpr float kNan = __builtin_nanf("");
constexpr float kInf = __builtin_inff();

uint32_t lane0Bits(vfloatx v) { return bitsOf(v[0]); }

}  // namespace

TESSERA_ISA_TEST(VFloat, Constants) {
    const vfloatx zeros(zero), ones(one), steps(step), twos(2.5f);
    const float x = -3.25f;
    const vfloatx loaded = vfloatx::broadcast(&x);
    for (int l = 0; l < kLanes; ++l) {
        EXPECT_EQ(bitsOf(zeros[l]), 0u) << "lane " << l;   // +0, not -0
        EXPECT_EQ(ones[l], 1.0f);
        EXPECT_EQ(steps[l], float(l));
        EXPECT_EQ(twos[l], 2.5f);
        EXPECT_EQ(loaded[l], -3.25f);
    }
}

TESSERA_ISA_TEST(VFloat, LoadsAndStores) {
    alignas(64) float src[kLanes + 1], dst[kLanes + 1];
    for (int l = 0; l <= kLanes; ++l) src[l] = float(l) * 1.5f - 2.0f;
    store(dst, vfloatx::load(src));
    for (int l = 0; l < kLanes; ++l) EXPECT_EQ(bitsOf(dst[l]), bitsOf(src[l]));
    storeu(dst + 1, vfloatx::loadu(src + 1));
    for (int l = 1; l <= kLanes; ++l) EXPECT_EQ(bitsOf(dst[l]), bitsOf(src[l]));

    // Masked store: set lanes written, the others left exactly as they were.
    expectSameAsScalar("store(mask, p, v)", [](auto t, size_t i) {
        std::array<float, kLanes + 2> buffer;
        buffer.fill(-7.0f);
        store(t.ma(i), buffer.data() + 1, t.fa(i));
        EXPECT_EQ(buffer.front(), -7.0f);   // no write before or after the vector
        EXPECT_EQ(buffer.back(), -7.0f);
        std::array<float, kLanes> lanes;
        for (int l = 0; l < kLanes; ++l) lanes[l] = buffer[l + 1];
        return lanes;
    });
}

TESSERA_ISA_TEST(VFloat, StoreInterleaved4) {
    const Inputs& in = inputs();
    for (size_t i = 0; i + kLanes < kInputs; i += kLanes) {
        std::array<float, 4 * kLanes + 2> buffer;
        buffer.fill(-7.0f);
        storeInterleaved4(buffer.data() + 1, vfloatx::load(&in.fa[i]), vfloatx::load(&in.fb[i]),
                          vfloatx::load(&in.fc[i]), vfloatx::loadu(&in.fa[i + 1]));
        ASSERT_EQ(buffer.front(), -7.0f);   // no write before or after the 4 * kLanes floats
        ASSERT_EQ(buffer.back(), -7.0f);
        for (int l = 0; l < kLanes; ++l) {
            const size_t k = i + size_t(l);
            ASSERT_EQ(bitsOf(buffer[1 + 4 * l]), bitsOf(in.fa[k])) << "lane " << l;
            ASSERT_EQ(bitsOf(buffer[2 + 4 * l]), bitsOf(in.fb[k])) << "lane " << l;
            ASSERT_EQ(bitsOf(buffer[3 + 4 * l]), bitsOf(in.fc[k])) << "lane " << l;
            ASSERT_EQ(bitsOf(buffer[4 + 4 * l]), bitsOf(in.fa[k + 1])) << "lane " << l;
        }
    }
}

TESSERA_ISA_TEST(VFloat, StoreInterleaved2) {
    const Inputs& in = inputs();
    for (size_t i = 0; i + kLanes < kInputs; i += kLanes) {
        std::array<float, 2 * kLanes + 2> buffer;
        buffer.fill(-7.0f);
        storeInterleaved2(buffer.data() + 1, vfloatx::load(&in.fa[i]), vfloatx::load(&in.fb[i]));
        ASSERT_EQ(buffer.front(), -7.0f);   // no write before or after the 2 * kLanes floats
        ASSERT_EQ(buffer.back(), -7.0f);
        for (int l = 0; l < kLanes; ++l) {
            const size_t k = i + size_t(l);
            ASSERT_EQ(bitsOf(buffer[1 + 2 * l]), bitsOf(in.fa[k])) << "lane " << l;
            ASSERT_EQ(bitsOf(buffer[2 + 2 * l]), bitsOf(in.fb[k])) << "lane " << l;
        }
    }
}

TESSERA_ISA_TEST(VFloat, StoreInterleaved3) {
    const Inputs& in = inputs();
    for (size_t i = 0; i + kLanes < kInputs; i += kLanes) {
        std::array<float, 3 * kLanes + 2> buffer;
        buffer.fill(-7.0f);
        storeInterleaved3(buffer.data() + 1, vfloatx::load(&in.fa[i]), vfloatx::load(&in.fb[i]),
                          vfloatx::load(&in.fc[i]));
        ASSERT_EQ(buffer.front(), -7.0f);   // no write before or after the 3 * kLanes floats
        ASSERT_EQ(buffer.back(), -7.0f);
        for (int l = 0; l < kLanes; ++l) {
            const size_t k = i + size_t(l);
            ASSERT_EQ(bitsOf(buffer[1 + 3 * l]), bitsOf(in.fa[k])) << "lane " << l;
            ASSERT_EQ(bitsOf(buffer[2 + 3 * l]), bitsOf(in.fb[k])) << "lane " << l;
            ASSERT_EQ(bitsOf(buffer[3 + 3 * l]), bitsOf(in.fc[k])) << "lane " << l;
        }
    }
}

TESSERA_ISA_TEST(VFloat, LoadDeinterleave3) {
    // Every float of 3 * kLanes distinct bit patterns (NaNs and denormals among them) lands in
    // its plane and lane, and nothing outside the triples is read into a lane.
    const Inputs& in = inputs();
    for (size_t i = 0; i + 3 * kLanes + 1 < kInputs; i += 3) {
        vfloatx a, b, c;
        loadDeinterleave3(&in.fa[i + 1], a, b, c);
        for (int l = 0; l < kLanes; ++l) {
            const size_t k = i + 1 + 3 * size_t(l);
            ASSERT_EQ(bitsOf(a[l]), bitsOf(in.fa[k])) << "lane " << l;
            ASSERT_EQ(bitsOf(b[l]), bitsOf(in.fa[k + 1])) << "lane " << l;
            ASSERT_EQ(bitsOf(c[l]), bitsOf(in.fa[k + 2])) << "lane " << l;
        }
    }
    // Integer triples through asInt: bit patterns, not values.
    std::array<int32_t, 3 * kLanes> ints;
    for (size_t k = 0; k < ints.size(); ++k) ints[k] = int32_t(0x7F800001u + uint32_t(k) * 0x01010101u);
    vfloatx a, b, c;
    loadDeinterleave3(reinterpret_cast<const float*>(ints.data()), a, b, c);
    const vintx ia = asInt(a), ib = asInt(b), ic = asInt(c);
    for (int l = 0; l < kLanes; ++l) {
        EXPECT_EQ(ia[l], ints[3 * size_t(l)]);
        EXPECT_EQ(ib[l], ints[3 * size_t(l) + 1]);
        EXPECT_EQ(ic[l], ints[3 * size_t(l) + 2]);
    }
}

TESSERA_ISA_TEST(VFloat, Gather) {
    expectSameAsScalar("gather", [](auto t, size_t i) {
        return gather(inputs().floatTable, t.gatherIdx(i));
    });
    const vfloatx g = gather(inputs().floatTable, vintx(step) * 3);
    for (int l = 0; l < kLanes; ++l) EXPECT_EQ(bitsOf(g[l]), bitsOf(inputs().floatTable[3 * l]));
}

// Rows of floats with distinct bit patterns (NaN payloads and -0 included: moved, not
// computed), read through indices in any order, repeats and row 0 included.
template <int kStride>
void expectRowsGathered() {
    std::vector<float> rows(kStride * 63 + 4);  // row 63 reads 4 floats: a stride-3 row one spare
    for (size_t i = 0; i < rows.size(); ++i) rows[i] = __builtin_bit_cast(float, uint32_t(0x7FC00000u + i * 977u));
    rows[kStride * 5 + 1] = -0.0f;
    alignas(64) int32_t at[kLanes];
    for (int trial = 0; trial < 4; ++trial) {
        for (int l = 0; l < kLanes; ++l) at[l] = (l * 37 + trial * 11) % 64;
        at[kLanes - 1] = trial == 0 ? 63 : at[0];  // the last row, whose fourth float is the spare
        at[0] = trial == 1 ? 0 : at[0];
        vfloatx a, b, c, d;
        gatherRows4<kStride>(rows.data(), vintx::load(at), a, b, c, d);
        for (int l = 0; l < kLanes; ++l) {
            const size_t r = size_t(kStride) * size_t(at[l]);
            EXPECT_EQ(bitsOf(a[l]), bitsOf(rows[r])) << "stride " << kStride << " lane " << l;
            EXPECT_EQ(bitsOf(b[l]), bitsOf(rows[r + 1])) << "stride " << kStride << " lane " << l;
            EXPECT_EQ(bitsOf(c[l]), bitsOf(rows[r + 2])) << "stride " << kStride << " lane " << l;
            EXPECT_EQ(bitsOf(d[l]), bitsOf(rows[r + 3])) << "stride " << kStride << " lane " << l;
        }
    }
}

TESSERA_ISA_TEST(VFloat, GatherRows4ReadsFourFloatsAtEachRow) {
    expectRowsGathered<1>();  // index triples: overlapping rows
    expectRowsGathered<3>();
    expectRowsGathered<4>();
}

// gatherRows8 as expectRowsGathered does gatherRows4: eight floats a row, the last row's
// reaching the array's end.
template <int kStride>
void expectRows8Gathered() {
    std::vector<float> rows(kStride * 63 + 8);
    for (size_t i = 0; i < rows.size(); ++i) rows[i] = __builtin_bit_cast(float, uint32_t(0x7FC00000u + i * 977u));
    rows[kStride * 5 + 6] = -0.0f;
    alignas(64) int32_t at[kLanes];
    for (int trial = 0; trial < 4; ++trial) {
        for (int l = 0; l < kLanes; ++l) at[l] = (l * 37 + trial * 11) % 64;
        at[kLanes - 1] = trial == 0 ? 63 : at[0];
        at[0] = trial == 1 ? 0 : at[0];
        at[kLanes / 2] = trial == 2 ? 5 : at[kLanes / 2];
        vfloatx r[8];
        gatherRows8<kStride>(rows.data(), vintx::load(at), r);
        for (int l = 0; l < kLanes; ++l)
            for (int c = 0; c < 8; ++c)
                EXPECT_EQ(bitsOf(r[c][l]), bitsOf(rows[size_t(kStride) * size_t(at[l]) + size_t(c)]))
                    << "stride " << kStride << " lane " << l << " column " << c;
    }
}

TESSERA_ISA_TEST(VFloat, GatherRows8ReadsEightFloatsAtEachRow) {
    expectRows8Gathered<1>();
    expectRows8Gathered<3>();  // texel pairs of a decoded R G B image
    expectRows8Gathered<8>();
}

TESSERA_ISA_TEST(VFloat, Arithmetic) {
    const Match m = Match::NanAsNan;
    expectSameAsScalar("a + b", [](auto t, size_t i) { return t.fa(i) + t.fb(i); }, m);
    expectSameAsScalar("a - b", [](auto t, size_t i) { return t.fa(i) - t.fb(i); }, m);
    expectSameAsScalar("a * b", [](auto t, size_t i) { return t.fa(i) * t.fb(i); }, m);
    expectSameAsScalar("a / b", [](auto t, size_t i) { return t.fa(i) / t.fb(i); }, m);
    expectSameAsScalar("a + 0.5f", [](auto t, size_t i) { return t.fa(i) + 0.5f; }, m);
    expectSameAsScalar("2 * a", [](auto t, size_t i) { return 2.0f * t.fa(i); }, m);
    expectSameAsScalar("sqrt", [](auto t, size_t i) { return sqrt(t.fa(i)); }, m);
    expectSameAsScalar("floor", [](auto t, size_t i) { return floor(t.fa(i)); }, m);
    expectSameAsScalar("round", [](auto t, size_t i) { return round(t.fa(i)); }, m);
    expectSameAsScalar("+= -= *=", [](auto t, size_t i) {
        auto x = t.fa(i);
        x += t.fb(i);
        x *= t.fc(i);
        x -= t.fa(i);
        return x;
    }, m);
    // Bit operations on the sign: exact, NaN payloads included.
    expectSameAsScalar("-a", [](auto t, size_t i) { return -t.fa(i); });
    expectSameAsScalar("abs", [](auto t, size_t i) { return abs(t.fa(i)); });
    expectSameAsScalar("min", [](auto t, size_t i) { return min(t.fa(i), t.fb(i)); });
    expectSameAsScalar("max", [](auto t, size_t i) { return max(t.fa(i), t.fb(i)); });
}

TESSERA_ISA_TEST(VFloat, Fmadd) {
    if constexpr (simd::kFusedMultiplyAdd) {
        // One rounding: lane for lane what the C library's fmaf gives.
        const Inputs& in = inputs();
        for (size_t i = 0; i < kInputs; i += kLanes) {
            const vfloatx r = fmadd(vfloatx::load(&in.fa[i]), vfloatx::load(&in.fb[i]),
                                    vfloatx::load(&in.fc[i]));
            for (int l = 0; l < kLanes; ++l) {
                const size_t k = i + size_t(l);
                const float want = __builtin_fmaf(in.fa[k], in.fb[k], in.fc[k]);
                if (isNan(bitsOf(want))) {
                    EXPECT_TRUE(isNan(bitsOf(r[l])));
                } else {
                    ASSERT_EQ(bitsOf(r[l]), bitsOf(want)) << "fmadd at input " << k;
                }
            }
        }
    } else {
        // Two roundings, as the scalar a * b + c.
        expectSameAsScalar("fmadd", [](auto t, size_t i) {
            return fmadd(t.fa(i), t.fb(i), t.fc(i));
        }, Match::NanAsNan);
    }
}

TESSERA_ISA_TEST(VFloat, RcpIsWithinItsContract) {
    const Inputs& in = inputs();
    for (size_t i = 0; i < kInputs; i += kLanes) {
        const vfloatx r = rcp(vfloatx::load(&in.fa[i]));
        for (int l = 0; l < kLanes; ++l) {
            const double x = in.fa[i + size_t(l)];
            if (!(__builtin_fabs(x) >= 0x1p-125 && __builtin_fabs(x) <= 0x1p125)) continue;
            const double exact = 1.0 / x;
            EXPECT_LE(__builtin_fabs((double(r[l]) - exact) / exact), 1.5 * 0x1p-12) << "rcp " << x;
        }
    }
    const vfloatx special = rcp(vfloatx(kInf));
    EXPECT_EQ(bitsOf(special[0]), 0u);
    EXPECT_EQ(rcp(vfloatx(-0.0f))[0], -kInf);
}

TESSERA_ISA_TEST(VFloat, Conversions) {
    expectSameAsScalar("toInt", [](auto t, size_t i) { return toInt(t.fa(i)); });
    expectSameAsScalar("toIntRound", [](auto t, size_t i) { return toIntRound(t.fa(i)); });
    expectSameAsScalar("asInt", [](auto t, size_t i) { return asInt(t.fa(i)); });
    expectSameAsScalar("toFloat", [](auto t, size_t i) { return toFloat(t.ia(i)); });
    expectSameAsScalar("asFloat", [](auto t, size_t i) { return asFloat(t.ia(i)); });
}

TESSERA_ISA_TEST(VFloat, ExponentBits) {
    expectSameAsScalar("exponentField", [](auto t, size_t i) { return exponentField(t.fa(i)); });
    expectSameAsScalar("significand", [](auto t, size_t i) { return significand(t.fa(i)); });
    expectSameAsScalar("exp2i", [](auto t, size_t i) { return exp2i(t.ia(i)); });
    expectSameAsScalar("exp2i(-256 .. 255)", [](auto t, size_t i) { return exp2i((t.ia(i) & 511) - 256); });
    // Spelled out: frexp-like for normals, the raw field for zeros and denormals.
    EXPECT_EQ(exponentField(vfloatx(1.0f))[0], 127);
    EXPECT_EQ(exponentField(vfloatx(-0.75f))[0], 126);
    EXPECT_EQ(exponentField(vfloatx(floatOf(1)))[0], 0);
    EXPECT_EQ(exponentField(vfloatx(kNan))[0], 255);
    EXPECT_EQ(significand(vfloatx(-0.75f))[0], 1.5f);
    EXPECT_EQ(significand(vfloatx(0.0f))[0], 1.0f);
    EXPECT_EQ(significand(vfloatx(3.0f * 0x1p-100f))[0], 1.5f);
    EXPECT_EQ(exp2i(vintx(0))[0], 1.0f);
    EXPECT_EQ(exp2i(vintx(-126))[0], 0x1p-126f);
    EXPECT_EQ(exp2i(vintx(127))[0], 0x1p127f);
    EXPECT_EQ(bitsOf(exp2i(vintx(-127))[0]), 0u);
    EXPECT_EQ(exp2i(vintx(128))[0], kInf);
    EXPECT_EQ(exp2i(vintx(INT32_MIN))[0], 0.0f);
    EXPECT_EQ(exp2i(vintx(INT32_MAX))[0], kInf);
}

TESSERA_ISA_TEST(VFloat, ComparisonAndSelect) {
    expectSameAsScalar("==", [](auto t, size_t i) { return t.fa(i) == t.fb(i); });
    expectSameAsScalar("!=", [](auto t, size_t i) { return t.fa(i) != t.fb(i); });
    expectSameAsScalar("<", [](auto t, size_t i) { return t.fa(i) < t.fb(i); });
    expectSameAsScalar("<=", [](auto t, size_t i) { return t.fa(i) <= t.fb(i); });
    expectSameAsScalar(">", [](auto t, size_t i) { return t.fa(i) > t.fb(i); });
    expectSameAsScalar(">=", [](auto t, size_t i) { return t.fa(i) >= t.fb(i); });
    expectSameAsScalar("movemask(a < b)", [](auto t, size_t i) {
        return movemask(t.fa(i) < t.fb(i));
    });
    expectSameAsScalar("select", [](auto t, size_t i) {
        return select(t.ma(i), t.fa(i), t.fb(i));
    });
}

// The contract each ISA must meet, spelled out (the scalar types are the oracle above).
TESSERA_ISA_TEST(VFloat, DocumentedSemantics) {
    const vfloatx nan(kNan), pzero(0.0f), nzero(-0.0f), one1(1.0f);
    // min/max: a < b ? a : b and a > b ? a : b, so the second operand on NaN and on ±0.
    EXPECT_EQ(min(nan, one1)[0], 1.0f);
    EXPECT_TRUE(isNan(lane0Bits(min(one1, nan))));
    EXPECT_EQ(max(nan, one1)[0], 1.0f);
    EXPECT_TRUE(isNan(lane0Bits(max(one1, nan))));
    EXPECT_EQ(lane0Bits(min(nzero, pzero)), bitsOf(0.0f));
    EXPECT_EQ(lane0Bits(min(pzero, nzero)), bitsOf(-0.0f));
    EXPECT_EQ(lane0Bits(max(nzero, pzero)), bitsOf(0.0f));
    EXPECT_EQ(lane0Bits(max(pzero, nzero)), bitsOf(-0.0f));
    // Ordered compares: false with a NaN, except !=.
    EXPECT_TRUE(none(nan == nan) && none(nan < one1) && none(nan >= one1));
    EXPECT_TRUE(all(nan != nan));
    EXPECT_TRUE(all(nzero == pzero));
    // round: ties to even, keeps the sign of zero; floor toward -inf.
    EXPECT_EQ(round(vfloatx(2.5f))[0], 2.0f);
    EXPECT_EQ(round(vfloatx(3.5f))[0], 4.0f);
    EXPECT_EQ(lane0Bits(round(vfloatx(-0.3f))), bitsOf(-0.0f));
    EXPECT_EQ(floor(vfloatx(-0.5f))[0], -1.0f);
    // toInt truncates; toIntRound rounds ties to even; NaN and out of range give INT32_MIN.
    EXPECT_EQ(toInt(vfloatx(-1.9f))[0], -1);
    EXPECT_EQ(toIntRound(vfloatx(-2.5f))[0], -2);
    EXPECT_EQ(toInt(vfloatx(kNan))[0], INT32_MIN);
    EXPECT_EQ(toInt(vfloatx(3e9f))[0], INT32_MIN);
    EXPECT_EQ(toIntRound(vfloatx(-3e9f))[0], INT32_MIN);
    EXPECT_EQ(toIntRound(vfloatx(kNan))[0], INT32_MIN);
    EXPECT_EQ(toIntRound(vfloatx(kInf))[0], INT32_MIN);
    EXPECT_EQ(toInt(vfloatx(-2147483648.0f))[0], INT32_MIN);
    EXPECT_EQ(toInt(vfloatx(2147483520.0f))[0], 2147483520);
    // toFloat rounds to nearest even; neg and abs touch only the sign bit.
    EXPECT_EQ(toFloat(vintx(16777217))[0], 16777216.0f);
    EXPECT_EQ(lane0Bits(-vfloatx(floatOf(0x7fc12345))), 0xffc12345u);
    EXPECT_EQ(lane0Bits(abs(vfloatx(floatOf(0xffc12345)))), 0x7fc12345u);
    // Denormals are kept (no FTZ/DAZ): the smallest one survives + 0.
    EXPECT_EQ(lane0Bits(vfloatx(floatOf(1)) + pzero), 1u);
    EXPECT_EQ(lane0Bits(sqrt(vfloatx(-1.0f))) & 0x7fc00000u, 0x7fc00000u);
}

TESSERA_ISA_TEST(VFloat, DebugPrinting) {
    std::ostringstream got, want;
    got << vfloatx(step);
    want << RefFloat(step);
    EXPECT_EQ(got.str(), want.str());
    EXPECT_EQ(got.str().substr(0, 7), "<0, 1, ");
}

}  // namespace tessera::TESSERA_ISA_NS
