// SPDX-License-Identifier: Apache-2.0
//
// peer_compare.cpp — `peer_compare [SCENE...]`: Tessera against its two peers in one run,
// on the same scenes, camera, resolution and thread count: Mesa's llvmpipe (a child
// process per scene, so that LP_NUM_THREADS applies) and the Embree ray-cast reference
// (BVH build reported apart). Prints one row per scene with the ratios and the issue's
// goals, the memory-bandwidth floor, and optionally JSON (bench/cost_growth.py reads it).
#include <emmintrin.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "bench/llvmpipe_peer.h"
#include "core/renderer.h"
#include "core/shade.h"
#include "simd/isa.h"
#include "tools/cli.h"
#include "tools/embree_visibility.h"

#ifndef TESSERA_SHARED_DIR
#define TESSERA_SHARED_DIR "../shared"
#endif

namespace tessera::bench {

namespace {

using Clock = std::chrono::steady_clock;

// The contract's frame targets per pixel: RGBA32F colour (16), Z (4), instId (4), primId (4).
inline constexpr double kTargetBytesPerPixel = 28.0;
// Goals of the issue: Tessera at most this fraction of each peer's frame time.
inline constexpr double kGoalVsLlvmpipe = 0.25;
inline constexpr double kGoalVsEmbree = 0.5;

constexpr const char* kUsage =
    "usage: peer_compare [SCENE...] [--width W --height H] [--threads N] [--frames N]\n"
    "                    [--json [OUT]] [--lp-threads K] [--no-llvmpipe] [--no-embree] [--no-check]\n"
    "                    [--isa scalar|sse41|avx2|avx512] [--bin-size N]\n"
    "                    [camera flags: --eye --target --up --yfov --znear --zfar --camera N]\n"
    "SCENE: a .gltf/.glb path or builtin:NAME (builtin:sphere:1000000, builtin:heightfield:4000000,\n"
    "builtin:cube, ...); default: the issue's shared scenes plus builtin:sphere:1000000 and\n"
    "builtin:heightfield:4000000.";

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double minOf(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }

std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
    return "unknown";
}

// The 1-minute load average: frame times on a shared machine mean little when it is high.
double loadAverage() {
    std::ifstream in("/proc/loadavg");
    double one = 0.0;
    in >> one;
    return one;
}

std::string selfExecutable() {
    std::error_code ec;
    const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) throw std::runtime_error("cannot resolve /proc/self/exe for the llvmpipe worker");
    return p.string();
}

std::string sceneLabel(const std::string& arg) {
    if (arg.rfind("builtin:", 0) == 0) return arg;
    return std::filesystem::path(arg).filename().string();
}

// --- The memory-bandwidth floor ---

struct BandwidthFloor {
    double bytes = 0.0;
    double memsetMs = 0.0, streamMs = 0.0;  // medians
    double floorMs() const { return std::min(memsetMs, streamMs); }
};

// Time to write a frame's targets once: a buffer of that size, already faulted in (the
// targets stay in memory between frames), written by the run's threads in 1 MiB chunks,
// once with memset and once with non-temporal stores; the faster median is the floor.
BandwidthFloor measureFloor(size_t bytes, int reps) {
    constexpr size_t kChunk = size_t(1) << 20;
    bytes = (bytes + 63) / 64 * 64;
    struct Free {
        void operator()(void* p) const { std::free(p); }
    };
    std::unique_ptr<char, Free> buffer(static_cast<char*>(std::aligned_alloc(64, bytes)));
    if (!buffer) throw std::bad_alloc();
    char* base = buffer.get();
    std::memset(base, 1, bytes);
    const size_t chunks = (bytes + kChunk - 1) / kChunk;
    auto timed = [&](auto&& writeChunk) {
        std::vector<double> ms;
        for (int r = 0; r < reps; ++r) {
            const auto t0 = Clock::now();
            tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
                const size_t begin = c * kChunk, end = std::min(bytes, begin + kChunk);
                writeChunk(base + begin, end - begin);
            });
            ms.push_back(msSince(t0));
        }
        return median(ms);
    };
    BandwidthFloor f;
    f.bytes = double(bytes);
    f.memsetMs = timed([](char* p, size_t n) { std::memset(p, 0, n); });
    f.streamMs = timed([](char* p, size_t n) {
        const __m128i zero = _mm_setzero_si128();
        for (size_t i = 0; i < n; i += 64) {
            _mm_stream_si128(reinterpret_cast<__m128i*>(p + i), zero);
            _mm_stream_si128(reinterpret_cast<__m128i*>(p + i + 16), zero);
            _mm_stream_si128(reinterpret_cast<__m128i*>(p + i + 32), zero);
            _mm_stream_si128(reinterpret_cast<__m128i*>(p + i + 48), zero);
        }
        _mm_sfence();
    });
    return f;
}

