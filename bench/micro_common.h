// SPDX-License-Identifier: Apache-2.0
//
// micro_common.h — shared by the per-stage micro-benchmarks (setup, binner, raster, shade):
// the triangle size classes and their fixed-seed generator, the front end's setup path,
// the ISAs to run, the run context (CPU model, ISA, threads) and the `--threads=N` flag.
// Header only and not a *_bench.cpp, so CMake does not turn it into an executable.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <glm/glm.hpp>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "core/kernels.h"
#include "core/snap.h"
#include "core/triangle_setup.h"
#include "simd/cpu_features.h"

namespace tessera::bench {

/// A triangle size class. `areaPx` is the window-space area in pixels; slivers and full-bin
/// triangles have their own shapes (see makeClipTriangles).
enum class Shape { Random, Sliver, FullBin };
struct TriangleClass {
    const char* name;
    double areaPx;
    Shape shape;
};

inline constexpr TriangleClass kTiny{"tiny", 1.0, Shape::Random};
inline constexpr TriangleClass kSmall{"small", 10.0, Shape::Random};
inline constexpr TriangleClass kMedium{"medium", 100.0, Shape::Random};
inline constexpr TriangleClass kLarge{"large", 1000.0, Shape::Random};
// One pixel high and a bin long: every tile it touches is partial, most of its box is empty.
inline constexpr TriangleClass kSliver{"sliver", 0.0, Shape::Sliver};
// Contains the whole bin: every tile is trivially accepted, so this is the depth-test and
// write rate with no coverage work.
inline constexpr TriangleClass kFullBin{"full-bin", 0.0, Shape::FullBin};

/// Clip-space vertices as stage 1 leaves them: (x, y, Z, w) with Z = w (perspective).
struct ClipTriangle {
    glm::vec4 c[3];
};

/// `count` triangles of class `cls` in a width x height window, centres uniform over
/// `region` (pixels), random orientation and winding, each vertex at a random depth w in
/// [1, 8] so that the depth test both passes and fails. Fixed seed: every run and every ISA
/// sees the same set.
inline std::vector<ClipTriangle> makeClipTriangles(const TriangleClass& cls, size_t count, int width,
                                                   int height, const RectPx& region, int binSize,
                                                   uint32_t seed = 20240601u) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double kPi = 3.14159265358979323846;
    auto toClip = [&](double x, double y) {
        const double w = 1.0 + 7.0 * unit(rng);
        const double ndcX = 2.0 * x / width - 1.0, ndcY = 1.0 - 2.0 * y / height;
        return glm::vec4(float(ndcX * w), float(ndcY * w), float(w), float(w));
    };
    std::vector<ClipTriangle> out;
    out.reserve(count);
    while (out.size() < count) {
        const double cx = region.x0 + unit(rng) * (region.x1 - region.x0);
        const double cy = region.y0 + unit(rng) * (region.y1 - region.y0);
        const double theta = 2.0 * kPi * unit(rng);
        glm::dvec2 p[3];
        if (cls.shape == Shape::FullBin) {
            // Equilateral with circumradius 3 bins: its inradius (1.5 bins) exceeds the half
            // diagonal of a bin (0.71 bins), so it covers any bin its centre lies in.
            const double r = 3.0 * binSize;
            for (int k = 0; k < 3; ++k)
                p[k] = {cx + r * std::cos(theta + 2.0 * kPi * k / 3.0), cy + r * std::sin(theta + 2.0 * kPi * k / 3.0)};
        } else if (cls.shape == Shape::Sliver) {
            const glm::dvec2 d(std::cos(theta), std::sin(theta)), n(-d.y, d.x);
            const double len = binSize;
            p[0] = glm::dvec2(cx, cy) - 0.5 * len * d;
            p[1] = glm::dvec2(cx, cy) + 0.5 * len * d;
            p[2] = glm::dvec2(cx, cy) + (unit(rng) - 0.5) * len * d + 1.0 * n;
        } else {
            // Roughly equilateral, jittered in angle and radius, then scaled to the exact area.
            for (int k = 0; k < 3; ++k) {
                const double a = theta + 2.0 * kPi * k / 3.0 + (unit(rng) - 0.5);
                const double r = 0.6 + 0.8 * unit(rng);
                p[k] = {r * std::cos(a), r * std::sin(a)};
            }
            const double area = 0.5 * std::fabs((p[1].x - p[0].x) * (p[2].y - p[0].y) -
                                                (p[1].y - p[0].y) * (p[2].x - p[0].x));
            if (area < 0.05) continue;  // too thin to scale to a meaningful shape
            const double s = std::sqrt(cls.areaPx / area);
            for (glm::dvec2& q : p) q = glm::dvec2(cx, cy) + s * q;
        }
        if (unit(rng) < 0.5) std::swap(p[1], p[2]);  // both windings, as a mesh has
        ClipTriangle t;
        for (int k = 0; k < 3; ++k) t.c[k] = toClip(p[k].x, p[k].y);
        out.push_back(t);
    }
    return out;
}

/// Stage 1's per-vertex snap of one triangle (false when a vertex cannot be snapped).
inline bool snapTriangle(const ClipTriangle& t, int width, int height, SubpixelXY s[3]) {
    for (int k = 0; k < 3; ++k)
        if (!snapToSubpixel(clipToWindow(t.c[k].x, t.c[k].y, t.c[k].w, width, height), s[k])) return false;
    return true;
}

