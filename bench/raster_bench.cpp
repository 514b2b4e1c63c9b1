// SPDX-License-Identifier: Apache-2.0
//
// raster_bench.cpp — stage 5 micro-benchmarks. `Raster/<isa>/<class>`, for every ISA this
// CPU runs: rasterBin over one 64x64 bin holding a fixed random set of triangles of one
// size class (tiny ~1 px, small ~10 px, medium ~100 px, large ~1000 px, sliver, full-bin).
// `Raster/<isa>/hidden-<class>/{in-order,deferred}`: the same set behind one triangle that
// covers the bin nearer than all of it, drawn after it in order or from the deferred list
// (what double-sided back faces get, raster.h), side by side: what the deferred pass's
// skips save. `Raster/<isa>/<class>-fragments` for the tiny and small sets: their triangles
// of one or two centres as pixel fragments (front_end.h), the rest records, beside
// `Raster/<isa>/<class>`: what the fragments save raster. Counters: bin pixels, covered
// fragments and triangles per second. Benches never assert.
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/micro_common.h"
#include "core/binner.h"
#include "core/frame_targets.h"
#include "core/raster.h"

namespace tb = tessera::bench;

namespace {

// Enough triangles that the bin's fixed cost (clear, copy-out) is a small share of an
// iteration, and that each class does work of a similar order (~100k to ~300k fragments).
size_t trianglesFor(const tb::TriangleClass& cls) {
    if (cls.shape == tb::Shape::FullBin) return 64;
    if (cls.shape == tb::Shape::Sliver) return 1024;
    if (cls.areaPx <= 1.0) return 4096;
    if (cls.areaPx <= 10.0) return 2048;
    if (cls.areaPx <= 100.0) return 1024;
    return 256;
}

// One bin's worth of input for a class, shared by every ISA so they rasterize the same set.
struct BinInput {
    std::vector<tessera::SetupTriangle> tris;
    std::vector<tessera::PixelFragment> pixels;  // the -fragments inputs only
    tessera::BinGrid grid;
    double fragments = 0;  // covered pixel centres, summed over triangles (before depth)
};

// The pixel centres `t` covers (before depth).
double coveredCentres(const tessera::SetupTriangle& t) {
    double n = 0;
    for (int y = t.bbox.y0; y < t.bbox.y1; ++y)
        for (int x = t.bbox.x0; x < t.bbox.x1; ++x) {
            const int64_t px = tessera::pixelCentreFx(x), py = tessera::pixelCentreFx(y);
            if ((t.edge[0].at(px, py) | t.edge[1].at(px, py) | t.edge[2].at(px, py)) >= 0) n += 1;
        }
    return n;
}

// Fills `in` in place: its grid points into its own triangles, so it must not move after.
void fillBinInput(BinInput& in, const tb::TriangleClass& cls, int binSize) {
    // The window is the bin itself: boxes are clipped to it exactly as the viewport and
    // the bin would clip them in a frame.
    in.tris = tb::setupAll(tb::makeClipTriangles(cls, trianglesFor(cls), binSize, binSize,
                                                 {0, 0, binSize, binSize}, binSize),
                           binSize, binSize);
    in.grid.reset(binSize, binSize, binSize);
    for (const tessera::SetupTriangle& t : in.tris) {
        in.grid.lists[0].push_back(&t);
        in.fragments += coveredCentres(t);
    }
}

// The class's set behind one bin-covering triangle at key 2 (the set's keys are 1/w <= 1),
// which is drawn first; the set follows it in the bin's list or in its deferred list.
void fillHiddenInput(BinInput& in, const tb::TriangleClass& cls, int binSize, bool deferred) {
    in.tris = tb::setupAll(tb::makeClipTriangles(cls, trianglesFor(cls), binSize, binSize,
                                                 {0, 0, binSize, binSize}, binSize),
                           binSize, binSize);
    const int32_t far = 3 * binSize * tessera::kSubpixelScale;  // the hypotenuse beyond the bin
    const tessera::SubpixelXY cover[3] = {{-1000, -1000}, {far, -1000}, {-1000, far}};
    tessera::DepthPlane near;
    near.k0 = near.keyMin = near.keyMax = 2.0;
    tessera::SetupTriangle occluder;
    if (!tessera::setupSnappedTriangle(cover, near, binSize, binSize, 0, uint32_t(in.tris.size()), occluder)) return;
    in.tris.push_back(occluder);  // before the grid points into the array
    in.grid.reset(binSize, binSize, binSize);
    in.grid.lists[0].push_back(&in.tris.back());
    for (size_t i = 0; i + 1 < in.tris.size(); ++i) {
        const tessera::SetupTriangle& t = in.tris[i];
        (deferred ? in.grid.deferred[0] : in.grid.lists[0]).push_back(&t);
        in.fragments += coveredCentres(t);
    }
}

// The class's set with each triangle that pixelFragmentsOf resolves binned as its fragments.
void fillFragmentInput(BinInput& in, const tb::TriangleClass& cls, int binSize) {
    in.tris = tb::setupAll(tb::makeClipTriangles(cls, trianglesFor(cls), binSize, binSize,
                                                 {0, 0, binSize, binSize}, binSize),
                           binSize, binSize);
    in.grid.reset(binSize, binSize, binSize);
    for (const tessera::SetupTriangle& t : in.tris) {
        tessera::PixelFragment f[tessera::kMaxPixelFragments];
        const int n = tessera::pixelFragmentsOf(t, f);
        if (n >= 0) {
            in.pixels.insert(in.pixels.end(), f, f + n);
            in.fragments += n;
            continue;
        }
        in.grid.lists[0].push_back(&t);
        in.fragments += coveredCentres(t);
    }
    in.grid.fragments[0].push_back({in.pixels.data(), uint32_t(in.pixels.size())});
}

void benchRaster(benchmark::State& state, const tessera::KernelTable& kernels, const BinInput& in) {
    tessera::VisibilityBuffer vb;
    vb.resize(in.grid.width, in.grid.height);
    tessera::RasterScratch scratch;
    scratch.reserveFor(in.grid.binSize);  // allocated once per thread in a frame, not per bin
    for (auto _ : state) {
        tessera::rasterBin(kernels, in.grid, 0, vb, scratch);
        benchmark::DoNotOptimize(vb.depthKey.data());
        benchmark::ClobberMemory();
    }
    const double binPixels = double(in.grid.width) * double(in.grid.height);
    state.counters["pixels"] = tb::rate(state, binPixels);
    state.counters["frags"] = tb::rate(state, in.fragments);
    state.counters["tris"] = tb::rate(state, double(in.tris.size()));
}

}  // namespace