// --- Image agreement (a check that the peers drew the same picture, not a timing) ---

struct Agreement {
    double idsAgreePct = 0.0;     // pixels with the same (instId, primId), background included
    double colourOkPct = 0.0;     // of the covered agreeing pixels: |a - b| <= 1e-3 * max(1, |b|)
    double maxColourDiff = 0.0;   // over the covered agreeing pixels, absolute
};

Agreement compareImages(const VisibilityBuffer& vb, const FrameTargets& t, std::span<const uint32_t> instId,
                        std::span<const uint32_t> primId, std::span<const float> rgba) {
    Agreement a;
    const size_t n = vb.instId.size();
    if (n == 0 || instId.size() != n) return a;
    size_t same = 0, covered = 0, colourOk = 0;
    for (size_t i = 0; i < n; ++i) {
        if (vb.instId[i] != instId[i] || vb.primId[i] != primId[i]) continue;
        ++same;
        if (!vb.covered(i)) continue;
        ++covered;
        bool ok = true;
        for (int c = 0; c < 3; ++c) {
            const double ref = t.rgba[i * 4 + size_t(c)], got = rgba[i * 4 + size_t(c)];
            const double diff = std::abs(got - ref);
            a.maxColourDiff = std::max(a.maxColourDiff, diff);
            ok = ok && diff <= 1e-3 * std::max(1.0, std::abs(ref));
        }
        colourOk += ok ? 1 : 0;
    }
    a.idsAgreePct = 100.0 * double(same) / double(n);
    a.colourOkPct = covered ? 100.0 * double(colourOk) / double(covered) : 100.0;
    return a;
}

nlohmann::json agreementJson(const std::optional<Agreement>& a) {
    if (!a) return nullptr;
    return {{"ids_agree_pct", a->idsAgreePct},
            {"colour_ok_pct", a->colourOkPct},
            {"max_colour_diff", a->maxColourDiff}};
}

// --- Options ---

struct PeerOptions {
    tools::CommonOptions common;
    std::optional<int> lpThreads;  // --lp-threads K overrides lpNumThreadsFor(threads)
    bool llvmpipe = true, embree = true, check = true;
};

PeerOptions parseOptions(int argc, char** argv) {
    PeerOptions o;
    std::vector<char*> rest{argv[0]};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--lp-threads") {
            if (i + 1 >= argc) throw tools::UsageError("--lp-threads: missing value");
            char* end = nullptr;
            const long k = std::strtol(argv[++i], &end, 10);
            if (*end != '\0' || k < 0 || k > 1024)
                throw tools::UsageError("--lp-threads: expected an integer in 0..1024");
            o.lpThreads = int(k);
        } else if (a == "--no-llvmpipe") {
            o.llvmpipe = false;
        } else if (a == "--no-embree") {
            o.embree = false;
        } else if (a == "--no-check") {
            o.check = false;
        } else if (a == "--help" || a == "-h") {
            std::cout << kUsage << "\n";
            std::exit(0);
        } else {
            rest.push_back(argv[i]);
        }
    }
    o.common = tools::parseCommonOptions(int(rest.size()), rest.data(), 1);
    if (o.common.scenes.empty()) {
        const std::string shared = std::string(TESSERA_SHARED_DIR) + "/scenes/";
        o.common.scenes = {shared + "StanfordBunny/stanford-bunny.glb",
                           shared + "StanfordDragon/stanford-dragon.glb",
                           shared + "MetalRoughSpheresNoTextures/MetalRoughSpheresNoTextures.glb",
                           shared + "Box/Box.glb",
                           "builtin:sphere:1000000",
                           "builtin:heightfield:4000000"};
    }
    return o;
}

// --- One scene, three renderers ---

