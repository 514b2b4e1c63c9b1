// SPDX-License-Identifier: Apache-2.0
//
// front_end.cpp — stages 2-4 fused per chunk (front_end.h). Chunks are fixed by the
// scene, not by the thread count, and their bin lists are merged in chunk order, so every
// bin list is identical for any number of threads.
#include "core/front_end.h"

#include <algorithm>
#include <cmath>

#include "core/scheduler.h"

#include "core/clip.h"
#include "core/facing.h"
#include "core/kernels.h"

namespace tessera {

namespace {

inline constexpr uint32_t kChunkTriangles = 4096;
// The clip rows of a draw from which the classifier prefetches its survivors' rows for the
// records kernel (SetupClassifyJob::clip): about a core's L2.
inline constexpr size_t kClipPrefetchMinBytes = size_t(1) << 20;

struct Chunk {
    uint32_t draw = 0, first = 0, count = 0;
    SetupRecords& out;
    PixelFragments& fragments;
    bool wantFragments = false;  // FrontEndOptions::pixelFragments, where it applies
    uint8_t* facing = nullptr;   // FrontEndOptions::facing: the draw's table, where it has one
    FrontEndStats stats;
    // FrontEndOptions::backFaceCandidates, where it applies (a double-sided draw, bins of a
    // power of two): the chunk's candidates, its draw's records job for raster, and the
    // bin size their boxes must keep within, as a shift.
    BackFaceCandidates* candidates = nullptr;
    SetupRecordsJob* candidateSource = nullptr;
    int binShift = 0;
};

inline bool farEdgeMayCrossView(uint32_t a, uint32_t b) {
    constexpr uint32_t kSides = kOutRight | kOutLeft | kOutTop | kOutBottom;
    return (a & b & kOutBeyondLimit) && !(a & b & kSides);
}

// Stage 2 + 3 for one chunk of one draw's triangles.
class ChunkSetup {
public:
    ChunkSetup(const scene::Scene& scene, const FrameGeometry& g, const ClipPlanes& planes,
               const KernelTable& kernels, const ClusterBounds* clusters, const ClusterCullFrame& cullFrame,
               const TriangleOrder* order, Chunk& chunk)
        : draw_(scene.draws[chunk.draw]),
          prim_(scene.primitives[draw_.primitive]),
          indices_(order ? order->indices.data() : prim_.indices.data()),
          primIds_(order ? order->primIdOf.data() : nullptr),
          material_(scene.materialOf(draw_)),
          clip_(g.posClip[chunk.draw]),
          snapped_(g.snapped[chunk.draw]),
          outcode_(g.outcode[chunk.draw]),
          noOutcodes_(g.outcodeUnion[chunk.draw] == 0),
          planes_(planes),
          kernels_(kernels),
          clusters_(cullFrame.enabled ? clusters : nullptr),
          cullFrame_(cullFrame),
          chunk_(chunk),
          W_(g.camera.width),
          H_(g.camera.height),
          perspective_(g.camera.projection == scene::Projection::Perspective),
          // The kernels gather clip coordinates at 4 * vertex and indices at 3 * triangle,
          // in int32.
          useKernel_(snapped_.size() < (size_t(1) << 29) && prim_.triangleCount() < (size_t(1) << 29)) {}

