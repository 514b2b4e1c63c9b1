// SPDX-License-Identifier: Apache-2.0
//
// agreement.cpp — the Agreement analysis of agreement.h: classification of every pixel,
// the edge-distance and equal-Z ambiguity rules on the unsnapped (clipped) triangles, the
// 8-neighbour rule for files, the text/JSON report, the diff image, and runValidation().
#include "tools/agreement.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>


#include "core/barycentrics.h"
#include "core/clip.h"
#include "core/scheduler.h"
#include "core/snap.h"
#include "tools/embree_visibility.h"

namespace tessera::tools {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The three float clip-space vertices of a triangle, or false when the ids name none.
bool triangleVertices(const scene::Scene& scene, const FrameGeometry& g, uint32_t instId,
                      uint32_t primId, glm::vec4 c[3]) {
    if (instId >= g.drawOfInstance.size() || g.drawOfInstance[instId] == kNoId) return false;
    const uint32_t d = g.drawOfInstance[instId];
    const scene::Primitive& prim = scene.primitives[scene.draws[d].primitive];
    if (size_t(primId) * 3 + 2 >= prim.indices.size()) return false;
    const std::span<const glm::vec4> clip = g.posClip[d];
    for (int k = 0; k < 3; ++k) {
        const uint32_t v = prim.indices[size_t(primId) * 3 + size_t(k)];
        if (v >= clip.size()) return false;
        c[k] = clip[v];
    }
    return true;
}

// Distance from p to segment ab, all in double window coordinates.
double segmentDistance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
    const glm::dvec2 ab = b - a, ap = p - a;
    const double len2 = glm::dot(ab, ab);
    const double t = len2 > 0.0 ? std::clamp(glm::dot(ap, ab) / len2, 0.0, 1.0) : 0.0;
    return glm::length(ap - t * ab);
}

double maxAbs(glm::dvec2 v) { return std::max(std::fabs(v.x), std::fabs(v.y)); }

// Window position of the surface point with barycentrics uv, in double: clip space is an
// affine image of the triangle, so the point is the same combination of clip vertices.
glm::dvec2 windowOf(const glm::vec4 c[3], glm::dvec2 uv, int W, int H) {
    const glm::dvec4 p = (1.0 - uv.x - uv.y) * glm::dvec4(c[0]) + uv.x * glm::dvec4(c[1]) + uv.y * glm::dvec4(c[2]);
    return {(p.x / p.w + 1.0) / 2.0 * W, (1.0 - p.y / p.w) / 2.0 * H};
}

// How far apart on screen two (u, v) of one triangle put the surface point. A (u, v)
// difference alone is ill-conditioned where the triangle is tiny on screen or seen at a
// grazing angle (both sides' float rounding is magnified there); its image on screen is not.
double uvDistancePx(const glm::vec4 c[3], glm::dvec2 a, glm::dvec2 b, int W, int H) {
    const double d = glm::length(windowOf(c, a, W, H) - windowOf(c, b, W, H));
    return d == d ? d : 0.0;  // an edge-on triangle (w = 0 combination) has no image
}

bool sameBits(const float* a, const float* b) { return std::memcmp(a, b, 4 * sizeof(float)) == 0; }

// Per-row partial results, merged in row order so that samples come out deterministic.
struct RowResult {
    AgreementReport part;
};

void merge(AgreementReport& into, const AgreementReport& r) {
    into.agree += r.agree;
    into.agreeCovered += r.agreeCovered;
    into.coveredEither += r.coveredEither;
    into.coverageOnly += r.coverageOnly;
    into.differentTriangle += r.differentTriangle;
    into.ambiguousCoverageOnly += r.ambiguousCoverageOnly;
    into.ambiguousDifferent += r.ambiguousDifferent;
    into.unexplained += r.unexplained;
    into.unexplainedCoverageOnly += r.unexplainedCoverageOnly;
    into.unexplainedDifferent += r.unexplainedDifferent;
    into.ambiguousByDepthOnly += r.ambiguousByDepthOnly;
    into.colourMismatches += r.colourMismatches;
    into.maxDepthRelError = std::max(into.maxDepthRelError, r.maxDepthRelError);
    if (r.maxUvError >= 0.0) into.maxUvError = std::max(into.maxUvError, r.maxUvError);
    if (r.maxUvErrorPx >= 0.0) into.maxUvErrorPx = std::max(into.maxUvErrorPx, r.maxUvErrorPx);
    into.maxColourAbsDiff = std::max(into.maxColourAbsDiff, r.maxColourAbsDiff);
    into.maxColourRelDiff = std::max(into.maxColourRelDiff, r.maxColourRelDiff);
    for (const MismatchSample& s : r.samples)
        if (into.samples.size() < AgreementReport::kMaxSamples) into.samples.push_back(s);
}