struct SceneRow {
    nlohmann::json json;
    std::string label;
    std::string isa;  // Tessera's kernels
    uint64_t triangles = 0;
    double tesseraMs = 0.0;
    std::optional<double> llvmpipeMs, embreeMs, embreeBuildMs;
    std::optional<Agreement> vsLlvmpipe, vsEmbree;
};

SceneRow runScene(const PeerOptions& o, const std::string& arg, int threads, int lpThreads,
                  const std::string& selfExe, std::string& glRenderer) {
    const int frames = o.common.frames;
    SceneRow row;
    row.label = sceneLabel(arg);
    const auto tLoad = Clock::now();
    // With the vertex order that Tessera's renderer of many frames walks (the same
    // images; its cost is in the load time).
    const scene::Scene scene = tools::loadSceneArgument(arg, takesSpatialOrder(o.common.render));
    const double loadMs = msSince(tLoad);
    const CameraSetup camera = tools::cameraFor(scene, o.common);
    row.triangles = scene.triangleCount();

    // Tessera: transform through shade, targets in memory, after one warm-up frame.
    RenderOptions ro = o.common.render;
    ro.threads = threads;
    if (o.common.isa) {
        ro.isa = parseIsa(*o.common.isa);
        if (!ro.isa) throw tools::UsageError("--isa: unknown ISA '" + *o.common.isa + "'");
    }
    Renderer renderer(scene, ro);
    VisibilityBuffer vb;
    vb.keepDepthKey = false;  // as `tessera render` and `bench`: the contract's targets and ids
    FrameTargets targets;
    FrameStats stats;
    renderer.render(camera, vb, targets, &stats);
    std::vector<double> tMs, tTransform, tFrontEnd, tRasterShade;
    for (int f = 0; f < frames; ++f) {
        const auto t0 = Clock::now();
        renderer.render(camera, vb, targets, &stats);
        tMs.push_back(msSince(t0));
        tTransform.push_back(stats.transformMs);
        tFrontEnd.push_back(stats.frontEndMs);
        tRasterShade.push_back(stats.rasterShadeMs);
    }
    row.tesseraMs = median(tMs);
    nlohmann::json j = {
        {"scene", arg},
        {"triangles", row.triangles},
        {"width", camera.width},
        {"height", camera.height},
        {"camera", cameraToFlags(camera)},
        {"load_ms", loadMs},
        {"tessera",
         {{"isa", isaName(renderer.isa())},
          {"frame_ms_median", row.tesseraMs},
          {"frame_ms_min", minOf(tMs)},
          {"frame_ms", tMs},
          {"stage_ms_median",
           {{"transform", median(tTransform)}, {"front_end", median(tFrontEnd)}, {"raster_shade", median(tRasterShade)}}},
          {"setup_triangles", stats.frontEnd.setupTriangles}}},
    };

    // Embree: trace + shade per frame; the view-space BVH (and the vertex transform it is
    // built from) is per camera and reported apart.
    if (o.embree) {
        const FrameGeometry geometry = transformVertices(scene, camera);
        tools::EmbreeReference reference(scene, geometry);
        VisibilityBuffer evb;
        FrameTargets etargets;
        etargets.resize(camera.width, camera.height, false, false);
        reference.trace(evb);
        shadeFrame(scene, geometry, evb, etargets);
        std::vector<double> eMs, traceMs;
        for (int f = 0; f < frames; ++f) {
            const auto t0 = Clock::now();
            reference.trace(evb);
            traceMs.push_back(msSince(t0));
            shadeFrame(scene, geometry, evb, etargets);
            eMs.push_back(msSince(t0));
        }
        row.embreeMs = median(eMs);
        row.embreeBuildMs = reference.buildMs();
        if (o.check) row.vsEmbree = compareImages(vb, targets, evb.instId, evb.primId, etargets.rgba);
        j["embree"] = {{"frame_ms_median", *row.embreeMs},
                       {"frame_ms_min", minOf(eMs)},
                       {"frame_ms", eMs},
                       {"trace_ms_median", median(traceMs)},
                       {"build_ms", *row.embreeBuildMs},
                       {"agreement_with_tessera", agreementJson(row.vsEmbree)}};
    }

    // llvmpipe: its own process, LP_NUM_THREADS set before Mesa starts.
    if (o.llvmpipe) {
        const LlvmpipeResult lp = runLlvmpipeWorker(selfExe, arg, camera, frames, o.check, lpThreads);
        glRenderer = lp.glRenderer + ", " + lp.glVersion;
        row.llvmpipeMs = lp.frameMsMedian;
        if (o.check) row.vsLlvmpipe = compareImages(vb, targets, lp.instId, lp.primId, lp.rgba);
        j["llvmpipe"] = {{"frame_ms_median", lp.frameMsMedian},
                         {"frame_ms_min", lp.frameMsMin},
                         {"frame_ms", lp.frameMs},
                         {"context_ms", lp.contextMs},
                         {"upload_ms", lp.uploadMs},
                         {"warmup_ms", lp.warmupMs},
                         {"lp_num_threads", lp.lpNumThreads},
                         {"gl_renderer", lp.glRenderer},
                         {"gl_version", lp.glVersion},
                         {"textures_used", lp.texturesUsed},
                         {"agreement_with_tessera", agreementJson(row.vsLlvmpipe)}};
    }
    if (row.llvmpipeMs) j["ratio_tessera_llvmpipe"] = row.tesseraMs / *row.llvmpipeMs;
    if (row.embreeMs) j["ratio_tessera_embree"] = row.tesseraMs / *row.embreeMs;
    if (row.llvmpipeMs) j["meets_quarter_llvmpipe"] = row.tesseraMs <= kGoalVsLlvmpipe * *row.llvmpipeMs;
    if (row.embreeMs) j["meets_half_embree"] = row.tesseraMs <= kGoalVsEmbree * *row.embreeMs;
    row.isa = isaName(renderer.isa());
    row.json = j;
    return row;
}