    void run() {
        chunk_.out.clear();
        chunk_.fragments.clear();
        if (chunk_.candidates) {
            chunk_.candidates->clear();
            if (useKernel_) {
                *chunk_.candidateSource = recordsJob();
            } else {
                chunk_.candidates = nullptr;  // the scalar way sets every survivor up
            }
        }
        chunk_.stats.trianglesIn += chunk_.count;
        const uint32_t end = chunk_.first + chunk_.count;
        // Runs of triangles outside the clusters dropped whole (cluster_cull.h; chunks start
        // on cluster boundaries), in order, at most kBatch at a time.
        uint32_t runStart = chunk_.first;
        for (uint32_t first = chunk_.first; first < end; first += kClusterTriangles) {
            const uint32_t last = std::min(end, first + kClusterTriangles);
            if (clusters_ && clusterIsBackFacing(clusters_[first / kClusterTriangles], cullFrame_)) {
                if (runStart < first) classifyRun(runStart, first);
                chunk_.stats.clusterCulled += last - first;
                runStart = last;
            } else if (last - runStart >= kBatch) {
                classifyRun(runStart, last);
                runStart = last;
            }
        }
        if (runStart < end) classifyRun(runStart, end);
    }

private:
    // Stages 2-3 of triangles [first, end), at most kBatch: the classifier decides most in
    // vector lanes; the survivors are set up here in submission order, and the undecided
    // ones go the scalar way.
    void classifyRun(uint32_t first, uint32_t end) {
        if (!useKernel_) {
            for (uint32_t t = first; t < end; ++t) assemble(t);
            return;
        }
        SetupClassifyJob job;
        job.indices = indices_;
        job.primIds = primIds_;
        job.first = first;
        job.count = end - first;
        job.outcode = outcode_.data();
        job.noOutcodes = noOutcodes_;
        job.snapped = snapped_.data();
        job.width = W_;
        job.height = H_;
        job.mirrored = draw_.mirrored;
        job.cullBackFaces = !material_.doubleSided;
        job.survivor = survivor_;
        // Prefetching the survivors' clip rows pays where they are not in cache: a draw whose
        // rows fit a core's L2 pays the prefetch loop for nothing (MetalRough's 100 spheres,
        // 84 KB each: front end 22.7 -> 21.9 ms without it, 1 thread, 6 alternating runs).
        job.clip = clip_.size_bytes() >= kClipPrefetchMinBytes ? &clip_.data()->x : nullptr;
        job.facing = chunk_.facing;
        BackFaceCandidates* candidates = chunk_.candidates;
        const size_t candidateBase = candidates ? candidates->size() : 0;
        if (candidates) {
            candidates->resize(candidateBase + job.count);  // unwritten (front_end.h)
            job.candidates = candidates->data() + candidateBase;
            job.candidateDepth = &clip_.data()->x + (perspective_ ? 3 : 2);
            job.binShift = chunk_.binShift;
        }
        SetupClassifyResult result;
        job.result = &result;
        kernels_.classifySetup(job);
        chunk_.stats.refusedBeyondLimit += result.refused;
        chunk_.stats.culledBackFace += result.culledBack;
        chunk_.stats.coverNoCentre += result.noCentre;
        if (candidates) candidates->resize(candidateBase + result.candidates);
        chunk_.stats.backFaceCandidates += result.candidates;
        const uint32_t survivors = result.survivors;
        // Runs of survivors to set up go to the records kernel, in order; the few the
        // classifier left undecided between them go the scalar way.
        for (uint32_t i = 0; i < survivors;) {
            if (survivor_[i] & kSurvivorScalar) {
                assemble(survivor_[i++] & ~kSurvivorScalar);
                continue;
            }
            uint32_t j = i + 1;
            while (j < survivors && !(survivor_[j] & kSurvivorScalar)) ++j;
            setupRun(survivor_ + i, j - i);
            i = j;
        }
    }

    // A multiple of 16 (the widest vector) and of a cluster. A whole chunk: the records
    // kernel then gets the longest runs of survivors (fewer part-filled vectors and calls),
    // and what the classifier read is still in L2 (16 KB of survivors on the stack). 256
    // -> 4096, 1 thread, front end, 5 (3) alternating runs: MetalRough 22.4-23.1 ->
    // 21.8-22.7 ms, the 4M height field 30.5-31.7 -> 29.3-30.1, the dragon unchanged.
    static constexpr uint32_t kBatch = kChunkTriangles;
    static_assert(kBatch % kClusterTriangles == 0 && kChunkTriangles % kClusterTriangles == 0);