void finish(AgreementReport& r) {
    r.agreementOfCovered = r.coveredEither ? double(r.agreeCovered) / double(r.coveredEither) : 1.0;
}

// Colour of an agreeing pixel: bit identity, plus how large any difference is.
void compareColour(const float* a, const float* b, AgreementReport& r, bool& differs) {
    differs = !sameBits(a, b);
    if (!differs) return;
    ++r.colourMismatches;
    for (int k = 0; k < 4; ++k) {
        const double d = std::fabs(double(a[k]) - double(b[k]));
        const double m = std::max(std::fabs(double(a[k])), std::fabs(double(b[k])));
        if (d == d) {  // NaN never reaches a colour (contract); ignore if it does
            r.maxColourAbsDiff = std::max(r.maxColourAbsDiff, d);
            if (m > 0.0) r.maxColourRelDiff = std::max(r.maxColourRelDiff, d / m);
        }
    }
}

double depthRelError(float za, float zb) {
    if (!std::isfinite(za) || !std::isfinite(zb)) return za == zb ? 0.0 : kInf;
    const double d = std::fabs(double(za) - double(zb));
    return zb != 0.0f ? d / std::fabs(double(zb)) : d;
}

std::string fmtPercent(uint64_t n, uint64_t of) {
    char t[32];
    std::snprintf(t, sizeof t, "%.4f%%", of ? 100.0 * double(n) / double(of) : 100.0);
    return t;
}

std::string fmtG(double v) {
    char t[32];
    std::snprintf(t, sizeof t, "%.3g", v);
    return t;
}

std::string idText(uint32_t inst, uint32_t prim) {
    if (inst == kNoId) return "background";
    return "(" + std::to_string(inst) + ", " + std::to_string(prim) + ")";
}

}  // namespace

bool edgeDistance(const scene::Scene& scene, const FrameGeometry& g, uint32_t instId,
                  uint32_t primId, int x, int y, double& distancePx, bool& near) {
    distancePx = kInf;
    near = false;
    glm::vec4 c[3];
    if (!triangleVertices(scene, g, instId, primId, c)) return false;
    const int W = g.camera.width, H = g.camera.height;
    // The polygon raster sets up: the triangle itself, or its clipped part (clip.h).
    const ClipPlanes planes = makeClipPlanes(g.camera.znear, g.camera.infiniteFar() ? 0.0 : g.camera.zfar, W, H);
    ClipPolygon poly;
    const ClipResult cr = clipTriangle(c[0], c[1], c[2], planes, poly);
    if (cr == ClipResult::Outside) return false;
    if (cr == ClipResult::Inside) {
        poly.count = 3;
        for (int k = 0; k < 3; ++k) poly.v[k] = c[k];
    }
    // Unsnapped float window coordinates, exactly as setup computes them before snapping.
    glm::dvec2 w[kMaxClipVertices];
    for (int k = 0; k < poly.count; ++k) {
        const WindowXY p = clipToWindow(poly.v[k].x, poly.v[k].y, poly.v[k].w, W, H);
        w[k] = {double(p.x), double(p.y)};
    }
    const glm::dvec2 centre(double(x) + 0.5, double(y) + 0.5);
    for (int k = 0; k < poly.count; ++k) {
        const glm::dvec2 a = w[k], b = w[(k + 1) % poly.count];
        const double d = segmentDistance(centre, a, b);
        const double eps = kEdgeEpsilonPx + kEdgeEpsilonRel * std::max({maxAbs(centre), maxAbs(a), maxAbs(b)});
        if (d <= eps) near = true;
        distancePx = std::min(distancePx, d);
    }
    return true;
}

double triangleDepthAt(const scene::Scene& scene, const FrameGeometry& g, uint32_t instId,
                       uint32_t primId, int x, int y) {
    glm::vec4 c[3];
    if (!triangleVertices(scene, g, instId, primId, c)) return kNaN;
    glm::dvec2 uv;
    if (!solveBarycentrics(c[0], c[1], c[2], pixelCentreNdc(x, y, g.camera.width, g.camera.height), uv))
        return kNaN;
    // Clip z is the view depth Z (camera.h), and clip space is affine in the surface.
    return (1.0 - uv.x - uv.y) * double(c[0].z) + uv.x * double(c[1].z) + uv.y * double(c[2].z);
}

