// SPDX-License-Identifier: Apache-2.0
//
// setup_test.cpp — the stages 2-3 classifier (core/setup_isa.cpp) of every ISA the CPU
// supports against the scalar front end it stands in for: every verdict but Scalar is the
// scalar rules' own (repeated vertices, trivial reject, refusal, facing and culling,
// setupSnappedTriangle, mayCoverACentre), and every small triangle is decided.
#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/clip.h"
#include "core/kernels.h"
#include "core/snap.h"
#include "core/triangle_setup.h"
#include "simd/cpu_features.h"

namespace tessera {
namespace {

constexpr int kWidth = 97, kHeight = 61;  // not multiples of a tile: clipped boxes too

// What the scalar front end does with a triangle.
enum class SetupVerdict { Setup, Scalar, Drop, Refused, CulledBack, DropNoCentre };

// The scalar front end's rules (front_end.cpp assemble) for an unclipped-or-not triangle
// of vertices v[0..2], written out again here from the scalar primitives: Scalar where
// they need what the kernel does not have (the clip-space vertices of an unsnappable
// vertex, or the clipper).
SetupVerdict scalarVerdict(const uint32_t* v, const std::vector<SubpixelXY>& snapped,
                           const std::vector<uint32_t>& outcode, bool mirrored, bool cullBack) {
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) return SetupVerdict::Drop;
    const uint32_t o[3] = {outcode[v[0]], outcode[v[1]], outcode[v[2]]};
    if (o[0] & o[1] & o[2] & kRejectMask) return SetupVerdict::Drop;
    for (int k = 0; k < 3; ++k) {
        const uint32_t both = o[k] & o[(k + 1) % 3];
        if ((both & kOutBeyondLimit) && !(both & (kOutRight | kOutLeft | kOutTop | kOutBottom)))
            return SetupVerdict::Refused;
    }
    if ((o[0] | o[1] | o[2]) & kOutUnsnappable) return SetupVerdict::Scalar;
    const SubpixelXY s[3] = {snapped[v[0]], snapped[v[1]], snapped[v[2]]};
    const int64_t area2 = snappedArea2(s[0], s[1], s[2]);
    if (area2 == 0) return SetupVerdict::Drop;
    if (cullBack && (area2 < 0) == mirrored) return SetupVerdict::CulledBack;
    if ((o[0] | o[1] | o[2]) & kClipMask) return SetupVerdict::Scalar;
    SetupTriangle t;
    if (!setupSnappedTriangle(s, DepthPlane{}, kWidth, kHeight, 0, 0, t)) return SetupVerdict::Drop;
    return mayCoverACentre(t) ? SetupVerdict::Setup : SetupVerdict::DropNoCentre;
}

// Tiny triangles around the viewport (the dense-mesh case, edges through centres and on
// the viewport border), medium ones, and some with coordinates at the snap limit.
std::vector<SubpixelXY> randomVertices(uint32_t seed, size_t triangles) {
    std::mt19937 rng(seed);
    std::vector<SubpixelXY> v;
    for (size_t i = 0; i < triangles; ++i) {
        const int kind = int(rng() % 8);
        const int32_t span = kind < 5 ? 2 << (rng() % 10) : kind < 7 ? 5000 + int32_t(rng() % 40000) : 1 << 30;
        const int32_t cx = int32_t(rng() % uint32_t((kWidth + 4) * kSubpixelScale)) - 2 * kSubpixelScale;
        const int32_t cy = int32_t(rng() % uint32_t((kHeight + 4) * kSubpixelScale)) - 2 * kSubpixelScale;
        for (int k = 0; k < 3; ++k) {
            auto coord = [&](int32_t c) {
                int64_t x = c + int64_t(rng() % uint32_t(span)) - span / 2;
                if (rng() % 4 == 0) x = (x & ~int64_t(255)) + 128;  // exactly on a centre
                return int32_t(std::max<int64_t>(-(1 << 30), std::min<int64_t>(1 << 30, x)));
            };
            v.push_back({coord(cx), coord(cy)});
        }
        if (kind == 0) v[v.size() - 1] = v[v.size() - 2];  // zero area
    }
    return v;
}

// Mostly no bits (the common case), else any mix of the frustum sides, the clip planes,
// the unsnappable and the beyond-the-limit bits.
std::vector<uint32_t> randomOutcodes(uint32_t seed, size_t n) {
    std::mt19937 rng(seed);
    std::vector<uint32_t> o(n);
    for (uint32_t& c : o) c = rng() % 3 == 0 ? rng() % 512 : 0;
    return o;
}

TEST(SetupClassify, EveryIsaDecidesExactlyAsTheScalarFrontEnd) {
    constexpr size_t kTriangles = 200000;
    const std::vector<SubpixelXY> snapped = randomVertices(20240917, kTriangles);
    const std::vector<uint32_t> outcode = randomOutcodes(7, snapped.size());
    // Triangle i uses its own three vertices, except that some share or repeat vertices.
    std::mt19937 rng(99);
    std::vector<uint32_t> indices(kTriangles * 3);
    for (size_t i = 0; i < indices.size(); ++i)
        indices[i] = rng() % 50 == 0 ? uint32_t(rng() % snapped.size()) : uint32_t(i);

    for (const bool mirrored : {false, true})
        for (const bool cullBack : {true, false}) {
            std::vector<SetupVerdict> expected(kTriangles);
            for (size_t i = 0; i < kTriangles; ++i)
                expected[i] = scalarVerdict(&indices[i * 3], snapped, outcode, mirrored, cullBack);
            for (Isa isa : supportedIsas()) {
                const KernelTable& kernels = selectKernels(isa);
                // What the kernel reported: per triangle Setup, Scalar or dropped (Drop here),
                // and the counted drops. Odd batches at odd offsets: partial vectors too.
                std::vector<SetupVerdict> got(kTriangles, SetupVerdict::Drop);
                SetupClassifyResult total;
                for (uint32_t first = 0; first < kTriangles;) {
                    SetupClassifyJob job;
                    job.indices = indices.data();
                    job.first = first;
                    job.count = std::min<uint32_t>(uint32_t(kTriangles) - first, 1 + uint32_t(rng() % 300));
                    job.outcode = outcode.data();
                    job.snapped = snapped.data();
                    job.width = kWidth;
                    job.height = kHeight;
                    job.mirrored = mirrored;
                    job.cullBackFaces = cullBack;
                    std::vector<uint32_t> survivor(job.count + 16, 0xDEADBEEF);
                    job.survivor = survivor.data();
                    SetupClassifyResult result;
                    result.survivors = 12345;  // the kernel must reset it
                    job.result = &result;
                    kernels.classifySetup(job);
                    ASSERT_LE(result.survivors, job.count) << isaName(isa);
                    uint32_t last = 0;
                    for (uint32_t i = 0; i < result.survivors; ++i) {
                        const uint32_t t = survivor[i] & ~kSurvivorScalar;
                        ASSERT_TRUE(t >= first && t < first + job.count) << isaName(isa) << " entry " << survivor[i];
                        ASSERT_TRUE(i == 0 || t > last) << isaName(isa) << ": survivors out of order";
                        last = t;
                        got[t] = survivor[i] & kSurvivorScalar ? SetupVerdict::Scalar : SetupVerdict::Setup;
                    }
                    total.refused += result.refused;
                    total.culledBack += result.culledBack;
                    total.noCentre += result.noCentre;
                    first += job.count;
                }
                // Scalar is always safe (the scalar front end decides); anything else must
                // be the scalar rules' own decision, and the counted drops theirs too.
                size_t decided = 0, smallInRange = 0, smallDecided = 0;
                SetupClassifyResult want;
                size_t seen[6] = {};
                for (size_t i = 0; i < kTriangles; ++i) {
                    if (got[i] == SetupVerdict::Scalar) continue;
                    const SetupVerdict e = expected[i];
                    ++seen[int(e)];
                    ++decided;
                    const bool dropped = e != SetupVerdict::Setup && e != SetupVerdict::Scalar;
                    ASSERT_EQ(got[i], dropped ? SetupVerdict::Drop : e)
                        << isaName(isa) << " triangle " << i << " mirrored " << mirrored << " cull " << cullBack;
                    want.refused += e == SetupVerdict::Refused;
                    want.culledBack += e == SetupVerdict::CulledBack;
                    want.noCentre += e == SetupVerdict::DropNoCentre;
                }
                EXPECT_EQ(total.refused, want.refused) << isaName(isa);
                EXPECT_EQ(total.culledBack, want.culledBack) << isaName(isa);
                EXPECT_EQ(total.noCentre, want.noCentre) << isaName(isa);
                for (size_t i = 0; i < kTriangles; ++i) {
                    const uint32_t* v = &indices[i * 3];
                    const SubpixelXY s[3] = {snapped[v[0]], snapped[v[1]], snapped[v[2]]};
                    const int64_t spanX = std::max({s[0].x, s[1].x, s[2].x}) - int64_t(std::min({s[0].x, s[1].x, s[2].x}));
                    const int64_t spanY = std::max({s[0].y, s[1].y, s[2].y}) - int64_t(std::min({s[0].y, s[1].y, s[2].y}));
                    if (spanX < 1024 && spanY < 1024 && expected[i] != SetupVerdict::Scalar) {
                        ++smallInRange;
                        smallDecided += got[i] != SetupVerdict::Scalar;
                    }
                }
                EXPECT_EQ(smallDecided, smallInRange) << isaName(isa) << ": small triangles left undecided";
                EXPECT_GT(decided, kTriangles / 4) << isaName(isa);
                // The random input reaches every decision (culling where the material is
                // single-sided), so none of the rules goes untested.
                for (const SetupVerdict v : {SetupVerdict::Setup, SetupVerdict::Drop, SetupVerdict::Refused,
                                             SetupVerdict::CulledBack, SetupVerdict::DropNoCentre})
                    if (cullBack || v != SetupVerdict::CulledBack) {
                        EXPECT_GT(seen[int(v)], 100u) << isaName(isa) << " decision " << int(v);
                    }
            }
        }
}

// A draw wholly inside the view volume (every outcode 0) lets the classifier skip reading
// outcodes (its own copy of the kernel): the same survivors, candidates, facing and counts
// as reading the zeros, single-sided and double-sided with candidates.
TEST(SetupClassify, NoOutcodesDecidesAsReadingZeroOutcodes) {
    constexpr size_t kTriangles = 50000;
    const std::vector<SubpixelXY> snapped = randomVertices(4242, kTriangles);
    const std::vector<uint32_t> zeros(snapped.size(), 0);
    std::vector<float> depth(snapped.size() * 4);
    for (size_t i = 0; i < depth.size(); ++i) depth[i] = float(i % 977) * 0.25f;
    std::vector<uint32_t> indices(kTriangles * 3);
    for (size_t i = 0; i < indices.size(); ++i) indices[i] = uint32_t(i);
    for (Isa isa : supportedIsas())
        for (const bool doubleSided : {false, true}) {
            std::vector<uint32_t> survivors[2];
            std::vector<BackFaceCandidate> candidates[2];
            std::vector<uint8_t> facing[2];
            SetupClassifyResult results[2];
            for (int skip = 0; skip < 2; ++skip) {
                SetupClassifyJob job;
                job.indices = indices.data();
                job.first = 0;
                job.count = uint32_t(kTriangles);
                job.outcode = skip ? nullptr : zeros.data();
                job.noOutcodes = skip == 1;
                job.snapped = snapped.data();
                job.width = kWidth;
                job.height = kHeight;
                job.mirrored = false;
                job.cullBackFaces = !doubleSided;
                survivors[skip].assign(kTriangles + 16, 0);
                job.survivor = survivors[skip].data();
                facing[skip].assign(kTriangles, 0xff);
                job.facing = facing[skip].data();
                if (doubleSided) {
                    candidates[skip].assign(kTriangles, BackFaceCandidate{});
                    job.candidates = candidates[skip].data();
                    job.candidateDepth = depth.data() + 3;
                    job.binShift = 6;
                }
                job.result = &results[skip];
                selectKernels(isa).classifySetup(job);
                survivors[skip].resize(results[skip].survivors);
                candidates[skip].resize(results[skip].candidates);
            }
            const std::string what = std::string(isaName(isa)) + (doubleSided ? " double-sided" : " single-sided");
            EXPECT_GT(results[0].survivors, 1000u) << what;
            EXPECT_EQ(survivors[0], survivors[1]) << what;
            EXPECT_EQ(facing[0], facing[1]) << what;
            EXPECT_EQ(results[0].culledBack, results[1].culledBack) << what;
            EXPECT_EQ(results[0].noCentre, results[1].noCentre) << what;
            ASSERT_EQ(candidates[0].size(), candidates[1].size()) << what;
            if (doubleSided) {
                EXPECT_GT(candidates[0].size(), 1000u) << what;
            }
            for (size_t i = 0; i < candidates[0].size(); ++i)
                EXPECT_EQ(std::memcmp(&candidates[0][i], &candidates[1][i], sizeof(BackFaceCandidate)), 0)
                    << what << " candidate " << i;
        }
}

}  // namespace
}  // namespace tessera