    // Stages 2-3 of one triangle, the scalar way: the rejects that need no setup, the
    // facing (culling uses that of the whole original triangle, facing.h), then setup of
    // an unclipped triangle or the clipper. The classifier kernel makes the same decisions.
    // `position`: in the front end's order (triangle_order.h).
    void assemble(uint32_t position) {
        const uint32_t* idx = indices_ + size_t(position) * 3;
        const uint32_t t = primIds_ ? primIds_[position] : position;
        if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) return;  // zero area
        // Trivial reject: all three vertices beyond the same frustum plane.
        const uint32_t o0 = outcode_[idx[0]], o1 = outcode_[idx[1]], o2 = outcode_[idx[2]];
        if (o0 & o1 & o2 & kRejectMask) return;
        // An edge between two vertices beyond the exactness limit of clipping (types.h) is
        // known only to ~2^-53 of its length: if it may cross the view (its ends are not
        // beyond one common side), the triangle is refused and counted, never drawn wrong.
        if (farEdgeMayCrossView(o0, o1) || farEdgeMayCrossView(o1, o2) || farEdgeMayCrossView(o2, o0)) {
            ++chunk_.stats.refusedBeyondLimit;
            return;
        }
        const Facing facing =
            vertexFacing(idx, clip_.data(), snapped_.data(), outcode_.data(), W_, H_, draw_.mirrored);
        if (facing == Facing::Degenerate) return;
        if (chunk_.facing) chunk_.facing[t] = uint8_t(facing);
        if (facing == Facing::Back && !material_.doubleSided) {
            ++chunk_.stats.culledBackFace;
            return;
        }
        if (!((o0 | o1 | o2) & kClipMask)) return setupUnclipped(t, idx);  // snapped already
        setupClipped(t, idx);
    }

    // The records kernel's job for this draw, without its triangles and outputs.
    SetupRecordsJob recordsJob() const {
        SetupRecordsJob job;
        job.indices = indices_;
        job.indexCount = prim_.indices.size();
        job.primIds = primIds_;
        job.triangles = nullptr;
        job.count = 0;
        job.snapped = snapped_.data();
        job.clip = &clip_.data()->x;
        job.width = W_;
        job.height = H_;
        job.perspective = perspective_;
        job.instId = draw_.instId;
        job.out = nullptr;
        return job;
    }

    // Stage 3 of `count` unclipped triangles the classifier kept, by the records kernel,
    // straight into the chunk's array.
    void setupRun(const uint32_t* triangles, uint32_t count) {
        SetupRecords& out = chunk_.out;
        const size_t base = out.size();
        out.resize(base + count);  // unwritten (front_end.h): the kernel writes them
        SetupRecordsJob job = recordsJob();
        job.triangles = triangles;
        job.count = count;
        job.out = out.data() + base;
        PixelFragments& fragments = chunk_.fragments;
        const size_t fragmentBase = fragments.size();
        uint32_t fragmentCount = 0;
        if (chunk_.wantFragments) {
            fragments.resize(fragmentBase + size_t(kMaxPixelFragments) * count);  // unwritten likewise
            job.fragments = fragments.data() + fragmentBase;
            job.fragmentCount = &fragmentCount;
        }
        out.resize(base + kernels_.setupRecords(job));
        fragments.resize(fragmentBase + fragmentCount);
    }

    // Stage 3 of an unclipped triangle (primId t): edges and box first, so that a triangle covering
    // no pixel centre costs no depth-plane solve; built in place in the chunk's array.
    void setupUnclipped(uint32_t t, const uint32_t* idx) {
        const SubpixelXY s[3] = {snapped_[idx[0]], snapped_[idx[1]], snapped_[idx[2]]};
        SetupTriangle& st = chunk_.out.emplace_back();
        if (!setupSnappedTriangle(s, DepthPlane{}, W_, H_, draw_.instId, t, st))
            return chunk_.out.pop_back();
        if (!mayCoverACentre(st)) {
            ++chunk_.stats.coverNoCentre;
            return chunk_.out.pop_back();
        }
        const glm::vec4 &c0 = clip_[idx[0]], &c1 = clip_[idx[1]], &c2 = clip_[idx[2]];
        DepthPlane depth;
        if (!depthPlaneOf(c0, c1, c2, W_, H_, perspective_, depth)) return chunk_.out.pop_back();  // edge-on
        const double k0 = depthKeyOf(c0, perspective_), k1 = depthKeyOf(c1, perspective_),
                     k2 = depthKeyOf(c2, perspective_);
        depth.keyMin = std::min({k0, k1, k2});
        depth.keyMax = std::max({k0, k1, k2});
        setDepthPlane(st, depth);
    }