AgreementReport analyseFrames(const GeometryFrames& f, std::vector<PixelClass>* classes) {
    const scene::Scene& scene = *f.scene;
    const FrameGeometry& g = *f.geometry;
    const VisibilityBuffer& va = *f.vbA;
    const VisibilityBuffer& vb = *f.vbB;
    const FrameTargets& ta = *f.targetsA;
    const FrameTargets& tb = *f.targetsB;
    const int W = va.width, H = va.height;
    if (vb.width != W || vb.height != H || ta.width != W || ta.height != H || tb.width != W ||
        tb.height != H || g.camera.width != W || g.camera.height != H)
        throw std::invalid_argument("analyseFrames: frames and camera differ in size");
    const bool withUv = f.uvB && f.uvB->size() == size_t(W) * size_t(H);
    if (classes) classes->assign(size_t(W) * size_t(H), PixelClass::Background);

    std::vector<RowResult> rows(size_t(std::max(H, 0)));
    parallelFor(0, size_t(std::max(H, 0)), [&](size_t yIndex) {
        const int y = int(yIndex);
        AgreementReport& r = rows[size_t(y)].part;
        if (withUv) r.maxUvError = r.maxUvErrorPx = 0.0;
        for (int x = 0; x < W; ++x) {
            const size_t i = va.index(x, y);
            const uint32_t ia = va.instId[i], pa = va.primId[i], ib = vb.instId[i], pb = vb.primId[i];
            const bool ca = ia != kNoId, cb = ib != kNoId;
            PixelClass cls = PixelClass::Background;
            if (ca || cb) ++r.coveredEither;
            if (ia == ib && pa == pb) {
                ++r.agree;
                bool colourDiffers = false;
                compareColour(&ta.rgba[i * 4], &tb.rgba[i * 4], r, colourDiffers);
                if (ca) {
                    ++r.agreeCovered;
                    cls = PixelClass::Agree;
                    r.maxDepthRelError = std::max(r.maxDepthRelError, depthRelError(ta.z[i], tb.z[i]));
                    if (withUv) {
                        glm::vec4 c[3];
                        if (triangleVertices(scene, g, ia, pa, c)) {
                            const glm::dvec2 uv = barycentricsAt(c[0], c[1], c[2], pixelCentreNdc(x, y, W, H));
                            const glm::vec2 e = (*f.uvB)[i];
                            r.maxUvError = std::max({r.maxUvError, std::fabs(uv.x - double(e.x)),
                                                     std::fabs(uv.y - double(e.y))});
                            r.maxUvErrorPx = std::max(r.maxUvErrorPx, uvDistancePx(c, uv, glm::dvec2(e), W, H));
                        }
                    }
                }
                if (colourDiffers) cls = PixelClass::ColourMismatch;
                if (classes) (*classes)[i] = cls;
                continue;
            }

            // A mismatch: is the centre near an edge of either triangle (before snapping),
            // or do the two triangles have the same Z here?
            double distA = kInf, distB = kInf;
            bool nearA = false, nearB = false;
            if (ca) edgeDistance(scene, g, ia, pa, x, y, distA, nearA);
            if (cb) edgeDistance(scene, g, ib, pb, x, y, distB, nearB);
            const bool nearEdge = nearA || nearB;
            const bool coverageOnly = ca != cb;
            double zTriA = kNaN, zTriB = kNaN;
            bool sameZ = false;
            if (!coverageOnly) {
                zTriA = triangleDepthAt(scene, g, ia, pa, x, y);
                zTriB = triangleDepthAt(scene, g, ib, pb, x, y);
                sameZ = std::fabs(zTriA - zTriB) <= kDepthEpsilonRel * std::max(std::fabs(zTriA), std::fabs(zTriB));
            }
            const bool ambiguous = nearEdge || sameZ;
            if (sameZ && !nearEdge) ++r.ambiguousByDepthOnly;
            if (coverageOnly) {
                ++r.coverageOnly;
                if (ambiguous) ++r.ambiguousCoverageOnly;
                else ++r.unexplainedCoverageOnly;
                cls = ambiguous ? PixelClass::AmbiguousCoverageOnly : PixelClass::UnexplainedCoverageOnly;
            } else {
                ++r.differentTriangle;
                if (ambiguous) ++r.ambiguousDifferent;
                else ++r.unexplainedDifferent;
                cls = ambiguous ? PixelClass::AmbiguousDifferent : PixelClass::UnexplainedDifferent;
            }
            if (!ambiguous) {
                ++r.unexplained;
                if (r.samples.size() < AgreementReport::kMaxSamples) {
                    MismatchSample s;
                    s.x = x;
                    s.y = y;
                    s.instA = ia;
                    s.primA = pa;
                    s.instB = ib;
                    s.primB = pb;
                    s.zA = ta.z[i];
                    s.zB = tb.z[i];
                    s.zTriA = zTriA;
                    s.zTriB = zTriB;
                    s.edgeDistancePx = std::min(distA, distB);
                    if (coverageOnly)
                        s.reason = std::string(ca ? "only A" : "only B") +
                                   " covers the centre, which is not near that triangle's edges";
                    else
                        s.reason = "different triangles, centre not near an edge, Z differ by " +
                                   fmtG(std::fabs(zTriA - zTriB) / std::max(std::fabs(zTriA), std::fabs(zTriB))) +
                                   " relative";
                    r.samples.push_back(s);
                }
            }
            if (classes) (*classes)[i] = cls;
        }
    });

    AgreementReport report;
    report.mode = "geometry";
    report.width = W;
    report.height = H;
    report.pixels = uint64_t(W) * uint64_t(H);
    for (const RowResult& row : rows) merge(report, row.part);
    finish(report);
    return report;
}

