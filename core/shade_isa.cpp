// SPDX-License-Identifier: Apache-2.0
//
// shade_isa.cpp — stage 6 kernel, compiled once per ISA: deferred Blinn-Phong for kLanes
// pixels of a row at a time. Every lane gathers its own triangle, vertices and material
// (shade_data.h; a row group showing one instance reads its draw and material once, the same
// values), so a pixel's colour depends only on its (instId, primId, x, y) — never on
// its neighbours — and the rasterizer and the ray caster, shading through this same kernel,
// give bit-identical colour on every pixel where they agree. Textured materials sample
// their textures per lane too (footprintOf, sampleAt); lanes of draws on the scalar path
// (kDrawScalarPath: a debug view, a line, a 16-bit texture) are shaded by the scalar
// reference (shade.cpp) instead, decided per lane.
// Per worker thread on its own bin, right after raster.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/facing.h"
#include "core/kernels.h"
#include "core/shade_data.h"
#include "simd/math.h"
#include "simd/simd.h"
#include "simd/stream.h"







namespace tessera::TESSERA_ISA_NS {
namespace {

constexpr int kDrawFields = sizeof(ShadeDraw) / sizeof(uint32_t);
constexpr int kMaterialFields = sizeof(ShadeMaterial) / sizeof(float);
static_assert(sizeof(ShadeDraw) == kDrawFields * 4 && sizeof(ShadeMaterial) == kMaterialFields * 4);
constexpr int kDrawMatrixField = int(offsetof(ShadeDraw, normalToWorld) / sizeof(uint32_t));

// The scalar variant (the reference, its vectors arrays of 8 floats) keeps its two largest
// bodies, blinnPhong and shadeLanes, out of line: inlined, GCC's alias walking and (with -g)
// variable tracking over the one huge function took its TU 290 s to compile, and far longer
// under the sanitizers; out of line, 30 s. The SIMD variants inline them: out of line, the
// TriangleLanes and vec3x arguments go through memory, 21% more instructions in the avx2
// shading of the 1M-triangle sphere (callgrind, shade_bench), for 10 s of compile time saved.
#if TESSERA_ISA_IS_SCALAR
#define TESSERA_SHADE_OUTLINED TESSERA_NOINLINE
#else
#define TESSERA_SHADE_OUTLINED TESSERA_FORCEINLINE
#endif

struct vec3x {
    vfloatx x, y, z;
};
TESSERA_FORCEINLINE vec3x operator+(const vec3x& a, const vec3x& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
TESSERA_FORCEINLINE vec3x operator-(const vec3x& a, const vec3x& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
TESSERA_FORCEINLINE vec3x operator*(const vec3x& a, vfloatx s) { return {a.x * s, a.y * s, a.z * s}; }
TESSERA_FORCEINLINE vec3x operator/(const vec3x& a, vfloatx s) { return {a.x / s, a.y / s, a.z / s}; }
TESSERA_FORCEINLINE vfloatx dot(const vec3x& a, const vec3x& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
TESSERA_FORCEINLINE vec3x cross(const vec3x& a, const vec3x& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
TESSERA_FORCEINLINE vec3x select3(vmaskx m, const vec3x& a, const vec3x& b) {
    return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}
// The x y z of each lane's row (shade_data.h: kStride floats a vertex).
template <int kStride>
TESSERA_FORCEINLINE vec3x gather3(const float* rows, vintx i) {
    vec3x r;
    vfloatx unused;
    gatherRows4<kStride>(rows, i, r.x, r.y, r.z, unused);
    return r;
}
TESSERA_FORCEINLINE vec3x broadcast3(const float* v) { return {vfloatx(v[0]), vfloatx(v[1]), vfloatx(v[2])}; }
TESSERA_FORCEINLINE vfloatx clamp01(vfloatx v) {
    v = select(v < vfloatx(0.0f), vfloatx(0.0f), v);
    return select(v > vfloatx(1.0f), vfloatx(1.0f), v);
}
// A normal is usable where some component is nonzero (shade.cpp's `usable`).
TESSERA_FORCEINLINE vmaskx usable(const vec3x& v) {
    return (v.x != vfloatx(0.0f)) | (v.y != vfloatx(0.0f)) | (v.z != vfloatx(0.0f));
}
TESSERA_FORCEINLINE vfloatx maxZero(vfloatx v) { return select(v > vfloatx(0.0f), v, vfloatx(0.0f)); }

// Material terms per lane, gathered by material index.
struct MaterialLanes {
    vec3x diffuse, ambient, specular1, emitted;
    vfloatx specular0, exponent;
};
TESSERA_FORCEINLINE MaterialLanes gatherMaterial(const ShadeMaterial* m, vintx index) {
    const float* f = reinterpret_cast<const float*>(m);
    const vintx base = index * vintx(kMaterialFields);
    auto g = [&](int field) { return gather(f, base + vintx(field)); };
    MaterialLanes r;
    r.diffuse = {g(0), g(1), g(2)};
    r.ambient = {g(3), g(4), g(5)};
    r.specular0 = g(6);
    r.specular1 = {g(7), g(8), g(9)};
    r.exponent = g(10);
    r.emitted = {g(11), g(12), g(13)};
    return r;
}
// The same terms when every lane has one material (one draw): broadcasts, no gathers.
TESSERA_FORCEINLINE MaterialLanes broadcastMaterial(const ShadeMaterial& m) {
    const float* f = reinterpret_cast<const float*>(&m);
    MaterialLanes r;
    r.diffuse = broadcast3(f + 0);
    r.ambient = broadcast3(f + 3);
    r.specular0 = vfloatx(f[6]);
    r.specular1 = broadcast3(f + 7);
    r.exponent = vfloatx(f[10]);
    r.emitted = broadcast3(f + 11);
    return r;
}

// Lane by lane, a's terms where `m` is set, else b's.
TESSERA_FORCEINLINE MaterialLanes selectMaterial(vmaskx m, const MaterialLanes& a, const MaterialLanes& b) {
    MaterialLanes r;
    r.diffuse = select3(m, a.diffuse, b.diffuse);
    r.ambient = select3(m, a.ambient, b.ambient);
    r.specular0 = select(m, a.specular0, b.specular0);
    r.specular1 = select3(m, a.specular1, b.specular1);
    r.exponent = select(m, a.exponent, b.exponent);
    r.emitted = select3(m, a.emitted, b.emitted);
    return r;
}

// The contract's Blinn-Phong term of one light (blinn_phong.h, lane by lane). `n` and `e` are
// unit vectors (n of length nLen ~ 1, invN = 1 / nLen), `l` the unit direction to the light.
// Quotients are reciprocals times products: one divide where the formula has several, the
// kernel's largest cost on AVX-512 (divides do not pipeline); within the contract's colour
// tolerance of the double reference, and the same bits on every thread and in every
// renderer that shades through this kernel. Where every lane has h = 1 (roughness 1, the
// glTF default) the power is the cosine itself and pow is not evaluated: per lane the
// select below picks the same value either way.
TESSERA_SHADE_OUTLINED vec3x blinnPhong(const vec3x& n, vfloatx invN, const vec3x& l, const vec3x& e,
                                        const vec3x& radiance, const vec3x& rDiffuse, const vec3x& rSpecular,
                                        vfloatx exponent, vmaskx ok, vmaskx eyeOk) {
    const vfloatx nDotL = dot(n, l);
    const vfloatx diffuse = maxZero(nDotL * invN);
    const vec3x b = (l + e) * vfloatx(0.5f);
    const vfloatx bb = dot(b, b), nDotB = dot(n, b) * invN;
    const vmaskx specOk = ok & eyeOk & (nDotL > vfloatx(0.0f)) & (bb > vfloatx(0.0f)) & (nDotB > vfloatx(0.0f));
    // The half angle's squared cosine, and cos^e as (cos^2)^(e/2): no square root on the way
    // into pow, whose chain of dependent operations is the longest of the kernel (perf).
    const vfloatx cos2 = (nDotB * nDotB) / select(specOk, bb, vfloatx(1.0f));
    const vmaskx linear = exponent == vfloatx(1.0f);
    vfloatx power;
    if (all(linear | ~specOk)) {
        power = sqrt(cos2);
    } else {
        // simd/math.h: the same bits on every ISA, within 2e-7 (1 + |e log2 x|) of the exact power.
        power = simd::pow(cos2, exponent * vfloatx(0.5f));
        if (any(linear & specOk)) power = select(linear, sqrt(cos2), power);
    }
    const vfloatx spec = select(specOk, power, vfloatx(0.0f));
    const vfloatx d = select(ok, diffuse, vfloatx(0.0f));
    return {radiance.x * (rDiffuse.x * d + rSpecular.x * spec), radiance.y * (rDiffuse.y * d + rSpecular.y * spec),
            radiance.z * (rDiffuse.z * d + rSpecular.z * spec)};
}

// NaN -> 0, +-inf -> +-FLT_MAX, so no NaN or infinity reaches a colour channel.
TESSERA_FORCEINLINE vfloatx finiteOrClamped(vfloatx v) {
    constexpr float kMax = 3.40282347e38f;
    v = select(v == v, v, vfloatx(0.0f));
    v = select(v > vfloatx(kMax), vfloatx(kMax), v);
    return select(v < vfloatx(-kMax), vfloatx(-kMax), v);
}

// The vertex data, flags and material of each lane's triangle, ready for the lane-wise
// shading below. Filled either by gathers (lanes of several triangles) or, when every
// covered lane shows one triangle, by scalar loads broadcast to all lanes: the same values
// in the same lanes, so both give the same bits.
struct TriangleLanes {
    vfloatx clipX[3], clipY[3], clipW[3];
    vec3x eye[3];      // eye-relative world positions, from the clip rows (eyeFromClip)
    vec3x normal[3];   // kNormals only; vertex 0's where the draw has none (unused then)
    vec3x color[3];    // kColors only; likewise
    vintx flags;       // ShadeDrawFlags
    vintx facing;      // a Facing; 0 (unread) when the frame has no double-sided draw
    MaterialLanes material;
    vintx materialIndex;  // into ShadeFrame::materials and texturedMaterials
    vfloatx uv[3][4];     // textured frames only: each vertex's uv row (ShadeFrame::uv)
    // Derived from the above by deriveTriangleTerms, once per triangle where a run of
    // groups shows one triangle (the per-pixel work below then starts from them).
    vmaskx normalsUsable;      // kNormals: the draw has normals, all three nonzero
    vmaskx flatNormals;        // kNormals: usable, and the three bitwise equal (a flat face)
    vec3x flatUnit;            // where any lane is flat: that normal / |normal|,
    vfloatx flatLen, flatInvN; // its length (~1) and 1 / length (1 where not > 0)
    vec3x faceUnit;            // !kNormals: the shading normal, face / |face|,
    vfloatx faceLen, faceInvN; // its length (~1) and 1 / length (1 where not > 0)
    vec3x rDiffuse, rSpecular, ambientEmitted;  // !kColors: the material's terms
};

// A per-triangle shading normal's terms as shadeLanes' per-pixel form computes them:
// v / |v|, that vector's length (~1) and 1 / length (1 where not > 0).
TESSERA_FORCEINLINE void unitNormalTerms(const vec3x& v, vec3x& unit, vfloatx& len, vfloatx& invN) {
    unit = v * (vfloatx(1.0f) / sqrt(dot(v, v)));
    len = sqrt(dot(unit, unit));
    invN = vfloatx(1.0f) / select(len > vfloatx(0.0f), len, vfloatx(1.0f));
}

// The face normal towards the front side, -forward where the triangle is degenerate. With
// vertex normals it is only the fallback of lanes whose interpolated normal is unusable, so
// shadeLanes computes it where some lane needs it. On a dense mesh, whose groups are eight
// triangles each, this and kDrawObjectNormals (no turn) take 3.4% off the shading
// instructions (callgrind, MetalRough, `bench --frames 3 --threads 1`: 284.8M to 275.1M).
TESSERA_FORCEINLINE vec3x faceNormal(const ShadeFrame& f, const TriangleLanes& t) {
    const vec3x forward = broadcast3(f.forward);
    const vec3x& p0 = t.eye[0];
    vec3x face = cross(t.eye[1] - p0, t.eye[2] - p0);
    const vmaskx mirrored = (t.flags & vintx(kDrawMirrored)) != vintx(0);
    face = select3(mirrored, vec3x{-face.x, -face.y, -face.z}, face);
    return select3(usable(face), face, vec3x{-forward.x, -forward.y, -forward.z});
}

// The terms of TriangleLanes that depend on the triangle alone.
template <bool kColors, bool kNormals>
TESSERA_FORCEINLINE void deriveTriangleTerms(const ShadeFrame& f, TriangleLanes& t) {
    if constexpr (kNormals) {
        const vmaskx hasNormals = (t.flags & vintx(kDrawHasNormals)) != vintx(0);
        t.normalsUsable = hasNormals & usable(t.normal[0]) & usable(t.normal[1]) & usable(t.normal[2]);
        // A flat face (a box's, a CAD part's: one normal on all three vertices) has one
        // shading normal, normalised here once instead of interpolated and normalised per
        // pixel (two square roots and a divide a pixel: Box's shading, callgrind below).
        const auto same = [](const vec3x& a, const vec3x& b) {
            return (a.x == b.x) & (a.y == b.y) & (a.z == b.z);
        };
        t.flatNormals = t.normalsUsable & same(t.normal[0], t.normal[1]) & same(t.normal[0], t.normal[2]);
        if (any(t.flatNormals)) {
            unitNormalTerms(t.normal[0], t.flatUnit, t.flatLen, t.flatInvN);
        } else {  // unread (no lane is flat); set so that nothing is read uninitialised
            t.flatUnit = {vfloatx(0.0f), vfloatx(0.0f), vfloatx(0.0f)};
            t.flatLen = t.flatInvN = vfloatx(0.0f);
        }
    } else {  // shadeLanes' normalisation of the face normal, once
        unitNormalTerms(faceNormal(f, t), t.faceUnit, t.faceLen, t.faceInvN);
    }
    if constexpr (!kColors) {
        const MaterialLanes& m = t.material;
        t.rDiffuse = m.diffuse;
        t.rSpecular = {m.specular0 + m.specular1.x, m.specular0 + m.specular1.y, m.specular0 + m.specular1.z};
        t.ambientEmitted = m.ambient * vfloatx(0.05f) + m.emitted;
    }
}

// A vertex's object normal row turned by its draw's normal matrix, glm's (c0 x + c1 y) + c2 z:
// all that draws with kDrawUnitNormals need (every vertex's the same length, so shadeLanes'
// normalisation of the interpolated normal gives the contract's direction).
TESSERA_FORCEINLINE vec3x turnedNormal(const vfloatx m[9], const vec3x& n) {
    return {(m[0] * n.x + m[3] * n.y) + m[6] * n.z, (m[1] * n.x + m[4] * n.y) + m[7] * n.z,
            (m[2] * n.x + m[5] * n.y) + m[8] * n.z};
}
// The same times 1 / length, for rows and matrix scaled into [0.5, 1) by powers of two
// (ShadeDraw::normalToWorld, so nothing under- or overflows in float); zero where the
// length is 0 (a zero row, unusable, or a singular matrix). The scalar reference computes
// the same in double (shade.cpp worldNormal).
TESSERA_FORCEINLINE vec3x worldNormal(const vfloatx m[9], const vec3x& n) {
    const vec3x w = turnedNormal(m, n);
    const vfloatx len = sqrt(dot(w, w));
    const vmaskx ok = len > vfloatx(0.0f);
    const vec3x unit = w * (vfloatx(1.0f) / select(ok, len, vfloatx(1.0f)));
    return select3(ok, unit, vec3x{vfloatx(0.0f), vfloatx(0.0f), vfloatx(0.0f)});
}
// vertex_stage.h eyeRelativeFromClip, lane by lane: (x A + y B) + z C.
TESSERA_FORCEINLINE vec3x eyeFromClip(const ShadeFrame& f, vfloatx x, vfloatx y, vfloatx z) {
    return {(vfloatx(f.eyeA[0]) * x + vfloatx(f.eyeB[0]) * y) + vfloatx(f.eyeC[0]) * z,
            (vfloatx(f.eyeA[1]) * x + vfloatx(f.eyeB[1]) * y) + vfloatx(f.eyeC[1]) * z,
            (vfloatx(f.eyeA[2]) * x + vfloatx(f.eyeB[2]) * y) + vfloatx(f.eyeC[2]) * z};
}

// One draw's normal matrix in every lane.
TESSERA_FORCEINLINE void broadcastNormalMatrix(const ShadeDraw& d, vfloatx m[9]) {
    for (int j = 0; j < 9; ++j) m[j] = vfloatx(d.normalToWorld[j]);
}

// Every lane's triangle is (inst, prim): one draw record, three indices and the vertex
// streams read once as scalars. The per-lane gathers below read the same elements.
template <bool kColors, bool kNormals, bool kTextured>
TESSERA_FORCEINLINE void broadcastTriangle(const ShadeFrame& f, int32_t inst, int32_t prim, bool doubleSided,
                                           TriangleLanes& t) {
    const ShadeDraw& d = f.draws[f.drawOfInstance[inst]];
    const uint32_t* tri = f.indices + d.indexBase + uint32_t(prim) * 3u;
    const uint32_t v[3] = {d.vertexBase + tri[0], d.vertexBase + tri[1], d.vertexBase + tri[2]};
    const bool objectNormals = kNormals && (d.flags & kDrawObjectNormals);
    vfloatx toWorld[9];
    if constexpr (kNormals) broadcastNormalMatrix(d, toWorld);
    for (int k = 0; k < 3; ++k) {
        const float* clip = f.clip + 4 * size_t(v[k]);
        t.clipX[k] = vfloatx(clip[0]);
        t.clipY[k] = vfloatx(clip[1]);
        t.clipW[k] = vfloatx(clip[3]);
        t.eye[k] = eyeFromClip(f, t.clipX[k], t.clipY[k], vfloatx(clip[2]));
        if constexpr (kNormals) {
            const vec3x n = broadcast3(f.normal + 3 * size_t((d.flags & kDrawHasNormals) ? v[k] : 0u));
            t.normal[k] = objectNormals                  ? n
                          : (d.flags & kDrawUnitNormals) ? turnedNormal(toWorld, n)
                                                         : worldNormal(toWorld, n);
        }
        if constexpr (kColors) t.color[k] = broadcast3(f.color + 4 * size_t((d.flags & kDrawHasColors) ? v[k] : 0u));
        if constexpr (kTextured)
            for (int c = 0; c < 4; ++c) t.uv[k][c] = vfloatx(f.uv[4 * size_t(v[k]) + size_t(c)]);
    }
    t.flags = vintx(int32_t(d.flags));
    if constexpr (kTextured) t.materialIndex = vintx(int32_t(d.material));
    t.facing = doubleSided ? vintx(int32_t(f.facing[d.triangleBase + uint32_t(prim)])) : vintx(0);
    t.material = broadcastMaterial(f.materials[d.material]);
}

// Lane i's triangle is (inst[i], prim[i]); every index in range (uncovered lanes carry a
// covered lane's instance and primitive 0). `oneDraw`: every lane has instance
// `firstInst`, so its draw's words and material are read once, not 20 gathers.
template <bool kColors, bool kNormals, bool kTextured>
TESSERA_FORCEINLINE void gatherTriangles(const ShadeFrame& f, vintx inst, vintx prim, bool oneDraw,
                                         int32_t firstInst, bool doubleSided, TriangleLanes& t) {
    vintx vertexBase, indexBase, triBase;
    vfloatx toWorld[9];
    if (oneDraw) {
        const ShadeDraw& d = f.draws[f.drawOfInstance[firstInst]];
        vertexBase = vintx(int32_t(d.vertexBase));
        indexBase = vintx(int32_t(d.indexBase));
        triBase = vintx(int32_t(d.triangleBase));
        t.flags = vintx(int32_t(d.flags));
        if constexpr (kTextured) t.materialIndex = vintx(int32_t(d.material));
        t.material = broadcastMaterial(f.materials[d.material]);
        if constexpr (kNormals) broadcastNormalMatrix(d, toWorld);
    } else if (const int32_t secondInst = inst[__builtin_ctz(movemask(inst != vintx(firstInst)))];
               all((inst == vintx(firstInst)) | (inst == vintx(secondInst)))) {
        // Two draws under the group (a tenth of MetalRough's groups, where two spheres meet;
        // more is rare): each draw's words read once and picked lane by lane, the values the
        // 28 gathers below read, without their cost.
        const ShadeDraw& d0 = f.draws[f.drawOfInstance[firstInst]];
        const ShadeDraw& d1 = f.draws[f.drawOfInstance[secondInst]];
        const vmaskx first = inst == vintx(firstInst);
        const auto pick = [&](uint32_t a, uint32_t b) { return select(first, vintx(int32_t(a)), vintx(int32_t(b))); };
        vertexBase = pick(d0.vertexBase, d1.vertexBase);
        indexBase = pick(d0.indexBase, d1.indexBase);
        triBase = pick(d0.triangleBase, d1.triangleBase);
        t.flags = pick(d0.flags, d1.flags);
        if constexpr (kTextured) t.materialIndex = pick(d0.material, d1.material);
        t.material = selectMaterial(first, broadcastMaterial(f.materials[d0.material]),
                                    broadcastMaterial(f.materials[d1.material]));
        if constexpr (kNormals)
            for (int j = 0; j < 9; ++j)
                toWorld[j] = select(first, vfloatx(d0.normalToWorld[j]), vfloatx(d1.normalToWorld[j]));
    } else {
        const int32_t* drawWords = reinterpret_cast<const int32_t*>(f.draws);
        const vintx draw = gather(reinterpret_cast<const int32_t*>(f.drawOfInstance), inst);
        const vintx dw = draw * vintx(kDrawFields);
        vertexBase = gather(drawWords, dw);
        indexBase = gather(drawWords, dw + vintx(1));
        triBase = gather(drawWords, dw + vintx(2));
        t.flags = gather(drawWords, dw + vintx(4));
        const vintx material = gather(drawWords, dw + vintx(3));
        if constexpr (kTextured) t.materialIndex = material;
        t.material = gatherMaterial(f.materials, material);
        if constexpr (kNormals) {
            // Not gathered where every lane's normals are used as stored (then unread).
            const bool read = !all((t.flags & vintx(kDrawObjectNormals)) != vintx(0));
            for (int j = 0; j < 9; ++j)
                toWorld[j] = read ? gather(reinterpret_cast<const float*>(f.draws), dw + vintx(kDrawMatrixField + j))
                                  : vfloatx(0.0f);
        }
    }
    // Each lane's three indices as one row load (ShadeFrame::indices ends in a spare entry).
    vfloatx index[4];
    gatherRows4<1>(reinterpret_cast<const float*>(f.indices), indexBase + prim * vintx(3), index[0], index[1],
                   index[2], index[3]);
    const vmaskx hasNormals = (t.flags & vintx(kDrawHasNormals)) != vintx(0);
    const vmaskx hasColors = (t.flags & vintx(kDrawHasColors)) != vintx(0);
    // Every lane's draw unit-normalled (uncovered lanes carry a covered lane's draw); the
    // lanes whose draws use their object normals as stored, each lane by its own draw's
    // flag, so that its normal does not depend on its neighbours' draws (to the sign of a
    // zero: turning by c I adds +0 terms).
    const bool unitNormals = kNormals && all((t.flags & vintx(kDrawUnitNormals)) != vintx(0));
    const vmaskx objectNormals = (t.flags & vintx(kDrawObjectNormals)) != vintx(0);
    const bool allObjectNormals = kNormals && all(objectNormals), anyObjectNormals = kNormals && any(objectNormals);
    for (int k = 0; k < 3; ++k) {
        const vintx v = vertexBase + asInt(index[k]);
        vfloatx clipZ;
        gatherRows4<4>(f.clip, v, t.clipX[k], t.clipY[k], clipZ, t.clipW[k]);
        t.eye[k] = eyeFromClip(f, t.clipX[k], t.clipY[k], clipZ);
        if constexpr (kNormals) {
            const vec3x n = gather3<3>(f.normal, select(hasNormals, v, vintx(0)));
            if (allObjectNormals) {
                t.normal[k] = n;
            } else {
                const vec3x w = unitNormals ? turnedNormal(toWorld, n) : worldNormal(toWorld, n);
                t.normal[k] = anyObjectNormals ? select3(objectNormals, n, w) : w;
            }
        }
        if constexpr (kColors) t.color[k] = gather3<4>(f.color, select(hasColors, v, vintx(0)));
        if constexpr (kTextured) gatherRows4<4>(f.uv, v, t.uv[k][0], t.uv[k][1], t.uv[k][2], t.uv[k][3]);
    }
    if (doubleSided) {
        // Byte loads, not a gather: the one true gather left in this kernel waited longest
        // of its instructions (5% of MetalRough's shading samples, perf; Intel's gathers
        // are slow under the GDS microcode, simd/avx512/vfloat16.h).
        alignas(64) int32_t entry[kLanes];
        store(entry, triBase + prim);
        uint32_t backBits = 0;
        for (int l = 0; l < kLanes; ++l)
            backBits |= uint32_t(f.facing[uint32_t(entry[l])] == uint8_t(Facing::Back)) << l;
        t.facing = select(vmaskx::fromBits(backBits), vintx(int32_t(Facing::Back)), vintx(0));
    } else {
        t.facing = vintx(0);
    }
}

// Texel numbers i (exact, |i| <= 1e8 + 1) wrapped into [0, size) as material.cpp's
// wrapIndex does, exactly: for a period of a power of two (most images' sizes) the
// remainder is i's low bits, in two's complement for negative i too; else the quotient by
// the period estimated in float (off by a few at most where |i| / period outgrows float's
// 24 bits), then the remainder moved into range.
TESSERA_FORCEINLINE vintx wrapTexels(vintx i, int32_t size, uint32_t mode) {
    if (mode == kWrapClampToEdge) return min(max(i, vintx(0)), vintx(size - 1));
    const int32_t period = mode == kWrapMirroredRepeat ? 2 * size : size;
    vintx m;
    if ((period & (period - 1)) == 0) {
        m = i & vintx(period - 1);
    } else {
        const vintx quotient = toInt(floor(toFloat(i) * vfloatx(1.0f / float(period))));
        m = i - quotient * vintx(period);
        for (vmaskx low = m < vintx(0); any(low); low = m < vintx(0)) m = select(low, m + vintx(period), m);
        for (vmaskx high = m >= vintx(period); any(high); high = m >= vintx(period))
            m = select(high, m - vintx(period), m);
    }
    return mode == kWrapMirroredRepeat ? select(m < vintx(size), m, vintx(period - 1) - m) : m;
}

// wrapTexels(i + 1, size, mode) given a = wrapTexels(i, size, mode): under repeat, the
// next texel of a is a + 1 or, past the edge, 0 (the same remainder), which saves the
// quotient and its fix-ups; the other modes wrap i + 1 themselves (clamping costs two
// instructions; mirrored repeat is rare).
TESSERA_FORCEINLINE vintx nextWrappedTexel(vintx a, vintx i, int32_t size, uint32_t mode) {
    if (mode == kWrapRepeat) return select(a == vintx(size - 1), vintx(0), a + vintx(1));
    return wrapTexels(i + vintx(1), size, mode);
}

// material.cpp's sampleTexture lane by lane, R, G and B (no material reads alpha): the
// texture's uv set interpolated at the lane's barycentrics, KHR_texture_transform, texel
// centres at (i + 0.5) / size, the sampler's wraps, the four texels' bytes given the
// values of its tables (scene::byteValueTable; small sRGB images decoded to them once)
// and mixed in its order. Lanes off `lanes` read texels 0 and 1. kRed = false skips R
// (left 0): a metallic-roughness texture's G and B are all that is read of it.
//
// In two parts: where a sample lies (its texels and weights: footprintOf) and what it
// reads there (sampleAt), so that the textures of a material that share a footprint
// (ShadeTexturedMaterial::sharedFootprints) work it out once.
struct Footprint {
    vintx xa, xb, rowA, rowB;  // texel columns, and rows times the width
    vfloatx fx, fy;            // the weights of xb and of rowB
    // A row's two texels as one pair load (textures 2 texels wide or more): texels lo and
    // lo + 1, lo = min(xa, xb, width - 2). Away from a repeat wrap xb is xa + 1 or (clamped
    // or mirrored at an edge) xa itself, so both lie in the pair; aSecond and bSecond say
    // which of xa and xb is lo + 1, `apart` where either lies farther (xa = width - 1
    // beside xb = 0), so that lane loads its texels alone.
    vintx lo;
    vmaskx aSecond, bSecond, apart;
    vintx ya;  // texel row A (rowA / width): with xa, the block of ShadeTexture::zeroBlocks
};
// A footprint of zeros for a material without a base colour texture, in registers:
// Footprint{} was a 384-byte memset (rep stos) in every textured group, 3% of the Cube's
// shading samples.
TESSERA_FORCEINLINE Footprint noFootprint() {
    const vmaskx none = vintx(0) != vintx(0);
    return {vintx(0), vintx(0), vintx(0), vintx(0), vfloatx(0.0f), vfloatx(0.0f), vintx(0), none, none, none, vintx(0)};
}

TESSERA_FORCEINLINE Footprint footprintOf(const ShadeTexture& x, const TriangleLanes& t, vfloatx b0, vfloatx b1,
                                          vfloatx b2) {
    const int s = x.set ? 2 : 0;
    const vfloatx u = (t.uv[0][s] * b0 + t.uv[1][s] * b1) + t.uv[2][s] * b2;
    const vfloatx v = (t.uv[0][s + 1] * b0 + t.uv[1][s + 1] * b1) + t.uv[2][s + 1] * b2;
    const float* m = x.uvTransform;
    const vfloatx tu = (vfloatx(m[0]) * u + vfloatx(m[1]) * v) + vfloatx(m[2]);
    const vfloatx tv = (vfloatx(m[3]) * u + vfloatx(m[4]) * v) + vfloatx(m[5]);
    vfloatx sx = tu * vfloatx(float(x.width)) - vfloatx(0.5f);
    vfloatx sy = tv * vfloatx(float(x.height)) - vfloatx(0.5f);
    const vfloatx inf(__builtin_inff());
    const vmaskx finite = (abs(sx) < inf) & (abs(sy) < inf);
    sx = min(max(select(finite, sx, vfloatx(0.0f)), vfloatx(-1e8f)), vfloatx(1e8f));
    sy = min(max(select(finite, sy, vfloatx(0.0f)), vfloatx(-1e8f)), vfloatx(1e8f));
    const vfloatx fx0 = floor(sx), fy0 = floor(sy);
    const vfloatx fx = sx - fx0, fy = sy - fy0;
    const vintx ix = toInt(fx0), iy = toInt(fy0);
    const vintx xa = wrapTexels(ix, x.width, x.wrapS), xb = nextWrappedTexel(xa, ix, x.width, x.wrapS);
    const vintx ya = wrapTexels(iy, x.height, x.wrapT), yb = nextWrappedTexel(ya, iy, x.height, x.wrapT);
    const vintx rowA = ya * vintx(x.width), rowB = yb * vintx(x.width);
    const vintx lo = min(min(xa, xb), vintx(x.width - 2));
    return {xa, xb, rowA, rowB, fx, fy, lo, xa != lo, xb != lo, (xa - lo > vintx(1)) | (xb - lo > vintx(1)), ya};
}

// Whether every lane of `lanes` samples texels that are all zero in R, G and B (texture x's
// zeroBlocks, shade_data.h: a lane's four texels lie in texel A's block and the ring
// around it), so that its sample is (0, 0, 0) exactly, as bilinear weights on zeros give:
// the black of an emissive map, most of DamagedHelmet's and WaterBottle's. One gather.
TESSERA_FORCEINLINE bool samplesZero(const ShadeTexture& x, const Footprint& p, vmaskx lanes) {
    if (!x.zeroBlocks) return false;
    const vintx block = (p.ya >> kZeroBlockShift) * vintx(x.zeroBlocksX) + (p.xa >> kZeroBlockShift);
    return all(~lanes | (gather(x.zeroBlocks, select(lanes, block, vintx(0))) != vintx(0)));
}

template <bool kRed>
TESSERA_FORCEINLINE vec3x sampleAt(const ShadeFrame& f, const ShadeTexture& x, const Footprint& p, vmaskx lanes) {
    const vintx &xa = p.xa, &xb = p.xb, &rowA = p.rowA, &rowB = p.rowB;
    // glm::mix(a, b, w) = a (1 - w) + b w, per channel.
    const auto mix = [](const vec3x& a, const vec3x& b, vfloatx w) { return a * (vfloatx(1.0f) - w) + b * w; };
    if (x.rgb) {  // decoded already (shade_data_build.cpp): row loads of 3 floats a texel
        const auto texel = [&](vintx i) TESSERA_LAMBDA_INLINE {
            vec3x c;
            vfloatx next;  // the next texel's R
            gatherRows4<3>(x.rgb, select(lanes, i, vintx(0)), c.x, c.y, c.z, next);
            if constexpr (!kRed) c.x = vfloatx(0.0f);
            return c;
        };
        if (x.width < 2) {
            const vec3x top = mix(texel(rowA + xa), texel(rowA + xb), p.fx);
            const vec3x bottom = mix(texel(rowB + xa), texel(rowB + xb), p.fx);
            return mix(top, bottom, p.fy);
        }
        // A row's texels xa and xb from one 32-byte load a lane (gatherRows8: the footprint's
        // pair, texels lo and lo + 1, and two floats more); lanes whose texels lie apart (a
        // repeat wrap) load theirs alone. Half the loads for as many
        // instructions (callgrind, avx2: +1.3%): the Cube 0.94x its frame time, BoxTextured
        // 0.91x (1080p, 2 threads, avx512, 7 alternated pairs); images unchanged.
        const vmaskx &aSecond = p.aSecond, &bSecond = p.bSecond;
        const vmaskx far = lanes & p.apart;
        const auto rowPair = [&](vintx row, vec3x& a, vec3x& b) TESSERA_LAMBDA_INLINE {
            vfloatx r[8];
            gatherRows8<3>(x.rgb, select(lanes, row + p.lo, vintx(0)), r);
            a = {kRed ? select(aSecond, r[3], r[0]) : vfloatx(0.0f), select(aSecond, r[4], r[1]),
                 select(aSecond, r[5], r[2])};
            b = {kRed ? select(bSecond, r[3], r[0]) : vfloatx(0.0f), select(bSecond, r[4], r[1]),
                 select(bSecond, r[5], r[2])};
            if (any(far)) {
                a = select3(far, texel(row + xa), a);
                b = select3(far, texel(row + xb), b);
            }
        };
        vec3x topA, topB, bottomA, bottomB;
        rowPair(rowA, topA, topB);
        rowPair(rowB, bottomA, bottomB);
        return mix(mix(topA, topB, p.fx), mix(bottomA, bottomB, p.fx), p.fy);
    }
    const int32_t* words = reinterpret_cast<const int32_t*>(x.rgba8);
    // A texel word's R, G, B: sRGB bytes through the decode table; linear bytes as
    // float(b) / 255, the table's float(b / 255.0) exactly for every byte (b / 255 repeats
    // with period 8 bits, so the double never lies on a float halfway point; a test checks
    // all 256), three gathers fewer a texel.
    const auto channels = [&](vintx w) TESSERA_LAMBDA_INLINE {
        if (x.srgb) {
            const float* table = f.byteSrgb;
            return vec3x{kRed ? gather(table, w & vintx(255)) : vfloatx(0.0f), gather(table, srl(w, 8) & vintx(255)),
                         gather(table, srl(w, 16) & vintx(255))};
        }
        const vfloatx scale(255.0f);
        return vec3x{kRed ? toFloat(w & vintx(255)) / scale : vfloatx(0.0f), toFloat(srl(w, 8) & vintx(255)) / scale,
                     toFloat(srl(w, 16) & vintx(255)) / scale};
    };
    // A row's texels xa and xb, as words: the footprint's pair in one 64-bit load a lane
    // (words lo and lo + 1); lanes whose texels lie apart (a repeat wrap) gather theirs,
    // lanes off `lanes` read words 0 and 1. A 1-texel-wide texture gathers both.
    const auto rowTexels = [&](vintx row, vintx& wa, vintx& wb) TESSERA_LAMBDA_INLINE {
        if (x.width < 2) {
            wa = gather(words, select(lanes, row + xa, vintx(0)));
            wb = gather(words, select(lanes, row + xb, vintx(0)));
            return;
        }
        vintx first, second;
        gatherPairs<1>(words, select(lanes, row + p.lo, vintx(0)), first, second);
        wa = select(p.aSecond, second, first);
        wb = select(p.bSecond, second, first);
        const vmaskx far = lanes & p.apart;
        if (any(far)) {
            wa = select(far, gather(words, select(far, row + xa, vintx(0))), wa);
            wb = select(far, gather(words, select(far, row + xb, vintx(0))), wb);
        }
    };
    vintx topA, topB, bottomA, bottomB;
    rowTexels(rowA, topA, topB);
    rowTexels(rowB, bottomA, bottomB);
    const vec3x top = mix(channels(topA), channels(topB), p.fx);
    const vec3x bottom = mix(channels(bottomA), channels(bottomB), p.fx);
    return mix(top, bottom, p.fy);
}

// The Blinn-Phong terms of lanes on textured material `tm` (kDrawTextured), replacing
// theirs: material.cpp's evaluateMaterial and mapMetallicRoughness lane by lane, in their
// order (base = (factor * texture) * COLOR_0; metallic and roughness times the texture's
// B and G, clamped; the exponent from roughness per pixel).
TESSERA_FORCEINLINE void applyTexturedMaterial(const ShadeFrame& f, const ShadeTexturedMaterial& tm,
                                               const TriangleLanes& t, vfloatx b0, vfloatx b1, vfloatx b2,
                                               const vec3x& color, vmaskx lanes, vec3x& rDiffuse,
                                               vec3x& rSpecular, vec3x& ambientEmitted, vfloatx& exponent) {
    const vec3x one{vfloatx(1.0f), vfloatx(1.0f), vfloatx(1.0f)};
    // The base colour texture's footprint, worked out once where a texture shares it.
    const Footprint baseFootprint =
        tm.baseTexture >= 0 ? footprintOf(f.textures[tm.baseTexture], t, b0, b1, b2) : noFootprint();
    const auto footprint = [&](int32_t texture, uint32_t shared) {
        return tm.sharedFootprints & shared ? baseFootprint : footprintOf(f.textures[texture], t, b0, b1, b2);
    };
    const vec3x baseTexture = tm.baseTexture >= 0 ? sampleAt<true>(f, f.textures[tm.baseTexture], baseFootprint, lanes) : one;
    const vec3x base{(vfloatx(tm.baseFactor[0]) * baseTexture.x) * color.x,
                     (vfloatx(tm.baseFactor[1]) * baseTexture.y) * color.y,
                     (vfloatx(tm.baseFactor[2]) * baseTexture.z) * color.z};
    vfloatx metallic(tm.metallic), roughness(tm.roughness);
    if (tm.metallicRoughnessTexture >= 0) {
        const vec3x mr = sampleAt<false>(f, f.textures[tm.metallicRoughnessTexture],
                                         footprint(tm.metallicRoughnessTexture, kSharedMetallicRoughness), lanes);
        metallic = metallic * mr.z;
        roughness = roughness * mr.y;
    }
    metallic = clamp01(metallic);
    roughness = clamp01(roughness);
    vec3x emitted = broadcast3(tm.emitted);
    if (tm.emissiveTexture >= 0) {
        const ShadeTexture& x = f.textures[tm.emissiveTexture];
        const Footprint p = footprint(tm.emissiveTexture, kSharedEmissive);
        const vec3x e = samplesZero(x, p, lanes) ? vec3x{vfloatx(0.0f), vfloatx(0.0f), vfloatx(0.0f)}
                                                 : sampleAt<true>(f, x, p, lanes);
        emitted = {emitted.x * e.x, emitted.y * e.y, emitted.z * e.z};
    }
    const vfloatx dielectric = vfloatx(1.0f) - metallic;
    const vfloatx f0 = vfloatx(0.04f) * dielectric;
    // scene::specularExponent: clamp(2 / alpha^2 - 2, 1, 10000), 10000 where alpha^2 is 0.
    const vfloatx alpha = roughness * roughness;
    const vfloatx alpha2 = alpha * alpha;
    const vmaskx rough = alpha2 > vfloatx(0.0f);
    const vfloatx h = min(max(vfloatx(2.0f) / select(rough, alpha2, vfloatx(1.0f)) - vfloatx(2.0f), vfloatx(1.0f)),
                          vfloatx(10000.0f));
    rDiffuse = select3(lanes, base * dielectric, rDiffuse);
    rSpecular = select3(lanes, vec3x{f0 + base.x * metallic, f0 + base.y * metallic, f0 + base.z * metallic}, rSpecular);
    ambientEmitted = select3(lanes, base * vfloatx(0.05f) + emitted, ambientEmitted);
    exponent = select(lanes, select(rough, h, vfloatx(10000.0f)), exponent);
}

// Byte offsets of rows of 12 bytes (an index triple, a normal row) from their numbers, as
// uint32: an offset wraps only in a stream of 4 GiB or more, and stays inside it then.
TESSERA_FORCEINLINE vintx rowOffsets12(vintx row) { return (row << 3) + (row << 2); }

// Prefetches base + offset for every lane's offset (bytes, as uint32), unrolled: the vector
// prefetch paths of dense meshes, one load and one fetch a lane. A function, not a lambda:
// through a small lambda GCC 12 emitted none of these prefetches (no prefetch of
// prefetchVerticesOfOneDraw was left in the avx2 assembly). `base` is an integer: a lane
// may point past an array, harmless for a prefetch, not for pointer arithmetic.
TESSERA_FORCEINLINE void prefetchLanes(uintptr_t base, vintx offset) {
    alignas(64) uint32_t at[kLanes];
    store(reinterpret_cast<int32_t*>(at), offset);
    for (int l = 0; l < kLanes; ++l) __builtin_prefetch(reinterpret_cast<const void*>(base + at[l]));
}

// Perspective-correct barycentrics b1, b2 of the pixel centres (x0 + lane, y) from the
// clip-space vertices: sum b_i (x_i - ndc.x w_i) = 0 and the same for y (barycentrics.h).
// Unclamped; the lanes whose system is singular get b1 = b2 = `singular`.
TESSERA_FORCEINLINE void pixelBarycentrics(const ShadeFrame& f, const TriangleLanes& t, int x0, int y,
                                           vfloatx singular, vfloatx& b1, vfloatx& b2) {
    const float invW = 1.0f / float(f.width), invH = 1.0f / float(f.height);
    const vfloatx px = toFloat(vintx(x0) + vintx(step)) + vfloatx(0.5f);
    const vfloatx ndcX = px * vfloatx(invW) * vfloatx(2.0f) - vfloatx(1.0f);
    const vfloatx ndcY = vfloatx(1.0f) - (vfloatx(float(y) + 0.5f) * vfloatx(invH)) * vfloatx(2.0f);
    const vfloatx a0 = t.clipX[0] - ndcX * t.clipW[0];
    const vfloatx a1 = t.clipX[1] - ndcX * t.clipW[1];
    const vfloatx a2 = t.clipX[2] - ndcX * t.clipW[2];
    const vfloatx d0 = t.clipY[0] - ndcY * t.clipW[0];
    const vfloatx d1 = t.clipY[1] - ndcY * t.clipW[1];
    const vfloatx d2 = t.clipY[2] - ndcY * t.clipW[2];
    const vfloatx m00 = a1 - a0, m01 = a2 - a0, m10 = d1 - d0, m11 = d2 - d0;
    const vfloatx det = m00 * m11 - m01 * m10;
    const vmaskx solvable = det != vfloatx(0.0f);
    const vfloatx invDet = vfloatx(1.0f) / select(solvable, det, vfloatx(1.0f));
    b1 = select(solvable, (m01 * d0 - a0 * m11) * invDet, singular);
    b2 = select(solvable, (a0 * m10 - m00 * d0) * invDet, singular);
}

// Prefetches the texels that the lanes' triangles put under row y's pixels (x0 + lane, y)
// in the textures of material `tm` (ShadeTexturedMaterial::prefetchTexels): rows A and B
// at column xa of every image it samples. Called kTexelsAhead rows above, so that the
// fetch finds them in cache: a bin's groups read texture rows wherever the uv mapping
// takes them, and a group's first texel fetch waited on them (perf: a quarter of the
// Cube's samples on that fetch). Two rows ahead against one and four: within the noise on
// the Cube, Avocado and WaterBottle, none of them better on all three. Barycentrics
// unclamped: a pixel off the triangle prefetches an extrapolated texel, wrapped into range
// (footprintOf), a useless fetch at worst. Changes no value.
constexpr int kTexelsAhead = 2;

TESSERA_FORCEINLINE void prefetchTexelsAt(const ShadeFrame& f, const ShadeTexturedMaterial& tm, const TriangleLanes& t,
                                          int x0, int y) {
    vfloatx b1, b2;
    pixelBarycentrics(f, t, x0, y, vfloatx(0.0f), b1, b2);
    const vfloatx b0 = vfloatx(1.0f) - b1 - b2;
    const auto image = [&](const ShadeTexture& x, const Footprint& p) TESSERA_LAMBDA_INLINE {
        const vintx a = p.rowA + p.xa, b = p.rowB + p.xa;
        if (x.rgb) {
            prefetchLanes(reinterpret_cast<uintptr_t>(x.rgb), rowOffsets12(a));
            prefetchLanes(reinterpret_cast<uintptr_t>(x.rgb), rowOffsets12(b));
        } else {
            prefetchLanes(reinterpret_cast<uintptr_t>(x.rgba8), a << 2);
            prefetchLanes(reinterpret_cast<uintptr_t>(x.rgba8), b << 2);
        }
    };
    const Footprint base = tm.baseTexture >= 0 ? footprintOf(f.textures[tm.baseTexture], t, b0, b1, b2) : noFootprint();
    if (tm.baseTexture >= 0) image(f.textures[tm.baseTexture], base);
    const auto other = [&](int32_t texture, uint32_t shared) TESSERA_LAMBDA_INLINE {
        if (texture < 0) return;
        const ShadeTexture& x = f.textures[texture];
        const Footprint p = tm.sharedFootprints & shared ? base : footprintOf(x, t, b0, b1, b2);
        // Texels the sample will not read (samplesZero; every lane, as the prefetch
        // fetches for every lane).
        if (!samplesZero(x, p, vmaskx(true))) image(x, p);
    };
    other(tm.metallicRoughnessTexture, kSharedMetallicRoughness);
    other(tm.emissiveTexture, kSharedEmissive);
}

// Colour, shading normal and albedo of the pixels (x0 + lane, y) on their lanes' triangles,
// into out[0..2], out[4..6], out[7..9] (out[3], alpha, too); lanes off `covered` get zeros.
// The normal and albedo rows only where `aovs` asks for them (nobody reads them otherwise).
template <bool kColors, bool kNormals, bool kTextured>
TESSERA_SHADE_OUTLINED void shadeLanes(const ShadeFrame& f, const TriangleLanes& t, int x0, int y, vmaskx covered,
                                       bool doubleSided, bool aovs, float (*out)[kLanes]) {
    const vec3x forward = broadcast3(f.forward);
    vfloatx b1, b2;
    pixelBarycentrics(f, t, x0, y, vfloatx(1.0f / 3.0f), b1, b2);
    // Clamp to the triangle: on-edge centres may sit a rounding error outside.
    b1 = maxZero(b1);
    b2 = maxZero(b2);
    const vfloatx sum = b1 + b2;
    const vmaskx over = sum > vfloatx(1.0f);
    if (any(over)) {  // rare: only centres on or just outside an edge
        const vfloatx invSum = vfloatx(1.0f) / sum;
        b1 = select(over, b1 * invSum, b1);
        b2 = select(over, b2 * invSum, b2);
    }
    const vfloatx b0 = vfloatx(1.0f) - b1 - b2;

    const vec3x p = t.eye[0] * b0 + t.eye[1] * b1 + t.eye[2] * b2;

    // Shading normal: interpolated unit vertex normals when all three are usable,
    // else the face normal (towards the front side); double-sided back faces flip.
    vec3x nrm;
    vmaskx nOk;
    vfloatx invN;
    if constexpr (kNormals) {
        // Flat lanes take their triangle's normal (deriveTriangleTerms), lane by lane, so a
        // pixel's colour does not depend on whether its neighbours show the same triangle.
        const vmaskx flat = t.flatNormals & covered;
        if (any(flat) && all(flat | ~covered)) {
            nrm = t.flatUnit;
            nOk = covered & (t.flatLen > vfloatx(0.0f));
            invN = t.flatInvN;
        } else {
            const vec3x nInterp = t.normal[0] * b0 + t.normal[1] * b1 + t.normal[2] * b2;
            const vmaskx interpolated = t.normalsUsable & usable(nInterp);
            // Uncovered lanes may take nInterp here (their results are not kept).
            nrm = all(interpolated | ~covered) ? nInterp : select3(interpolated, nInterp, faceNormal(f, t));
            nrm = nrm * (vfloatx(1.0f) / sqrt(dot(nrm, nrm)));
            const vfloatx nLen = sqrt(dot(nrm, nrm));  // a flip below keeps it
            nOk = covered & (nLen > vfloatx(0.0f));
            invN = vfloatx(1.0f) / select(nOk, nLen, vfloatx(1.0f));
            if (any(flat)) {
                nrm = select3(flat, t.flatUnit, nrm);
                nOk = (flat & (t.flatLen > vfloatx(0.0f))) | (~flat & nOk);
                invN = select(flat, t.flatInvN, invN);
            }
        }
    } else {
        // The face normal's terms, the same per triangle (deriveTriangleTerms); lanes off
        // `covered` may differ from the per-pixel form, but nothing of theirs is kept.
        nrm = t.faceUnit;
        nOk = covered & (t.faceLen > vfloatx(0.0f));
        invN = t.faceInvN;
    }
    if (doubleSided) {
        const vmaskx back = t.facing == vintx(1);  // Facing::Back
        const vmaskx flip = back & ((t.flags & vintx(kDrawDoubleSided)) != vintx(0));
        nrm = select3(flip, vec3x{-nrm.x, -nrm.y, -nrm.z}, nrm);
    }

    // Material terms, with COLOR_0 applied per pixel.
    const MaterialLanes& m = t.material;
    vec3x rDiffuse = t.rDiffuse, rSpecular = t.rSpecular, rgb = t.ambientEmitted;
    vec3x color{vfloatx(1.0f), vfloatx(1.0f), vfloatx(1.0f)};
    if constexpr (kColors) {
        const vmaskx hasColors = (t.flags & vintx(kDrawHasColors)) != vintx(0);
        const vec3x c = t.color[0] * b0 + t.color[1] * b1 + t.color[2] * b2;
        color = select3(hasColors, c, color);
        rDiffuse = {m.diffuse.x * color.x, m.diffuse.y * color.y, m.diffuse.z * color.z};
        const vec3x rAmbient{m.ambient.x * color.x, m.ambient.y * color.y, m.ambient.z * color.z};
        rSpecular = {m.specular0 + m.specular1.x * color.x, m.specular0 + m.specular1.y * color.y,
                     m.specular0 + m.specular1.z * color.z};
        rgb = rAmbient * vfloatx(0.05f) + m.emitted;
    }
    // Textured lanes: their material's textures sampled and mapped per pixel, one pass per
    // textured material under the group (almost always one), each lane by its own.
    vfloatx exponent = m.exponent;
    if constexpr (kTextured) {
        vmaskx todo = covered & ((t.flags & vintx(kDrawTextured)) != vintx(0));
        while (any(todo)) {
            const int32_t material = t.materialIndex[__builtin_ctz(movemask(todo))];
            const vmaskx lanes = todo & (t.materialIndex == vintx(material));
            todo = todo & ~lanes;
            const ShadeTexturedMaterial& tm = f.texturedMaterials[material];
            if (tm.prefetchTexels && y + kTexelsAhead < f.height) prefetchTexelsAt(f, tm, t, x0, y + kTexelsAhead);
            applyTexturedMaterial(f, tm, t, b0, b1, b2, color, lanes, rDiffuse, rSpecular,
                                  rgb, exponent);
        }
    }

    const vec3x toEye = f.perspective ? vec3x{-p.x, -p.y, -p.z} : vec3x{-forward.x, -forward.y, -forward.z};
    const vfloatx eLen = sqrt(dot(toEye, toEye));
    const vmaskx eOk = eLen > vfloatx(0.0f);
    const vec3x e = toEye * (vfloatx(1.0f) / select(eOk, eLen, vfloatx(1.0f)));
    for (uint32_t li = 0; li < f.lightCount; ++li) {
        const ShadeLight& L = f.lights[li];
        const vec3x dir = broadcast3(L.direction);
        vec3x radiance = broadcast3(L.radiance);
        // The unit direction to the light, its radiance at the point, and the lanes it lights;
        // then one Blinn-Phong term for every light type (one inlined copy of pow, not two).
        vec3x l;
        vmaskx ok;
        if (L.type == 0) {  // directional
            l = vec3x{-dir.x, -dir.y, -dir.z};
            ok = nOk;
        } else {
            const vec3x toLight = broadcast3(L.positionRel) - p;
            const vfloatx d = sqrt(dot(toLight, toLight));
            const vmaskx lit = covered & (d > vfloatx(0.0f));  // a light at the point adds nothing
            vfloatx dd = d * d;
            dd = select(dd > vfloatx(1e-8f), dd, vfloatx(1e-8f));
            vfloatx scale = vfloatx(1.0f) / dd;
            if (L.range > 0.0f) {
                const vfloatx q = d / vfloatx(L.range);
                scale = scale * clamp01(vfloatx(1.0f) - q * q * q * q);
            }
            if (L.type == 2) {  // spot
                const vfloatx safeD = select(lit, d, vfloatx(1.0f));
                const vfloatx cosTheta = -dot(dir, toLight) / safeD;
                const float span = L.cosInner - L.cosOuter > 1e-3f ? L.cosInner - L.cosOuter : 1e-3f;
                const vfloatx tt = clamp01((cosTheta - vfloatx(L.cosOuter)) / vfloatx(span));
                scale = scale * (tt * tt);
            }
            // Clamp: infinite radiance times a zero cosine would be NaN (a black pixel).
            radiance = radiance * scale;
            radiance = {min(radiance.x, vfloatx(3.40282347e38f)), min(radiance.y, vfloatx(3.40282347e38f)),
                        min(radiance.z, vfloatx(3.40282347e38f))};
            ok = nOk & lit & (scale != vfloatx(0.0f));
            l = toLight * (vfloatx(1.0f) / select(ok, d, vfloatx(1.0f)));
        }
        rgb = rgb + blinnPhong(nrm, invN, l, e, radiance, rDiffuse, rSpecular, exponent, ok, eOk);
    }
    storeu(out[0], select(covered, finiteOrClamped(rgb.x), vfloatx(0.0f)));
    storeu(out[1], select(covered, finiteOrClamped(rgb.y), vfloatx(0.0f)));
    storeu(out[2], select(covered, finiteOrClamped(rgb.z), vfloatx(0.0f)));
    storeu(out[3], select(covered, vfloatx(1.0f), vfloatx(0.0f)));
    if (!aovs) return;
    storeu(out[4], select(covered, nrm.x, vfloatx(0.0f)));
    storeu(out[5], select(covered, nrm.y, vfloatx(0.0f)));
    storeu(out[6], select(covered, nrm.z, vfloatx(0.0f)));
    storeu(out[7], select(covered, rDiffuse.x, vfloatx(0.0f)));
    storeu(out[8], select(covered, rDiffuse.y, vfloatx(0.0f)));
    storeu(out[9], select(covered, rDiffuse.z, vfloatx(0.0f)));
}

// The covered lanes whose draws are on the scalar path (kDrawScalarPath), lane by lane.
TESSERA_FORCEINLINE uint32_t scalarPathLanes(const ShadeFrame& f, const int32_t* inst, uint32_t covered) {
    uint32_t bits = 0;
    for (uint32_t b = covered; b != 0; b &= b - 1) {
        const int l = __builtin_ctz(b);
        if (f.draws[f.drawOfInstance[inst[l]]].flags & kDrawScalarPath) bits |= 1u << l;
    }
    return bits;
}

// One row group shown by textured draws (or, in a frame with textured draws, by several
// draws), shaded with kTextured: its triangle broadcast (oneTriangle, cached in `last` as
// shadeBinT does) or gathered. Out of line: the untextured groups' inlined path, with these
// calls beside it but no textured code, runs the instructions it ran before textures were
// sampled here (with the textured work inlined behind a flag, the bunny's shading ran 8%
// more, MetalRough's 5%: callgrind). A lane that is not textured gets the same bits either
// way: kTextured only replaces the textured lanes' terms.
template <bool kColors, bool kNormals>
TESSERA_NOINLINE void shadeTexturedGroup(const ShadeFrame& f, bool oneTriangle, int32_t firstInst, int32_t firstPrim,
                                         vintx safeInst, vintx prim, bool oneDraw, bool doubleSided, bool aovs,
                                         int x0, int y, vmaskx covered, TriangleLanes& last, int32_t& lastInst,
                                         int32_t& lastPrim, float (*out)[kLanes]) {
    if (oneTriangle) {
        if (firstInst != lastInst || firstPrim != lastPrim) {
            broadcastTriangle<kColors, kNormals, true>(f, firstInst, firstPrim, doubleSided, last);
            deriveTriangleTerms<kColors, kNormals>(f, last);
            lastInst = firstInst;
            lastPrim = firstPrim;
        }
        shadeLanes<kColors, kNormals, true>(f, last, x0, y, covered, doubleSided, aovs, out);
        return;
    }
    TriangleLanes t;
    gatherTriangles<kColors, kNormals, true>(f, safeInst, prim, oneDraw, firstInst, doubleSided, t);
    deriveTriangleTerms<kColors, kNormals>(f, t);
    shadeLanes<kColors, kNormals, true>(f, t, x0, y, covered, doubleSided, aovs, out);
}

// The raster scratch's tiles (ShadeBinJob::tileInstId): kTileSize pixels a tile row; a row
// group reads runs of kTileRun contiguous pixels from it.
constexpr int kTilePixels = kTileSize * kTileSize;
constexpr int kTileRun = kLanes < kTileSize ? kLanes : kTileSize;

// The scratch index of the run at x (from the bin's left edge, a multiple of kTileRun) on the
// row whose first pixel is at rowBase: tileMajorIndex split into a part per row and this.
TESSERA_FORCEINLINE size_t tileRunIndex(size_t rowBase, int x) {
    const unsigned ux = unsigned(x);
    return rowBase + size_t(ux / kTileSize) * kTilePixels + ux % kTileSize;
}

// The covered lanes of kCount pixels' instance ids, from one vector compare where kCount is
// a whole group: the lane-by-lane scan for the first of them was 7% of the shading
// instructions on the Triangle scene, whose groups are mostly background (callgrind).
template <int kCount>
TESSERA_FORCEINLINE uint32_t coveredLanes(const uint32_t* inst) {
    if constexpr (kCount == kLanes) {
        return movemask(vintx::loadu(reinterpret_cast<const int32_t*>(inst)) != vintx(-1));
    } else {
        uint32_t bits = 0;
        for (int l = 0; l < kCount; ++l) bits |= inst[l] != kNoId ? 1u << l : 0u;
        return bits;
    }
}

// True when no covered lane of the run shows another triangle than (inst, prim): for the
// triangle being shaded nothing of the run needs fetching, and for any other it is fetched
// once. Tested first, in a few vector operations, because a big triangle's interior is the
// common case (deduplicated lane by lane, such runs cost the prefetches a third of the
// shading instructions on the Box scene: callgrind).
template <int kCount>
TESSERA_FORCEINLINE bool runShowsOnly(const uint32_t* inst, const uint32_t* prim, uint32_t i0, uint32_t p0) {
    if constexpr (kCount == kLanes) {
        const vintx i = vintx::loadu(reinterpret_cast<const int32_t*>(inst));
        const vintx p = vintx::loadu(reinterpret_cast<const int32_t*>(prim));
        return none((i != vintx(-1)) & ((i != vintx(int32_t(i0))) | (p != vintx(int32_t(p0)))));
    } else {
        bool only = true;
        for (int l = 0; l < kCount; ++l) only &= inst[l] == kNoId || (inst[l] == i0 && prim[l] == p0);
        return only;
    }
}

// The draw of instance `inst`, or null where it has none (never so in a VB the renderer
// wrote).
TESSERA_FORCEINLINE const ShadeDraw* drawOf(const ShadeFrame& f, uint32_t inst) {
    if (inst >= f.instanceCount || f.drawOfInstance[inst] == kNoId) return nullptr;
    return &f.draws[f.drawOfInstance[inst]];
}


// Prefetches the index triples of the kCount pixels at inst/prim (VB or scratch entries),
// once per run of equal primitives, through the first covered lane's draw (a lane of
// another draw costs a useless fetch, nothing more).
template <int kCount>
TESSERA_FORCEINLINE void prefetchIndices(const ShadeFrame& f, const uint32_t* inst, const uint32_t* prim) {
    uint32_t bits = coveredLanes<kCount>(inst);
    if (bits == 0) return;
    const int firstLane = __builtin_ctz(bits);
    const uint32_t first = inst[firstLane];
    const ShadeDraw* d = drawOf(f, first);
    if (!d) return;
    // Addresses as integers: a lane of another draw may point past the array, which is
    // harmless for a prefetch but not for pointer arithmetic.
    const uintptr_t indices = reinterpret_cast<uintptr_t>(f.indices + d->indexBase);
    if (runShowsOnly<kCount>(inst, prim, first, prim[firstLane])) {
        bits = 1u << firstLane;  // one fetch
    } else if constexpr (kCount == kLanes) {
        // A run of several triangles (a dense mesh's): every lane's fetch unrolled, the
        // offsets computed in a vector (uncovered lanes take the first covered lane's), not
        // the loop below with its tests, ~17 instructions a covered pixel on MetalRough.
        const vintx p = select(vmaskx::fromBits(bits), vintx::loadu(reinterpret_cast<const int32_t*>(prim)),
                               vintx(int32_t(prim[firstLane])));
        prefetchLanes(indices, rowOffsets12(p));
        return;
    }
    uint32_t last = kNoId;
    for (; bits != 0; bits &= bits - 1) {
        const uint32_t p = prim[__builtin_ctz(bits)];
        if (p == last) continue;
        __builtin_prefetch(reinterpret_cast<const void*>(indices + uintptr_t(p) * 3 * sizeof(uint32_t)));
        last = p;
    }
}

// The rows a triangle of one draw shades from, as addresses ready for prefetching: its
// index triples, clip rows, (kNormals, where the draw has them) normal rows and (where the
// frame has double-sided draws) facing entries, each offset by the draw's bases once.
struct DrawRows {
    const uint32_t* indices = nullptr;  // null: no draw (never so in a VB the renderer wrote)
    const float* clip = nullptr;
    const float* normal = nullptr;
    const uint8_t* facing = nullptr;
    uint32_t triangleCount = 0;
};
template <bool kNormals>
TESSERA_FORCEINLINE DrawRows drawRowsOf(const ShadeFrame& f, uint32_t inst) {
    DrawRows r;
    const ShadeDraw* d = drawOf(f, inst);
    if (!d) return r;
    r.indices = f.indices + d->indexBase;
    r.clip = f.clip + 4 * size_t(d->vertexBase);
    if (kNormals && (d->flags & kDrawHasNormals)) r.normal = f.normal + 3 * size_t(d->vertexBase);
    if (f.anyDoubleSided) r.facing = f.facing + d->triangleBase;
    r.triangleCount = d->triangleCount;
    return r;
}

// Prefetches the rows of triangle `prim` of the draw behind `r`, which must be in range:
// its index triple is read, not prefetched.
TESSERA_FORCEINLINE void prefetchTriangleRows(const DrawRows& r, uint32_t prim) {
    if (prim >= r.triangleCount) return;
    const uint32_t* tri = r.indices + size_t(prim) * 3;
    if (r.facing) __builtin_prefetch(r.facing + prim);
    for (int k = 0; k < 3; ++k) {
        const size_t v = tri[k];
        __builtin_prefetch(r.clip + 4 * v);
        if (r.normal) __builtin_prefetch(r.normal + 3 * v);
    }
}

// prefetchVertices for a run of kLanes pixels whose covered lanes all show one instance,
// `first` (a dense mesh's runs, eight triangles of one draw): the index triples as one row
// load per lane and the rows' addresses in vectors, then every lane's fetches unrolled,
// without the lane-by-lane loop's tests (duplicates are fetched again: cheaper than
// finding them). Lanes off the draw's range (uncovered, or never so in a VB the renderer
// wrote) fetch a covered in-range lane's rows instead. On MetalRough the lane-by-lane loop
// took ~50 instructions a covered pixel, 18% of the shading instructions; this way the
// shading runs 260.2M instructions instead of 275.1M (callgrind, `bench --frames 3
// --threads 1`).
// False, having fetched nothing, where some covered lane shows another instance.
template <bool kNormals>
TESSERA_FORCEINLINE bool prefetchVerticesOfOneDraw(const ShadeFrame& f, const uint32_t* inst, const uint32_t* prim,
                                                   uint32_t first) {
    const vintx i = vintx::loadu(reinterpret_cast<const int32_t*>(inst));
    const vmaskx covered = i != vintx(-1);
    if (!all(~covered | (i == vintx(int32_t(first))))) return false;
    const DrawRows rows = drawRowsOf<kNormals>(f, first);
    if (!rows.indices || rows.triangleCount > uint32_t(INT32_MAX)) return true;
    vintx p = vintx::loadu(reinterpret_cast<const int32_t*>(prim));
    const vmaskx inRange = covered & (p > vintx(-1)) & (p < vintx(int32_t(rows.triangleCount)));
    const uint32_t inRangeBits = movemask(inRange);
    if (inRangeBits == 0) return true;
    p = select(inRange, p, vintx(int32_t(prim[__builtin_ctz(inRangeBits)])));
    // Each lane's triple and the word after it (the next triangle's, or the spare entry
    // that ends ShadeFrame::indices).
    vfloatx index[4];
    gatherRows4<1>(reinterpret_cast<const float*>(rows.indices), p * vintx(3), index[0], index[1], index[2], index[3]);
    // Every lane's rows, by their byte offsets from the draw's first row (16 bytes a clip
    // row, 12 a normal row, 1 a facing entry).
    if (rows.facing) prefetchLanes(reinterpret_cast<uintptr_t>(rows.facing), p);
    for (int k = 0; k < 3; ++k) {
        const vintx v = asInt(index[k]);
        prefetchLanes(reinterpret_cast<uintptr_t>(rows.clip), v << 4);
        if (rows.normal) prefetchLanes(reinterpret_cast<uintptr_t>(rows.normal), rowOffsets12(v));
    }
    return true;
}

// Prefetches the vertex rows of the kCount pixels at inst/prim, whose index triples
// prefetchIndices fetched a group earlier. Those are real loads, so each lane goes through
// its own draw, and a lane whose ids are out of range (never so in a VB the renderer
// wrote) is skipped. A draw's bases are looked up and added once per run of lanes of one
// instance, not per lane: on a dense mesh, whose lanes are all different triangles of one
// or two draws, the lookups per lane had made this function a fifth of the shading's
// instructions; hoisted, the shading kernel runs 6% fewer (callgrind, MetalRough at 1080p,
// `bench --frames 3 --threads 1`: 304.7M to 286.4M) and raster+shade is 11.0 ms against
// 12.3 (2 threads, medians of 5 alternating runs of 20 frames).
template <int kCount, bool kNormals>
TESSERA_FORCEINLINE void prefetchVertices(const ShadeFrame& f, const uint32_t* inst, const uint32_t* prim) {
    uint32_t bits = coveredLanes<kCount>(inst);
    if (bits == 0) return;
    const int firstLane = __builtin_ctz(bits);
    if (runShowsOnly<kCount>(inst, prim, inst[firstLane], prim[firstLane])) {
        bits = 1u << firstLane;  // one fetch
    } else if constexpr (kCount == kLanes) {
        if (prefetchVerticesOfOneDraw<kNormals>(f, inst, prim, inst[firstLane])) return;
    }
    uint32_t rowsInst = kNoId, lastPrim = kNoId;
    DrawRows rows;
    for (; bits != 0; bits &= bits - 1) {
        const int l = __builtin_ctz(bits);
        if (inst[l] != rowsInst) {
            rowsInst = inst[l];
            rows = drawRowsOf<kNormals>(f, rowsInst);
        } else if (prim[l] == lastPrim) {
            continue;
        }
        lastPrim = prim[l];
        if (rows.indices) prefetchTriangleRows(rows, lastPrim);
    }
}

// A vector of a frame target: streamed (p vector-aligned) or stored normally.
TESSERA_FORCEINLINE void storeTarget(float* p, vfloatx v, bool nonTemporal) {
    if (nonTemporal)
        stream(p, v);
    else
        storeu(p, v);
}

// One kernel body, compiled for each combination of the vertex streams a frame needs: a
// frame without vertex colours never gathers them, without normals never gathers normals.
// Scalar-path, textured and double-sided draws are frame-wide flags tested per row group
// instead: each costs a predictable branch where unused, and as template parameters they
// made 16 copies of this body (and of pow), which took the scalar TU minutes to compile.
template <bool kColors, bool kNormals>
void shadeBinT(const ShadeBinJob& job) {
    const ShadeFrame& f = *job.frame;
    const bool scalarPath = f.anyScalarPath, doubleSided = f.anyDoubleSided, textured = f.anyTextured;
    const bool tiled = job.tileInstId != nullptr;
    const vfloatx inf(__builtin_inff()), zeroF(0.0f);
    // The targets in locals: stores through float* could alias `job`'s fields, so the
    // compiler would reload each pointer after every store.
    float* const rgbaOut = job.rgba;
    float* const zOut = job.z;
    float* const normalOut = job.normal;
    float* const albedoOut = job.albedo;
    const bool aovs = normalOut || albedoOut;

    // The last group's triangle when it was one triangle under every covered lane: the
    // next group of a big triangle reuses its broadcast data instead of reading it again
    // (the same values in the same lanes, so the same bits).
    TriangleLanes lastTriangle{};
    int32_t lastInst = -1, lastPrim = -1;

    const bool prefetch = f.prefetch;
    const int binWidth = job.x1 - job.x0;
    const bool wholeGroups = binWidth % kLanes == 0;
    for (int y = job.y0; y < job.y1; ++y) {
        // Row y's first pixel in the raster scratch (tile-major, kernels.h tileMajorIndex).
        const size_t rowBase = size_t(tileMajorIndex(0, y - job.y0, job.tilesX));
        // Groups step by one vector, so a row's groups are all aligned or all not.
        const size_t rowStart = size_t(y) * size_t(f.width) + size_t(job.x0);
        const bool rowAligned =
            ((reinterpret_cast<uintptr_t>(zOut + rowStart) | reinterpret_cast<uintptr_t>(rgbaOut + rowStart * 4)) &
             (sizeof(float) * kLanes - 1)) == 0;
        for (int x0 = job.x0; x0 < job.x1; x0 += kLanes) {
            const int n = job.x1 - x0 < kLanes ? job.x1 - x0 : kLanes;
            const size_t row = size_t(y) * size_t(f.width) + size_t(x0);
            // A dense mesh's pixels each show another triangle, whose index triple and
            // vertex rows are cache misses in a chain: two groups ahead fetch the indices,
            // one group ahead (the indices now in cache) the vertex rows they name. On the
            // Stanford dragon this took raster+shade from 11.1 to 9.9 ms (2 threads, avx2,
            // medians of 5 alternating runs; the indices alone were fetched before). Only
            // where ShadeFrame::prefetch says the streams outgrow the caches: on smaller
            // scenes the rows are in cache and this work costs up to 14% (shade_data.h).
            // Ahead runs past the row's end are the next row's first ones, where the bin's
            // rows are whole groups: a 64-pixel row is 8 avx2 groups, and stopping at the
            // row's end left its first two unfetched, a quarter of them (on the dragon,
            // raster+shade 0.91x, medians of 10 alternating runs).
            // The runs of kTileRun pixels (a tile row at most) `ahead` groups on, by their
            // index in the scratch or the VB; false past the bin.
            const uint32_t* const aheadInst = tiled ? job.tileInstId : job.instId;
            const uint32_t* const aheadPrim = tiled ? job.tilePrimId : job.primId;
            auto aheadRun = [&](int ahead, int c, size_t& src) {
                int dx = x0 - job.x0 + ahead * kLanes + c, ahY = y;
                if (dx + kTileRun > binWidth) {
                    if (!wholeGroups) return false;
                    dx -= binWidth;
                    ++ahY;
                    if (ahY >= job.y1 || dx + kTileRun > binWidth) return false;
                }
                src = tiled ? tileRunIndex(size_t(tileMajorIndex(0, ahY - job.y0, job.tilesX)), dx)
                            : size_t(ahY) * size_t(f.width) + size_t(job.x0 + dx);
                return true;
            };
            const uint32_t hotInst = uint32_t(lastInst), hotPrim = uint32_t(lastPrim);
            for (int c = 0; c < kLanes && prefetch; c += kTileRun) {
                size_t src;
                if (aheadRun(2, c, src)) {
                    if (!runShowsOnly<kTileRun>(aheadInst + src, aheadPrim + src, hotInst, hotPrim))
                        prefetchIndices<kTileRun>(f, aheadInst + src, aheadPrim + src);
                }
                if (aheadRun(1, c, src)) {
                    if (!runShowsOnly<kTileRun>(aheadInst + src, aheadPrim + src, hotInst, hotPrim))
                        prefetchVertices<kTileRun, kNormals>(f, aheadInst + src, aheadPrim + src);
                }
            }
            const bool full = n == kLanes;
            alignas(64) int32_t instBuf[kLanes], primBuf[kLanes];
            alignas(64) double keyBuf[kLanes];
            if (tiled) {  // from the raster scratch: runs of a tile row, 8 pixels at most
                for (int c = 0; c < n; c += kTileRun) {
                    const size_t src = tileRunIndex(rowBase, x0 - job.x0 + c);
                    if constexpr (kTileRun == kLanes) {
                        // One run is the whole group: vector copies, so that the vector loads
                        // of the buffers below forward from stores of the same size (after a
                        // memcpy's narrower stores they stalled: perf, 10% of this kernel).
                        storeu(instBuf, vintx::loadu(reinterpret_cast<const int32_t*>(job.tileInstId + src)));
                        storeu(primBuf, vintx::loadu(reinterpret_cast<const int32_t*>(job.tilePrimId + src)));
                        storeu(keyBuf, vdoublex::loadu(job.tileDepthKey + src));
                    } else {
                        std::memcpy(instBuf + c, job.tileInstId + src, kTileRun * sizeof(int32_t));
                        std::memcpy(primBuf + c, job.tilePrimId + src, kTileRun * sizeof(int32_t));
                        std::memcpy(keyBuf + c, job.tileDepthKey + src, kTileRun * sizeof(double));
                    }
                }
            } else if (full) {  // ids straight from the VB
                storeu(instBuf, vintx::loadu(reinterpret_cast<const int32_t*>(job.instId + row)));
                storeu(primBuf, vintx::loadu(reinterpret_cast<const int32_t*>(job.primId + row)));
                storeu(keyBuf, vdoublex::loadu(job.depthKey + row));
            } else {
                for (int i = 0; i < n; ++i) {
                    instBuf[i] = int32_t(job.instId[row + size_t(i)]);
                    primBuf[i] = int32_t(job.primId[row + size_t(i)]);
                    keyBuf[i] = job.depthKey[row + size_t(i)];
                }
            }
            for (int i = n; i < kLanes; ++i) {  // a partial group pads with background
                instBuf[i] = -1;
                primBuf[i] = 0;
            }
            const vintx inst = vintx::load(instBuf);
            const vmaskx covered = inst != vintx(-1);
            const uint32_t coveredBits = movemask(covered);

            // A full group's RGBA and Z are written once and not read again this frame:
            // streamed where both are vector-aligned (every group of a frame whose width is
            // a multiple of kLanes, the FrameVector arrays being 64-byte aligned), which
            // saves the read for ownership of each line (simd/stream.h has the numbers).
            const bool nonTemporal = full && rowAligned;

            // Background only (the common case around a model): zeros and Z = +inf,
            // stored straight, nothing shaded.
            if (coveredBits == 0 && full) {
                for (int c = 0; c < 4; ++c) storeTarget(rgbaOut + row * 4 + size_t(c * kLanes), zeroF, nonTemporal);
                storeTarget(zOut + row, inf, nonTemporal);
                for (int c = 0; c < 3; ++c) {
                    if (normalOut) storeu(normalOut + row * 3 + size_t(c * kLanes), zeroF);
                    if (albedoOut) storeu(albedoOut + row * 3 + size_t(c * kLanes), zeroF);
                }
                continue;
            }

            alignas(64) float out[10][kLanes];
            if (coveredBits == 0) {
                for (int c = 0; c < 10; ++c) storeu(out[c], zeroF);
            } else {
                // Uncovered lanes take the first covered lane's instance (and primitive):
                // every index they read is then in range, and their results are masked off.
                const int first = __builtin_ctz(coveredBits);
                const int32_t firstInst = instBuf[first], firstPrim = primBuf[first];
                const vintx safeInst = select(covered, inst, vintx(firstInst));
                const bool oneDraw = all(safeInst == vintx(firstInst));
                // One triangle under every covered lane (the common case for big triangles):
                // its data read once as scalars and broadcast; else per-lane gathers.
                const bool oneTriangle =
                    oneDraw && all(select(covered, vintx::load(primBuf), vintx(firstPrim)) == vintx(firstPrim));
                const uint32_t drawFlags = f.draws[f.drawOfInstance[firstInst]].flags;
                // Lanes of scalar-path draws (shade_data.h) go to the scalar reference, per
                // lane; a group of one such draw needs no vector shading at all.
                uint32_t scalarLanes = 0;
                if (oneDraw && scalarPath && (drawFlags & kDrawScalarPath)) {
                    for (int c = 0; c < 10; ++c) storeu(out[c], zeroF);
                    scalarLanes = coveredBits;
                } else if (textured && (!oneDraw || (drawFlags & kDrawTextured))) {
                    // The lastTriangle cache serves both paths: a triangle's draw, and so
                    // the path, is the same in every group that shows it alone.
                    shadeTexturedGroup<kColors, kNormals>(f, oneTriangle, firstInst, firstPrim, safeInst,
                                                          select(covered, vintx::load(primBuf), vintx(0)), oneDraw,
                                                          doubleSided, aovs, x0, y, covered, lastTriangle, lastInst,
                                                          lastPrim, out);
                    if (scalarPath && !oneDraw) scalarLanes = scalarPathLanes(f, instBuf, coveredBits);
                } else {
                    // Two calls of the inlined body: through one pointer to either
                    // triangle, the gathered path's terms went through memory (5% more
                    // instructions on the bunny, callgrind).
                    if (oneTriangle) {
                        if (firstInst != lastInst || firstPrim != lastPrim) {
                            broadcastTriangle<kColors, kNormals, false>(f, firstInst, firstPrim, doubleSided,
                                                                        lastTriangle);
                            deriveTriangleTerms<kColors, kNormals>(f, lastTriangle);
                            lastInst = firstInst;
                            lastPrim = firstPrim;
                        }
                        shadeLanes<kColors, kNormals, false>(f, lastTriangle, x0, y, covered, doubleSided, aovs, out);
                    } else {
                        TriangleLanes t;
                        const vintx prim = select(covered, vintx::load(primBuf), vintx(0));
                        gatherTriangles<kColors, kNormals, false>(f, safeInst, prim, oneDraw, firstInst, doubleSided,
                                                                  t);
                        deriveTriangleTerms<kColors, kNormals>(f, t);
                        shadeLanes<kColors, kNormals, false>(f, t, x0, y, covered, doubleSided, aovs, out);
                        if (scalarPath && !oneDraw)
                            scalarLanes = movemask(covered & ((t.flags & vintx(kDrawScalarPath)) != vintx(0)));
                    }
                }
                for (uint32_t bits = scalarLanes; bits != 0; bits &= bits - 1) {
                    const int i = __builtin_ctz(bits);
                    float rgbS[3], nS[3], aS[3];
                    f.scalarShade(f.scalarContext, uint32_t(instBuf[i]), uint32_t(primBuf[i]), x0 + i, y, rgbS, nS,
                                  aS);
                    for (int c = 0; c < 3; ++c) {
                        out[c][i] = rgbS[c];
                        out[3][i] = 1.0f;
                        out[4 + c][i] = nS[c];
                        out[7 + c][i] = aS[c];
                    }
                }
            }
            // Outputs: a full group's RGBA as one register transpose and its Z in vectors
            // (1 / key or -key in double, rounded once: the scalar loop's bits; a key is
            // never NaN, so times -1 is the negation), the rest
            // per pixel without branches in the loops (the null targets decided once).
            if (full) {
                storeInterleaved4(rgbaOut + row * 4, vfloatx::load(out[0]), vfloatx::load(out[1]),
                                  vfloatx::load(out[2]), vfloatx::load(out[3]), nonTemporal);
                const vdoublex key = vdoublex::loadu(keyBuf);
                const vfloatx z = f.perspective ? toFloat(vdoublex(1.0) / key) : toFloat(key * vdoublex(-1.0));
                storeTarget(zOut + row, select(covered, z, inf), nonTemporal);
                if (normalOut)
                    storeInterleaved3(normalOut + row * 3, vfloatx::load(out[4]), vfloatx::load(out[5]),
                                      vfloatx::load(out[6]));
                if (albedoOut)
                    storeInterleaved3(albedoOut + row * 3, vfloatx::load(out[7]), vfloatx::load(out[8]),
                                      vfloatx::load(out[9]));
                continue;
            }
            for (int i = 0; i < n; ++i)
                for (int c = 0; c < 4; ++c) rgbaOut[(row + size_t(i)) * 4 + size_t(c)] = out[c][i];
            for (int i = 0; i < n; ++i) {
                const size_t p = row + size_t(i);
                const double key = keyBuf[i];
                zOut[p] = instBuf[i] == -1 ? __builtin_inff() : float(f.perspective ? 1.0 / key : -key);
            }
            if (normalOut)
                for (int i = 0; i < n; ++i)
                    for (int c = 0; c < 3; ++c) normalOut[(row + size_t(i)) * 3 + size_t(c)] = out[4 + c][i];
            if (albedoOut)
                for (int i = 0; i < n; ++i)
                    for (int c = 0; c < 3; ++c) albedoOut[(row + size_t(i)) * 3 + size_t(c)] = out[7 + c][i];
        }
    }
}

// The specialisation this frame's streams call for.
void shadeBinSpecialised(const ShadeBinJob& job) {
    const ShadeFrame& f = *job.frame;
    switch ((f.anyColors ? 1 : 0) | (f.anyNormals ? 2 : 0)) {
        case 0: return shadeBinT<false, false>(job);
        case 1: return shadeBinT<true, false>(job);
        case 2: return shadeBinT<false, true>(job);
        default: return shadeBinT<true, true>(job);
    }
}

}  // namespace

void shadeBin(const ShadeBinJob& job) {
    shadeBinSpecialised(job);
    simd::streamFence();  // the streamed RGBA and Z, ordered before the bin is handed back
}

}  // namespace tessera::TESSERA_ISA_NS