    void setupClipped(uint32_t t, const uint32_t* idx) {
        const glm::vec4 &c0 = clip_[idx[0]], &c1 = clip_[idx[1]], &c2 = clip_[idx[2]];
        ClipPolygon poly;
        const ClipResult cr = clipTriangle(c0, c1, c2, planes_, poly);
        if (cr == ClipResult::Outside) return;
        // One depth plane for the whole original triangle, bounded by its visible vertices.
        DepthPlane depth;
        if (!depthPlaneOf(c0, c1, c2, W_, H_, perspective_, depth)) return;  // edge-on
        const glm::vec4 corners[3] = {c0, c1, c2};
        const glm::vec4* visible = cr == ClipResult::Inside ? corners : poly.v;
        const int nVisible = cr == ClipResult::Inside ? 3 : poly.count;
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i < nVisible; ++i) {
            const double k = depthKeyOf(visible[i], perspective_);
            lo = std::min(lo, k);
            hi = std::max(hi, k);
        }
        depth.keyMin = lo;
        depth.keyMax = hi;
        ++chunk_.stats.clipped;
        SetupTriangle st;
        if (cr == ClipResult::Inside) {
            if (setupTriangle(c0, c1, c2, W_, H_, depth, draw_.instId, t, st)) chunk_.out.push_back(st);
            return;
        }
        for (int i = 1; i + 1 < poly.count; ++i)
            if (setupTriangle(poly.v[0], poly.v[i], poly.v[i + 1], W_, H_, depth, draw_.instId, t, st))
                chunk_.out.push_back(st);
    }

    const scene::Draw& draw_;
    const scene::Primitive& prim_;
    const uint32_t* const indices_;  // prim_'s index list in the front end's order
    const uint32_t* const primIds_;  // each position's primId; null: the position is the primId
    const scene::Material& material_;
    const std::span<const glm::vec4> clip_;
    const UnwrittenVector<SubpixelXY>& snapped_;
    const UnwrittenVector<uint32_t>& outcode_;
    const bool noOutcodes_;  // the whole draw is inside the view volume
    const ClipPlanes& planes_;
    const KernelTable& kernels_;
    const ClusterBounds* clusters_;  // this draw's, null where the test does not apply
    const ClusterCullFrame& cullFrame_;
    Chunk& chunk_;
    const int W_, H_;
    const bool perspective_;
    const bool useKernel_;
    uint32_t survivor_[kBatch];
};

}  // namespace