int main(int argc, char** argv) {
    const int binSize = tessera::kDefaultBinSize;
    const auto run = tb::initialize(argc, argv, binSize);
    if (!run) return 1;
    const tb::Options& options = run->options;

    // Inputs live until the run ends; the grid's lists point into their triangles.
    std::vector<std::pair<const tb::TriangleClass*, BinInput>> inputs;
    for (const tb::TriangleClass* cls : {&tb::kTiny, &tb::kSmall, &tb::kMedium, &tb::kLarge, &tb::kSliver, &tb::kFullBin})
        inputs.emplace_back(cls, BinInput{});
    for (auto& [cls, in] : inputs) fillBinInput(in, *cls, binSize);
    struct Hidden {
        const tb::TriangleClass* cls;
        bool deferred;
        BinInput in;
    };
    std::vector<Hidden> hidden;
    hidden.reserve(6);  // (the grids point into the inputs: no reallocation after the fill)
    for (const tb::TriangleClass* cls : {&tb::kTiny, &tb::kSmall, &tb::kMedium})
        for (const bool deferred : {false, true}) hidden.push_back({cls, deferred, BinInput{}});
    for (Hidden& h : hidden) fillHiddenInput(h.in, *h.cls, binSize, h.deferred);
    std::vector<std::pair<const tb::TriangleClass*, BinInput>> asFragments;
    for (const tb::TriangleClass* cls : {&tb::kTiny, &tb::kSmall}) asFragments.emplace_back(cls, BinInput{});
    for (auto& [cls, in] : asFragments) fillFragmentInput(in, *cls, binSize);

    // Registered at run time: the ISA list is a fact of this CPU and build.
    for (tessera::Isa isa : tb::runnableIsas()) {
        const tessera::KernelTable& kernels = tessera::selectKernels(isa);
        for (const auto& [cls, in] : inputs) {
            const BinInput* input = &in;
            auto* b = benchmark::RegisterBenchmark(
                (std::string("Raster/") + tessera::isaName(isa) + "/" + cls->name).c_str(),
                [&kernels, input](benchmark::State& s) { benchRaster(s, kernels, *input); });
            tb::applyTiming(b->Unit(benchmark::kMicrosecond), options);
        }
        for (const auto& [cls, in] : asFragments) {
            const BinInput* input = &in;
            auto* b = benchmark::RegisterBenchmark(
                (std::string("Raster/") + tessera::isaName(isa) + "/" + cls->name + "-fragments").c_str(),
                [&kernels, input](benchmark::State& s) { benchRaster(s, kernels, *input); });
            tb::applyTiming(b->Unit(benchmark::kMicrosecond), options);
        }
        for (const Hidden& h : hidden) {
            const BinInput* input = &h.in;
            auto* b = benchmark::RegisterBenchmark((std::string("Raster/") + tessera::isaName(isa) + "/hidden-" +
                                                    h.cls->name + (h.deferred ? "/deferred" : "/in-order"))
                                                       .c_str(),
                                                   [&kernels, input](benchmark::State& s) { benchRaster(s, kernels, *input); });
            tb::applyTiming(b->Unit(benchmark::kMicrosecond), options);
        }
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
