// SPDX-License-Identifier: Apache-2.0
//
// bench_command.cpp — `tessera bench SCENE...`: frames timed after warm-up, transform
// through shade with the frame targets in memory (no scene load, no file output); median
// and min frame ms, per-stage ms, triangles/s, pixels/s, peak memory, ISA, CPU model.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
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

}  // namespace

int benchCommand(int argc, char** argv) {
    CommonOptions o = parseCommonOptions(argc, argv, 0);
    if (o.scenes.empty()) throw UsageError("bench: at least one SCENE");
    nlohmann::json results = nlohmann::json::array();
    const int threads = o.render.threads > 0 ? o.render.threads : int(std::thread::hardware_concurrency());
    for (const std::string& arg : o.scenes) {
        const scene::Scene scene = loadSceneArgument(arg);
        const CameraSetup camera = cameraFor(scene, o);
        Renderer renderer(scene, o.render);
        VisibilityBuffer vb;
        vb.keepDepthKey = false;  // what `render` writes: the targets and the ids
        FrameTargets targets;
        FrameStats stats;
        renderer.render(camera, vb, targets, &stats);  // warm-up: allocation, page faults
        std::vector<double> total, transform, frontEnd, rasterShade;
        for (int f = 0; f < o.frames; ++f) {
            renderer.render(camera, vb, targets, &stats);
            total.push_back(stats.totalMs);
            transform.push_back(stats.transformMs);
            frontEnd.push_back(stats.frontEndMs);
            rasterShade.push_back(stats.rasterShadeMs);
        }
        const double med = median(total);
        const double tris = double(scene.triangleCount());
        const double pixels = double(camera.width) * camera.height;
        nlohmann::json r = {
            {"scene", arg},
            {"triangles", scene.triangleCount()},
            {"width", camera.width},
            {"height", camera.height},
            {"threads", threads},
            {"frames", o.frames},
            {"frame_ms_median", med},
            {"frame_ms_min", *std::min_element(total.begin(), total.end())},
            {"stage_ms_median",
             {{"transform", median(transform)}, {"front_end", median(frontEnd)}, {"raster_shade", median(rasterShade)}}},
            {"triangles_per_s", tris / (med / 1000.0)},
            {"pixels_per_s", pixels / (med / 1000.0)},
            {"cover_no_centre", stats.frontEnd.coverNoCentre},
            {"cluster_culled", stats.frontEnd.clusterCulled},
            {"setup_triangles", stats.frontEnd.setupTriangles},
            {"bin_entries", stats.frontEnd.binEntries},
            {"deferred_entries", stats.frontEnd.deferredEntries},
            {"pixel_fragments", stats.frontEnd.pixelFragments},
            {"peak_rss_mb", peakRssMb()},
            {"isa", isaName(renderer.isa())},
            {"cpu", cpuModelName()},
            {"camera", cameraToFlags(camera)},
        };
        results.push_back(r);
        if (!o.quiet)
            std::cout << std::left << std::setw(40) << arg << std::right << std::fixed << std::setprecision(2)
                      << " median " << med << " ms  min " << r["frame_ms_min"].get<double>() << " ms  ("
                      << "transform " << median(transform) << ", front end " << median(frontEnd)
                      << ", raster+shade " << median(rasterShade) << ")  " << threads << " threads, "
                      << isaName(renderer.isa()) << "\n";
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
