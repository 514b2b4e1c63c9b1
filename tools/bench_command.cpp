// SPDX-License-Identifier: Apache-2.0
//
// bench_command.cpp — `tessera bench SCENE...`: frames timed after warm-up, transform
// through shade with the frame targets in memory (no scene load, no file output); median
// and min frame ms, per-stage ms, triangles/s, pixels/s, peak memory, ISA, CPU model.
// `--versus FLAGS` times a second renderer with those options, frame for frame in turn
// with the first, and reports the median ratio of neighbouring frames (B / A);
// `--versus-block K` alternates blocks of K timed frames instead, each block after an
// untimed frame, and reports the median ratio of neighbouring blocks' medians.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/renderer.h"
#include "simd/cpu_features.h"
#include "tools/cli.h"
#include "tools/commands.h"

namespace tessera::tools {

namespace {

double peakRssMb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The frame times of one renderer's timed frames, and their per-stage medians as the JSON
// and the text line give them.
struct Series {
    std::vector<double> total, transform, frontEnd, rasterShade;
    void add(const FrameStats& s) {
        total.push_back(s.totalMs);
        transform.push_back(s.transformMs);
        frontEnd.push_back(s.frontEndMs);
        rasterShade.push_back(s.rasterShadeMs);
    }
    nlohmann::json stages() const {
        return {{"transform", median(transform)}, {"front_end", median(frontEnd)},
                {"raster_shade", median(rasterShade)}};
    }
    void printStages(std::ostream& out) const {
        out << "transform " << median(transform) << ", front end " << median(frontEnd) << ", raster+shade "
            << median(rasterShade);
    }
};

// `--versus FLAGS`: the command's own arguments with FLAGS after them (later flags win), less
// the --versus pair, parsed as a second set of options: B's render options.
RenderOptions versusOptions(int argc, char** argv, const CommonOptions& a) {
    std::vector<std::string> args;
    for (int i = 0; i < argc; ++i) {
        if (std::string(argv[i]) == "--versus") {
            ++i;
            continue;
        }
        args.emplace_back(argv[i]);
    }
    std::istringstream flags(a.versus);
    for (std::string t; flags >> t;) args.push_back(t);
    std::vector<char*> ptrs;
    for (std::string& t : args) ptrs.push_back(t.data());
    const CommonOptions b = parseCommonOptions(int(ptrs.size()), ptrs.data(), 0);
    if (b.scenes != a.scenes || b.width != a.width || b.height != a.height || !b.versus.empty())
        throw UsageError("--versus: expected render options only (the scenes, size and camera are A's), got '" +
                         a.versus + "'");
    return b.render;
}

}  // namespace

int benchCommand(int argc, char** argv) {
    CommonOptions o = parseCommonOptions(argc, argv, 0);
    if (o.scenes.empty()) throw UsageError("bench: at least one SCENE");
    const std::optional<RenderOptions> versus =
        o.versus.empty() ? std::nullopt : std::optional<RenderOptions>(versusOptions(argc, argv, o));
    nlohmann::json results = nlohmann::json::array();
    const int threads = o.render.threads > 0 ? o.render.threads : int(std::thread::hardware_concurrency());
    for (const std::string& arg : o.scenes) {
        // Vertices in the curve's order wherever A's renderer walks it (B, with --versus,
        // draws the same scene).
        const scene::Scene scene = loadSceneArgument(arg, takesSpatialOrder(o.render));
        const CameraSetup camera = cameraFor(scene, o);
        Renderer renderer(scene, o.render);
        std::optional<Renderer> other;
        if (versus) other.emplace(scene, *versus);
        VisibilityBuffer vb;
        vb.keepDepthKey = false;  // what `render` writes: the targets and the ids
        FrameTargets targets;
        FrameStats stats, otherStats;
        renderer.render(camera, vb, targets, &stats);  // warm-up: allocation, page faults
        if (other) other->render(camera, vb, targets, &otherStats);
        // With --versus, A's and B's frames alternate (ABBA, so neither always goes first) in
        // the same targets: a shared, noisy machine slows both alike, and the ratio of each
        // pair of neighbouring frames cancels what a run-to-run comparison cannot.
        Series a, b;
        std::vector<double> ratios;
        if (other && o.versusBlock > 1) {
            // Blocks, ABBA: a renderer's first frame after the other's is not timed. Frame by
            // frame, a renderer of 2 threads after one of 1 paid ~2 ms of the dragon's 15 (its
            // frames against a 2-thread twin's: 17.4 against 15.4 ms), which a run of frames
            // at one thread count does not (bench/performance_log.md).
            const int k = o.versusBlock;
            auto block = [&](Renderer& r, FrameStats& s, Series& series) {
                r.render(camera, vb, targets, &s);
                std::vector<double> times;
                for (int i = 0; i < k; ++i) {
                    r.render(camera, vb, targets, &s);
                    series.add(s);
                    times.push_back(s.totalMs);
                }
                return median(times);
            };
            for (int f = 0, pair = 0; f < o.frames; f += k, ++pair) {
                double ma = 0.0, mb = 0.0;
                if (pair % 2 == 0) {
                    ma = block(renderer, stats, a);
                    mb = block(*other, otherStats, b);
                } else {
                    mb = block(*other, otherStats, b);
                    ma = block(renderer, stats, a);
                }
                ratios.push_back(mb / ma);
            }
        } else {
            for (int f = 0; f < o.frames; ++f) {
                if (other && f % 2 == 1) other->render(camera, vb, targets, &otherStats);
                renderer.render(camera, vb, targets, &stats);
                if (other && f % 2 == 0) other->render(camera, vb, targets, &otherStats);
                a.add(stats);
                if (other) {
                    b.add(otherStats);
                    ratios.push_back(otherStats.totalMs / stats.totalMs);
                }
            }
        }
        const double med = median(a.total);
        const double tris = double(scene.triangleCount());
        const double pixels = double(camera.width) * camera.height;
        nlohmann::json r = {
            {"scene", arg},
            {"triangles", scene.triangleCount()},
            {"width", camera.width},
            {"height", camera.height},
            {"threads", threads},
            {"frames", a.total.size()},  // timed (--versus-block rounds up to whole blocks)
            {"frame_ms_median", med},
            {"frame_ms_min", *std::min_element(a.total.begin(), a.total.end())},
            {"stage_ms_median", a.stages()},
            {"triangles_per_s", tris / (med / 1000.0)},
            {"pixels_per_s", pixels / (med / 1000.0)},
            {"culled_back_face", stats.frontEnd.culledBackFace},
            {"cluster_culled", stats.frontEnd.clusterCulled},
            {"clipped", stats.frontEnd.clipped},
            {"refused_beyond_limit", stats.frontEnd.refusedBeyondLimit},
            {"cover_no_centre", stats.frontEnd.coverNoCentre},
            {"setup_triangles", stats.frontEnd.setupTriangles},
            {"bin_entries", stats.frontEnd.binEntries},
            {"deferred_entries", stats.frontEnd.deferredEntries},
            {"pixel_fragments", stats.frontEnd.pixelFragments},
            {"back_face_candidates", stats.frontEnd.backFaceCandidates},
            {"candidates_set_up", stats.frontEnd.candidatesSetUp},
            {"peak_rss_mb", peakRssMb()},
            {"isa", isaName(renderer.isa())},
            {"cpu", cpuModelName()},
            {"camera", cameraToFlags(camera)},
        };
        if (other)
            r["versus"] = {
                {"flags", o.versus},
                {"frame_ms_median", median(b.total)},
                {"stage_ms_median", b.stages()},
                {"ratio_median", median(ratios)},  // B / A, frame by frame or block by block
                {"block", o.versusBlock},
                {"pairs", ratios.size()},
                {"isa", isaName(other->isa())},
            };
        results.push_back(r);
        if (!o.quiet) {
            std::cout << std::left << std::setw(40) << arg << std::right << std::fixed << std::setprecision(2)
                      << " median " << med << " ms  min " << r["frame_ms_min"].get<double>() << " ms  (";
            a.printStages(std::cout);
            std::cout << ")  " << threads << " threads, " << isaName(renderer.isa()) << "\n";
            if (other) {
                std::cout << std::left << std::setw(40) << ("  versus " + o.versus) << std::right << " median "
                          << median(b.total) << " ms  (";
                b.printStages(std::cout);
                std::cout << ")  B/A " << std::setprecision(3) << median(ratios) << " (median of " << ratios.size()
                          << (o.versusBlock > 1 ? " block pairs, " + std::to_string(o.versusBlock) + " frames a block)\n"
                                                : std::string(" frame pairs)\n"));
            }
        }
    }
    if (!o.jsonPath.empty()) {
        std::ofstream out(o.jsonPath);
        if (!out) throw std::runtime_error(o.jsonPath + ": cannot write");
        out << results.dump(2) << "\n";
    } else if (o.json) {
        std::cout << results.dump(2) << "\n";
    }
    return 0;
}

}  // namespace tessera::tools