void runFrontEnd(const scene::Scene& scene, const FrameGeometry& g, int binSize,
                 FrontEndScratch& scratch, BinGrid& grid, FrontEndStats* stats,
                 const KernelTable* kernels, const ClusterCulling* clusters, FrontEndOptions options) {
    const KernelTable& kernel = kernels ? *kernels : selectKernels();
    // Bounds of clusters of another order than the one walked would cull the wrong triangles.
    if (clusters && clusters->order != options.order) clusters = nullptr;
    const ClipPlanes planes = makeClipPlanes(g.camera.znear, g.camera.infiniteFar() ? 0.0 : g.camera.zfar,
                                             g.camera.width, g.camera.height);
    size_t chunkCount = 0;
    for (const scene::Draw& d : scene.draws)
        chunkCount += (scene.primitives[d.primitive].triangleCount() + kChunkTriangles - 1) / kChunkTriangles;
    scratch.setup.resize(chunkCount);
    scratch.fragments.resize(chunkCount);
    scratch.bins.resize(chunkCount);
    scratch.candidates.resize(chunkCount);
    scratch.candidateSources.resize(chunkCount);
    // Candidates need bins of a power of two (the classifier tests their boxes with shifts),
    // which the default is.
    const bool powerOfTwo = binSize > 0 && (binSize & (binSize - 1)) == 0;
    const bool candidates =
        options.backFaceCandidates && options.deferBackFaces && options.pixelFragments && powerOfTwo;
    const int binShift = powerOfTwo ? __builtin_ctz(unsigned(binSize)) : 0;
    std::vector<Chunk> chunks;
    chunks.reserve(chunkCount);
    for (uint32_t d = 0; d < scene.draws.size(); ++d) {
        const uint32_t n = scene.primitives[scene.draws[d].primitive].triangleCount();
        uint8_t* facing = options.facing && d < options.facing->size() && (*options.facing)[d].size() == n
                              ? (*options.facing)[d].data()
                              : nullptr;
        const bool drawCandidates = candidates && scene.materialOf(scene.draws[d]).doubleSided;
        for (uint32_t first = 0; first < n; first += kChunkTriangles) {
            const size_t c = chunks.size();
            chunks.push_back(Chunk{d, first, std::min(kChunkTriangles, n - first), scratch.setup[c],
                                   scratch.fragments[c], options.pixelFragments, facing, {},
                                   drawCandidates ? &scratch.candidates[c] : nullptr,
                                   &scratch.candidateSources[c], binShift});
        }
    }
    grid.reset(g.camera.width, g.camera.height, binSize);
    // Per draw, the cluster test's constants (none where the scene has no bounds for it).
    std::vector<ClusterCullFrame> cullFrames(scene.draws.size());
    if (clusters)
        for (size_t d = 0; d < scene.draws.size(); ++d) {
            const scene::Draw& draw = scene.draws[d];
            if (draw.primitive < clusters->perPrimitive.size() && !clusters->perPrimitive[draw.primitive].empty())
                cullFrames[d] = clusterCullFrame(g.camera, g.matrices, draw, scene.materialOf(draw).doubleSided);
        }

    // Stages 2-4 per chunk, in parallel; each chunk bins into its own lists.
    parallelFor(size_t(0), chunks.size(), [&](size_t i) {
        const scene::Draw& draw = scene.draws[chunks[i].draw];
        const ClusterBounds* bounds =
            cullFrames[chunks[i].draw].enabled ? clusters->perPrimitive[draw.primitive].data() : nullptr;
        ChunkSetup(scene, g, planes, kernel, bounds, cullFrames[chunks[i].draw],
                   options.order ? options.order->of(draw.primitive) : nullptr, chunks[i])
            .run();
        ThreadBinLists& bins = scratch.bins[i];
        bins.clear();
        // Stage 1's facing table exists for double-sided draws only.
        const uint8_t* facing = options.deferBackFaces && chunks[i].draw < g.facing.size() && !g.facing[chunks[i].draw].empty()
                                    ? g.facing[chunks[i].draw].data()
                                    : nullptr;
        binTriangles(grid, chunks[i].out.data(), 0, uint32_t(chunks[i].out.size()), bins, facing);
        binFragments(grid, chunks[i].fragments.data(), uint32_t(chunks[i].fragments.size()), bins);
        if (chunks[i].candidates)
            binCandidates(grid, chunks[i].candidates->data(), uint32_t(chunks[i].candidates->size()),
                          chunks[i].candidateSource, bins);
    });
    // Merge in chunk order: every bin keeps submission order.
    mergeBinLists(grid, scratch.bins);

    if (stats) {
        *stats = {};
        for (const Chunk& c : chunks) {
            stats->trianglesIn += c.stats.trianglesIn;
            stats->culledBackFace += c.stats.culledBackFace;
            stats->clusterCulled += c.stats.clusterCulled;
            stats->clipped += c.stats.clipped;
            stats->refusedBeyondLimit += c.stats.refusedBeyondLimit;
            stats->coverNoCentre += c.stats.coverNoCentre;
            stats->backFaceCandidates += c.stats.backFaceCandidates;
            stats->setupTriangles += c.out.size();
        }
        for (const auto& l : grid.lists) stats->binEntries += l.size();
        for (const auto& l : grid.deferred) stats->deferredEntries += l.size();
        for (const auto& spans : grid.fragments)
            for (const FragmentSpan& span : spans) stats->pixelFragments += span.count;
        stats->binEntries += stats->deferredEntries;
    }
}

}  // namespace tessera