namespace tessera {
namespace {

// The records kernel against the scalar front end's setup of the same unclipped triangles
// (setupSnappedTriangle, depthPlaneOf, the key bounds of front_end.cpp), byte for byte, in
// both projections: random triangles over and around the viewport, slivers, and triangles
// seen exactly edge-on (det = 0 with a non-zero snapped area), which both must drop.
TEST(SetupRecords, EveryIsaBuildsTheScalarRecordsBitForBit) {
    std::mt19937 rng(314159);
    std::uniform_real_distribution<float> u(-1.2f, 1.2f), wDist(0.05f, 40.0f), unit(0.0f, 1.0f);
    std::vector<glm::vec4> clip;
    std::vector<SubpixelXY> snapped;
    std::vector<uint32_t> indices, triangles;
    for (uint32_t t = 0; triangles.size() < 20000; ++t) {
        const int kind = int(rng() % 10);
        glm::vec4 c[3];
        const float w = wDist(rng);
        for (int k = 0; k < 3; ++k) c[k] = {u(rng) * w, u(rng) * w, unit(rng) * w, w};
        if (kind < 5) {  // small: within about a pixel or two of vertex 0
            for (int k = 1; k < 3; ++k) {
                c[k] = c[0] + glm::vec4((unit(rng) - 0.5f) * 0.05f * w, (unit(rng) - 0.5f) * 0.05f * w, 0.0f, 0.0f);
                c[k].w = c[0].w * (1.0f + (unit(rng) - 0.5f) * 0.01f);
            }
        } else if (kind == 5) {  // collinear in clip space: det is exactly 0, snapping is not
            const float f = unit(rng);
            c[0] = {0.0f, 0.0f, 0.5f, 1.0f};
            c[1] = {0.5f, 0.25f, 0.5f, 1.0f};
            c[2] = {f * 0.5f, f * 0.25f, 0.5f, 1.0f};
        } else if (kind == 6) {  // a sliver
            c[2] = c[0] + (c[1] - c[0]) * unit(rng) + glm::vec4(1e-4f * w, 0.0f, 0.0f, 0.0f);
        }
        SubpixelXY s[3];
        bool ok = true;
        for (int k = 0; k < 3; ++k)
            ok = ok && snapToSubpixel(clipToWindow(c[k].x, c[k].y, c[k].w, kWidth, kHeight), s[k]);
        SetupTriangle probe;
        if (!ok || !setupSnappedTriangle(s, DepthPlane{}, kWidth, kHeight, 0, 0, probe)) continue;
        for (int k = 0; k < 3; ++k) {
            clip.push_back(c[k]);
            snapped.push_back(s[k]);
            indices.push_back(uint32_t(clip.size() - 1));
        }
        triangles.push_back(uint32_t(triangles.size()));
    }

    for (const bool perspective : {true, false}) {
        std::vector<SetupTriangle> expected;
        for (const uint32_t t : triangles) {
            const uint32_t* v = &indices[t * 3];
            const SubpixelXY s[3] = {snapped[v[0]], snapped[v[1]], snapped[v[2]]};
            DepthPlane depth;
            if (!depthPlaneOf(clip[v[0]], clip[v[1]], clip[v[2]], kWidth, kHeight, perspective, depth)) continue;
            const double k0 = depthKeyOf(clip[v[0]], perspective), k1 = depthKeyOf(clip[v[1]], perspective),
                         k2 = depthKeyOf(clip[v[2]], perspective);
            depth.keyMin = std::min({k0, k1, k2});
            depth.keyMax = std::max({k0, k1, k2});
            SetupTriangle st;
            ASSERT_TRUE(setupSnappedTriangle(s, depth, kWidth, kHeight, 7, t, st));
            expected.push_back(st);
        }
        // Some, not all, are dropped as edge-on.
        EXPECT_GT(triangles.size() - expected.size(), 100u) << perspective;
        EXPECT_GT(expected.size(), triangles.size() / 2) << perspective;
        // The records job over every triangle, written into `out`.
        const auto recordsJob = [&](size_t indexCount, SetupTriangle* out) {
            SetupRecordsJob job;
            job.indices = indices.data();
            job.indexCount = indexCount;
            job.triangles = triangles.data();
            job.count = uint32_t(triangles.size());
            job.snapped = snapped.data();
            job.clip = &clip[0].x;
            job.width = kWidth;
            job.height = kHeight;
            job.perspective = perspective;
            job.instId = 7;
            job.out = out;
            return job;
        };
        // Index rows read as one load (the list's length known) and gathered (unknown); the
        // last triangle, whose row load would read past the list, takes the gathers either way.
        for (const size_t indexCount : {size_t(0), indices.size()})
        for (Isa isa : supportedIsas()) {
            std::vector<SetupTriangle> got(triangles.size());
            const SetupRecordsJob job = recordsJob(indexCount, got.data());
            const uint32_t written = selectKernels(isa).setupRecords(job);
            ASSERT_EQ(written, expected.size()) << isaName(isa) << " perspective " << perspective;
            for (size_t i = 0; i < expected.size(); ++i)
                ASSERT_EQ(std::memcmp(&got[i], &expected[i], sizeof(SetupTriangle)), 0)
                    << isaName(isa) << " perspective " << perspective << " record " << i << " (triangle "
                    << expected[i].primId << ") index count " << indexCount;
        }

        // With fragments asked for: the records of the triangles that cover more than two
        // centres (or have a box above kSmallBoxPixels), and the fragments of the others,
        // each in order, bit for bit what the scalar pixelFragmentsOf makes of the records.
        std::vector<SetupTriangle> expectedRecords;
        std::vector<PixelFragment> expectedFragments;
        size_t asFragments = 0;
        for (const SetupTriangle& st : expected) {
            PixelFragment f[kMaxPixelFragments];
            const int n = pixelFragmentsOf(st, f);
            if (n < 0) {
                expectedRecords.push_back(st);
                continue;
            }
            ++asFragments;
            expectedFragments.insert(expectedFragments.end(), f, f + n);
        }
        EXPECT_GT(asFragments, expected.size() / 10) << perspective;
        EXPECT_GT(expectedRecords.size(), expected.size() / 10) << perspective;
        for (Isa isa : supportedIsas()) {
            std::vector<SetupTriangle> got(triangles.size());
            std::vector<PixelFragment> fragments(triangles.size() * kMaxPixelFragments);
            uint32_t fragmentCount = 0;
            SetupRecordsJob job = recordsJob(indices.size(), got.data());
            job.fragments = fragments.data();
            job.fragmentCount = &fragmentCount;
            const uint32_t written = selectKernels(isa).setupRecords(job);
            ASSERT_EQ(written, expectedRecords.size()) << isaName(isa) << " perspective " << perspective;
            ASSERT_EQ(fragmentCount, expectedFragments.size()) << isaName(isa) << " perspective " << perspective;
            for (size_t i = 0; i < expectedRecords.size(); ++i)
                ASSERT_EQ(std::memcmp(&got[i], &expectedRecords[i], sizeof(SetupTriangle)), 0)
                    << isaName(isa) << " perspective " << perspective << " record " << i;
            for (size_t i = 0; i < expectedFragments.size(); ++i)
                ASSERT_EQ(std::memcmp(&fragments[i], &expectedFragments[i], sizeof(PixelFragment)), 0)
                    << isaName(isa) << " perspective " << perspective << " fragment " << i << " (triangle "
                    << expectedFragments[i].primId << ")";
        }
    }
}

}  // namespace
}  // namespace tessera