AgreementReport analyseImages(const scene::ExrImage& a, const scene::ExrImage& b,
                              std::vector<PixelClass>* classes) {
    const int W = a.width, H = a.height;
    if (b.width != W || b.height != H)
        throw std::invalid_argument("the images differ in size: " + std::to_string(W) + "x" +
                                    std::to_string(H) + " and " + std::to_string(b.width) + "x" +
                                    std::to_string(b.height));
    const size_t n = size_t(W) * size_t(H);
    if (a.instId.size() != n || a.primId.size() != n || b.instId.size() != n || b.primId.size() != n ||
        a.rgba.size() != 4 * n || b.rgba.size() != 4 * n || a.z.size() != n || b.z.size() != n)
        throw std::invalid_argument("an image lacks a required channel");
    if (classes) classes->assign(n, PixelClass::Background);

    // conventions.md: without geometry, ambiguous when either image has another id among
    // the pixel's 8 neighbours.
    auto otherIdNearby = [&](const scene::ExrImage& img, int x, int y) {
        const size_t i = size_t(y) * size_t(W) + size_t(x);
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int nx = x + dx, ny = y + dy;
                if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
                const size_t j = size_t(ny) * size_t(W) + size_t(nx);
                if (img.instId[j] != img.instId[i] || img.primId[j] != img.primId[i]) return true;
            }
        return false;
    };

    std::vector<RowResult> rows(size_t(std::max(H, 0)));
    parallelFor(0, size_t(std::max(H, 0)), [&](size_t yIndex) {
        const int y = int(yIndex);
        AgreementReport& r = rows[size_t(y)].part;
        for (int x = 0; x < W; ++x) {
            const size_t i = size_t(y) * size_t(W) + size_t(x);
            const uint32_t ia = a.instId[i], pa = a.primId[i], ib = b.instId[i], pb = b.primId[i];
            const bool ca = ia != kNoId, cb = ib != kNoId;
            PixelClass cls = PixelClass::Background;
            if (ca || cb) ++r.coveredEither;
            if (ia == ib && pa == pb) {
                ++r.agree;
                bool colourDiffers = false;
                compareColour(&a.rgba[i * 4], &b.rgba[i * 4], r, colourDiffers);
                if (ca) {
                    ++r.agreeCovered;
                    cls = PixelClass::Agree;
                    r.maxDepthRelError = std::max(r.maxDepthRelError, depthRelError(a.z[i], b.z[i]));
                }
                if (colourDiffers) cls = PixelClass::ColourMismatch;
                if (classes) (*classes)[i] = cls;
                continue;
            }
            const bool ambiguous = otherIdNearby(a, x, y) || otherIdNearby(b, x, y);
            const bool coverageOnly = ca != cb;
            if (coverageOnly) {
                ++r.coverageOnly;
                if (ambiguous) ++r.ambiguousCoverageOnly;
                else ++r.unexplainedCoverageOnly;
                cls = ambiguous ? PixelClass::AmbiguousCoverageOnly : PixelClass::UnexplainedCoverageOnly;
            } else {
                ++r.differentTriangle;
                if (ambiguous) ++r.ambiguousDifferent;
                else ++r.unexplainedDifferent;
                cls = ambiguous ? PixelClass::AmbiguousDifferent : PixelClass::UnexplainedDifferent;
            }
            if (!ambiguous) {
                ++r.unexplained;
                if (r.samples.size() < AgreementReport::kMaxSamples) {
                    MismatchSample s;
                    s.x = x;
                    s.y = y;
                    s.instA = ia;
                    s.primA = pa;
                    s.instB = ib;
                    s.primB = pb;
                    s.zA = a.z[i];
                    s.zB = b.z[i];
                    s.zTriA = s.zTriB = kNaN;
                    s.edgeDistancePx = kNaN;
                    s.reason = "no other id among the 8 neighbours in either image";
                    r.samples.push_back(s);
                }
            }
            if (classes) (*classes)[i] = cls;
        }
    });

    AgreementReport report;
    report.mode = "files";
    report.width = W;
    report.height = H;
    report.pixels = n;
    for (const RowResult& row : rows) merge(report, row.part);
    finish(report);
    return report;
}