std::string fixed(double v, int precision) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(precision) << v;
    return s.str();
}

void printHeader(std::ostream& out) {
    out << std::left << std::setw(30) << "scene" << std::right << std::setw(10) << "triangles" << std::setw(11)
        << "Tessera" << std::setw(11) << "llvmpipe" << std::setw(11) << "Embree" << std::setw(11) << "(build)"
        << std::setw(8) << "T/llvm" << std::setw(8) << "T/Emb" << std::setw(9) << "<=1/4 L" << std::setw(9)
        << "<=1/2 E" << std::setw(15) << "ids/rgb=llvm" << std::setw(10) << "ids=Emb" << "\n";
}

void printRow(std::ostream& out, const SceneRow& r) {
    auto ms = [](const std::optional<double>& v) { return v ? fixed(*v, 2) : std::string("-"); };
    auto ratio = [&](const std::optional<double>& peer) { return peer ? fixed(r.tesseraMs / *peer, 2) : std::string("-"); };
    auto goal = [&](const std::optional<double>& peer, double k) {
        return peer ? std::string(r.tesseraMs <= k * *peer ? "yes" : "no") : std::string("-");
    };
    auto pct = [](double v) {
        // Never print 100.0 for a value below it: 99.96 shows as 99.9.
        return v >= 100.0 ? std::string("100") : fixed(std::floor(v * 10.0) / 10.0, 1);
    };
    const std::string llvmCheck = r.vsLlvmpipe ? pct(r.vsLlvmpipe->idsAgreePct) + "/" + pct(r.vsLlvmpipe->colourOkPct) : "-";
    const std::string embCheck = r.vsEmbree ? pct(r.vsEmbree->idsAgreePct) : "-";
    out << std::left << std::setw(30) << r.label.substr(0, 29) << std::right << std::setw(10) << r.triangles
        << std::setw(11) << fixed(r.tesseraMs, 2) << std::setw(11) << ms(r.llvmpipeMs) << std::setw(11)
        << ms(r.embreeMs) << std::setw(11) << ms(r.embreeBuildMs) << std::setw(8) << ratio(r.llvmpipeMs)
        << std::setw(8) << ratio(r.embreeMs) << std::setw(9) << goal(r.llvmpipeMs, kGoalVsLlvmpipe)
        << std::setw(9) << goal(r.embreeMs, kGoalVsEmbree) << std::setw(15) << llvmCheck << std::setw(10)
        << embCheck << std::endl;
}