/// The front end's common (unclipped) path for one triangle, in its order: edges and box
/// first, so that a triangle covering no pixel centre costs no depth-plane solve, then the
/// depth plane and its key bounds (core/front_end.cpp).
inline bool setupLikeFrontEnd(const ClipTriangle& t, const SubpixelXY s[3], int width, int height,
                              uint32_t primId, SetupTriangle& out) {
    if (!setupSnappedTriangle(s, DepthPlane{}, width, height, 0, primId, out)) return false;
    DepthPlane depth;
    if (!depthPlaneOf(t.c[0], t.c[1], t.c[2], width, height, true, depth)) return false;
    const double k0 = depthKeyOf(t.c[0], true), k1 = depthKeyOf(t.c[1], true), k2 = depthKeyOf(t.c[2], true);
    depth.keyMin = std::min({k0, k1, k2});
    depth.keyMax = std::max({k0, k1, k2});
    setDepthPlane(out, depth);
    return true;
}

/// Sets up every triangle that survives (what raster and binning benches consume).
inline std::vector<SetupTriangle> setupAll(const std::vector<ClipTriangle>& tris, int width, int height) {
    std::vector<SetupTriangle> out;
    out.reserve(tris.size());
    for (size_t i = 0; i < tris.size(); ++i) {
        SubpixelXY s[3];
        SetupTriangle st;
        if (snapTriangle(tris[i], width, height, s) && setupLikeFrontEnd(tris[i], s, width, height, uint32_t(i), st))
            out.push_back(st);
    }
    return out;
}

/// The ISAs with a kernel table that this CPU runs: supported, compiled, and actually
/// handed out by the dispatcher (which never goes above either).
inline std::vector<Isa> runnableIsas() {
    std::vector<Isa> out;
    const std::vector<Isa> compiled = compiledIsas();
    for (Isa isa : supportedIsas())
        if (std::find(compiled.begin(), compiled.end(), isa) != compiled.end() && selectKernels(isa).isa == isa)
            out.push_back(isa);
    return out;
}

/// Options of every micro bench beyond Google Benchmark's own flags.
struct Options {
    int threads = 1;  // oneTBB cap; 0 = all cores
};

/// Call after benchmark::Initialize: takes `--threads=N` out of argv, so that
/// ReportUnrecognizedArguments still catches typos. One thread by default: the stages are
/// per-core kernels, and a single thread is also what stays comparable on a loaded machine.
inline Options parseOptions(int& argc, char** argv) {
    Options o;
    int kept = 1;
    for (int i = 1; i < argc; ++i) {
        if (std::strncmp(argv[i], "--threads=", 10) == 0)
            o.threads = std::max(0, std::atoi(argv[i] + 10));
        else
            argv[kept++] = argv[i];
    }
    argc = kept;
    return o;
}

/// The thread cap for the whole run (null for all cores), and the run context lines that
/// Google Benchmark prints above the table and stores in its JSON.
inline std::unique_ptr<tbb::global_control> applyOptions(const Options& o, int binSize) {
    std::unique_ptr<tbb::global_control> cap;
    if (o.threads > 0)
        cap = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(o.threads));
    std::string isas;
    for (Isa isa : runnableIsas()) isas += std::string(isas.empty() ? "" : ",") + isaName(isa);
    benchmark::AddCustomContext("cpu", cpuModelName());
    benchmark::AddCustomContext("isa", std::string(isaName(selectKernels().isa)) + " (runs: " + isas + ")");
    benchmark::AddCustomContext(
        "threads", o.threads > 0 ? std::to_string(o.threads)
                                 : "all (" + std::to_string(tbb::info::default_concurrency()) + ")");
    benchmark::AddCustomContext("bin_size", std::to_string(binSize));
    return cap;
}

/// What every micro bench's main() starts with: Google Benchmark's flags, then ours, then
/// the thread cap and the run context (plus a "frame" line when `frame` is given). Empty
/// when argv holds an unknown flag (Google Benchmark has said which); the cap lives as long
/// as the returned value.
struct Run {
    Options options;
    std::unique_ptr<tbb::global_control> cap;
};
inline std::optional<Run> initialize(int& argc, char** argv, int binSize, const std::string& frame = {}) {
    benchmark::Initialize(&argc, argv);
    Run run;
    run.options = parseOptions(argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return std::nullopt;
    run.cap = applyOptions(run.options, binSize);
    if (!frame.empty()) benchmark::AddCustomContext("frame", frame);
    return run;
}

/// One thread: CPU time, which a loaded machine disturbs least. Several: the pool's
/// workers do the work, so only wall-clock time measures it.
inline void applyTiming(benchmark::internal::Benchmark* b, const Options& o) {
    if (o.threads != 1) b->UseRealTime();
}

/// Registers `<stage>/<isa>/<scene>` for every ISA this CPU runs and every builtin scene
/// name, in milliseconds, timed as applyTiming says; `fn(state, kernels, scene)` runs it.
template <class Fn>
inline void registerPerIsaAndScene(const std::string& stage, const std::vector<std::string>& scenes,
                                   const Options& o, Fn fn) {
    for (Isa isa : runnableIsas()) {
        const KernelTable& kernels = selectKernels(isa);
        for (const std::string& scene : scenes) {
            auto* b = benchmark::RegisterBenchmark((stage + "/" + isaName(isa) + "/" + scene).c_str(),
                                                   [&kernels, scene, fn](benchmark::State& s) { fn(s, kernels, scene); });
            applyTiming(b->Unit(benchmark::kMillisecond), o);
        }
    }
}

/// A per-second counter of `perIteration` things (items, pixels).
inline benchmark::Counter rate(const benchmark::State& state, double perIteration) {
    return benchmark::Counter(perIteration * double(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace tessera::bench