std::string AgreementReport::toText() const {
    std::string s;
    auto line = [&](const std::string& label, const std::string& value) {
        s += label;
        s.append(label.size() < 34 ? 34 - label.size() : 1, ' ');
        s += value + "\n";
    };
    line("pixels compared", std::to_string(pixels) + " (" + std::to_string(width) + "x" +
                                std::to_string(height) + ", " + mode + " mode)");
    line("agreeing (instId, primId)", std::to_string(agree) + " (" + fmtPercent(agree, pixels) + ")");
    line("covered by either", std::to_string(coveredEither) + ", agreeing " +
                                  std::to_string(agreeCovered) + " = " +
                                  fmtPercent(agreeCovered, coveredEither) + " of covered");
    line("coverage-only mismatches", std::to_string(coverageOnly) + " (ambiguous " +
                                         std::to_string(ambiguousCoverageOnly) + ", unexplained " +
                                         std::to_string(unexplainedCoverageOnly) + ")");
    line("different-triangle mismatches", std::to_string(differentTriangle) + " (ambiguous " +
                                              std::to_string(ambiguousDifferent) +
                                              (mode == "geometry" ? ", of them by equal Z only " +
                                                                        std::to_string(ambiguousByDepthOnly)
                                                                  : std::string()) +
                                              ", unexplained " + std::to_string(unexplainedDifferent) + ")");
    line("unexplained mismatches", std::to_string(unexplained));
    line("max depth error (agreeing)", fmtG(maxDepthRelError) + " relative");
    if (maxUvError >= 0.0)
        line("max uv error (shared vs Embree)", fmtG(maxUvError) + " (on screen " + fmtG(maxUvErrorPx) + " px)");
    if (colourMismatches == 0)
        line("colour on agreeing pixels", "bit-identical");
    else
        line("colour on agreeing pixels", std::to_string(colourMismatches) + " pixels differ (max abs " +
                                              fmtG(maxColourAbsDiff) + ", max rel " +
                                              fmtG(maxColourRelDiff) + ")");
    for (const MismatchSample& m : samples) {
        s += "  unexplained at (" + std::to_string(m.x) + ", " + std::to_string(m.y) + "): A " +
             idText(m.instA, m.primA) + " Z " + fmtG(m.zA) + ", B " + idText(m.instB, m.primB) + " Z " +
             fmtG(m.zB);
        if (mode == "geometry") s += ", nearest edge " + fmtG(m.edgeDistancePx) + " px";
        s += ": " + m.reason + "\n";
    }
    return s;
}