int run(int argc, char** argv) {
    const PeerOptions o = parseOptions(argc, argv);
    const int threads = o.common.render.threads > 0 ? o.common.render.threads
                                                    : std::max(1, int(std::thread::hardware_concurrency()));
    const int lpThreads = o.lpThreads ? *o.lpThreads : lpNumThreadsFor(threads);
    // One cap for everything on the oneTBB pool: Tessera, Embree's build and traces, shade.
    tbb::global_control cap(tbb::global_control::max_allowed_parallelism, size_t(threads));
    const std::string selfExe = o.llvmpipe ? selfExecutable() : std::string();
    const bool jsonToStdout = o.common.json && o.common.jsonPath.empty();
    std::ostream& out = jsonToStdout ? std::cerr : std::cout;
    const int W = o.common.width, H = o.common.height;

    const BandwidthFloor floor = measureFloor(size_t(kTargetBytesPerPixel * double(W) * double(H)), 9);
    out << "peer_compare: " << W << "x" << H << ", " << threads << " thread(s) (Tessera, Embree: oneTBB cap "
        << threads << "; llvmpipe: LP_NUM_THREADS=" << lpThreads << "), median of " << o.common.frames
        << " frame(s) after 1 warm-up, ms\n";
    const double load = loadAverage();
    out << "cpu: " << cpuModel() << "; load average " << fixed(load, 2) << " at start"
        << (load > 0.5 * std::thread::hardware_concurrency() ? " (busy machine: expect noisy times)" : "")
        << "\n";
    out << "bandwidth floor: " << fixed(floor.bytes / 1e6, 1) << " MB of frame targets (28 B/px) written once: "
        << fixed(floor.floorMs(), 2) << " ms (" << fixed(floor.bytes / floor.floorMs() / 1e6, 1)
        << " GB/s; memset " << fixed(floor.memsetMs, 2) << ", streaming stores " << fixed(floor.streamMs, 2)
        << ")\n";
    printHeader(out);

    nlohmann::json scenes = nlohmann::json::array();
    std::string glRenderer, isa;
    for (const std::string& arg : o.common.scenes) {
        const SceneRow row = runScene(o, arg, threads, lpThreads, selfExe, glRenderer);
        printRow(out, row);
        scenes.push_back(row.json);
        isa = row.isa;
    }
    if (!isa.empty()) out << "tessera: " << isa << " kernels\n";
    if (!glRenderer.empty()) out << "llvmpipe: " << glRenderer << "\n";
    out << "goals: Tessera <= 1/4 of llvmpipe and <= 1/2 of Embree (trace + shade; BVH build apart). "
           "ids/rgb: % of pixels with the same (instId, primId) / % of those with the same colour (1e-3)\n";

    const nlohmann::json result = {
        {"width", W},
        {"height", H},
        {"threads", threads},
        {"lp_num_threads", lpThreads},
        {"frames", o.common.frames},
        {"cpu", cpuModel()},
        {"load_average_at_start", load},
        {"load_average_at_end", loadAverage()},
        {"tessera_isa", isa},
        {"gl_renderer", glRenderer},
        {"bandwidth_floor",
         {{"bytes_per_pixel", kTargetBytesPerPixel},
          {"bytes", floor.bytes},
          {"ms", floor.floorMs()},
          {"memset_ms", floor.memsetMs},
          {"stream_ms", floor.streamMs}}},
        {"scenes", scenes},
    };
    if (!o.common.jsonPath.empty()) {
        std::ofstream file(o.common.jsonPath);
        file << result.dump(2) << "\n";
        if (!file) throw std::runtime_error(o.common.jsonPath + ": cannot write");
    } else if (jsonToStdout) {
        std::cout << result.dump(2) << "\n";
    }
    return 0;
}

}  // namespace

}  // namespace tessera::bench

int main(int argc, char** argv) {
    // Hidden mode: the llvmpipe child started by runLlvmpipeWorker.
    if (argc == 3 && std::strcmp(argv[1], "--llvmpipe-worker") == 0)
        return tessera::bench::llvmpipeWorkerMain(argv[2]);
    try {
        return tessera::bench::run(argc, argv);
    } catch (const tessera::tools::UsageError& e) {
        std::cerr << "peer_compare: " << e.what() << "\n" << tessera::bench::kUsage << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "peer_compare: error: " << e.what() << "\n";
        return 1;
    }
}