nlohmann::json AgreementReport::toJson() const {
    // JSON has no infinity or NaN: such values become null.
    auto num = [](double v) -> nlohmann::json { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    auto id = [](uint32_t v) -> nlohmann::json { return v == kNoId ? nlohmann::json() : nlohmann::json(v); };
    nlohmann::json j;
    j["mode"] = mode;
    j["width"] = width;
    j["height"] = height;
    j["pixels"] = pixels;
    j["agree"] = agree;
    j["agreeCovered"] = agreeCovered;
    j["coveredEither"] = coveredEither;
    j["coverageOnly"] = coverageOnly;
    j["differentTriangle"] = differentTriangle;
    j["ambiguousCoverageOnly"] = ambiguousCoverageOnly;
    j["ambiguousDifferent"] = ambiguousDifferent;
    j["ambiguous"] = ambiguousCoverageOnly + ambiguousDifferent;
    j["unexplained"] = unexplained;
    j["unexplainedCoverageOnly"] = unexplainedCoverageOnly;
    j["unexplainedDifferent"] = unexplainedDifferent;
    if (mode == "geometry") j["ambiguousByDepthOnly"] = ambiguousByDepthOnly;
    j["maxDepthRelError"] = num(maxDepthRelError);
    j["maxUvError"] = maxUvError >= 0.0 ? num(maxUvError) : nlohmann::json();
    j["maxUvErrorPx"] = maxUvErrorPx >= 0.0 ? num(maxUvErrorPx) : nlohmann::json();
    j["colourMismatches"] = colourMismatches;
    j["maxColourAbsDiff"] = num(maxColourAbsDiff);
    j["maxColourRelDiff"] = num(maxColourRelDiff);
    j["agreementOfCovered"] = agreementOfCovered;
    nlohmann::json list = nlohmann::json::array();
    for (const MismatchSample& m : samples)
        list.push_back({{"x", m.x}, {"y", m.y}, {"instA", id(m.instA)}, {"primA", id(m.primA)},
                        {"instB", id(m.instB)}, {"primB", id(m.primB)}, {"zA", num(m.zA)},
                        {"zB", num(m.zB)}, {"zTriA", num(m.zTriA)}, {"zTriB", num(m.zTriB)},
                        {"edgeDistancePx", num(m.edgeDistancePx)}, {"reason", m.reason}});
    j["unexplainedSamples"] = list;
    return j;
}

std::vector<uint8_t> diffImage(const std::vector<PixelClass>& classes, const float* rgbaA,
                               int width, int height) {
    const size_t n = size_t(width) * size_t(height);
    std::vector<uint8_t> rgb(n * 3, 0);
    for (size_t i = 0; i < n && i < classes.size(); ++i) {
        uint8_t* p = &rgb[i * 3];
        switch (classes[i]) {
            case PixelClass::Background: break;
            case PixelClass::Agree: {
                // Dimmed so that the coloured mismatches stand out.
                const float* c = &rgbaA[i * 4];
                const float lum = 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
                p[0] = p[1] = p[2] = scene::encodeSrgb8(0.05f + 0.25f * std::clamp(lum, 0.0f, 1.0f));
                break;
            }
            case PixelClass::AmbiguousCoverageOnly:
            case PixelClass::AmbiguousDifferent: p[0] = 255; p[1] = 220; p[2] = 0; break;
            case PixelClass::UnexplainedCoverageOnly:
            case PixelClass::UnexplainedDifferent: p[0] = 255; p[1] = 0; p[2] = 0; break;
            case PixelClass::ColourMismatch: p[0] = 255; p[1] = 0; p[2] = 255; break;
        }
    }
    return rgb;
}

ValidationRun runValidation(const scene::Scene& scene, const CameraSetup& camera,
                            const RenderOptions& options) {
    ValidationRun run;
    // The Renderer caps its own stages; the cap here covers Embree's build and trace too.
    const ThreadCap cap(options.threads);
    Renderer renderer(scene, options);
    auto t0 = std::chrono::steady_clock::now();
    renderer.render(camera, run.vbRaster, run.targetsRaster);
    run.rasterMs = msSince(t0);
    run.geometry = renderer.geometry();  // the same vertices the reference must use

    {
        EmbreeReference reference(scene, run.geometry);
        run.embreeBuildMs = reference.buildMs();
        t0 = std::chrono::steady_clock::now();
        reference.trace(run.vbReference, &run.uvReference);
        run.embreeTraceMs = msSince(t0);
    }
    t0 = std::chrono::steady_clock::now();
    run.targetsReference.resize(camera.width, camera.height, options.normalLayer, options.albedoLayer);
    shadeFrame(scene, run.geometry, run.vbReference, run.targetsReference, options.binSize, renderer.isa(),
               options.shading);
    run.shadeMs = msSince(t0);

    t0 = std::chrono::steady_clock::now();
    GeometryFrames frames;
    frames.scene = &scene;
    frames.geometry = &run.geometry;
    frames.vbA = &run.vbRaster;
    frames.targetsA = &run.targetsRaster;
    frames.vbB = &run.vbReference;
    frames.targetsB = &run.targetsReference;
    frames.uvB = &run.uvReference;
    run.report = analyseFrames(frames, &run.classes);
    run.analyseMs = msSince(t0);
    return run;
}

}  // namespace tessera::tools
