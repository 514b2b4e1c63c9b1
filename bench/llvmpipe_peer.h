// SPDX-License-Identifier: Apache-2.0
//
// llvmpipe_peer.h — the external peer of `peer_compare`: Mesa's llvmpipe through EGL's
// surfaceless platform (OpenGL 4.5 core, an FBO of RGBA32F colour, D32F depth and R32UI
// instId/primId), shading with a GLSL port of conventions.md's Blinn-Phong.
// In: a scene argument and a resolved CameraSetup. Out: frame times and, on request, the
// last frame read back. LP_NUM_THREADS is read once when Mesa initialises, so every
// measurement runs in a child process of its own (runLlvmpipeWorker).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "scene/scene.h"

namespace tessera::bench {

/// What one llvmpipe measurement returns. Setup costs are reported apart from the frame.
struct LlvmpipeResult {
    std::string glRenderer;       // GL_RENDERER, always contains "llvmpipe"
    std::string glVersion;        // GL_VERSION
    std::string lpNumThreads;     // LP_NUM_THREADS as the worker saw it
    double contextMs = 0.0;       // EGL display + context + program build
    double uploadMs = 0.0;        // vertex/index buffers and textures
    double warmupMs = 0.0;        // the first frame (JIT compilation of the shaders)
    std::vector<double> frameMs;  // timed frames: clear + all draws + glFinish
    double frameMsMedian = 0.0, frameMsMin = 0.0;
    bool texturesUsed = false;    // the scene's materials read textures (all three are bound)

    // Last frame read back (untimed) when requested: row 0 at the top, as every target of
    // the project. Background: rgba 0, ids 0xFFFFFFFF.
    int width = 0, height = 0;
    std::vector<float> rgba;
    std::vector<uint32_t> instId, primId;
};

/// Renders `frames` timed frames of `scene` seen by `camera` with llvmpipe in this process,
/// after one warm-up frame. Precondition: LP_NUM_THREADS (if wanted) is already in the
/// environment and this is the process's first EGL use. Throws std::runtime_error when EGL
/// or GL fail, when GL_RENDERER is not llvmpipe, or when a shader does not compile.
/// Main thread of the process.
LlvmpipeResult renderWithLlvmpipe(const scene::Scene& scene, const CameraSetup& camera,
                                  int frames, bool readback);

/// The LP_NUM_THREADS that gives llvmpipe the same number of threads as `threads` of
/// Tessera: 0 (everything on the calling thread) for 1, else `threads` rasterizer threads
/// (the calling thread then bins and waits; dependencies.md "llvmpipe as a peer").
int lpNumThreadsFor(int threads);

/// Spawns `selfExe --llvmpipe-worker DIR` with LP_NUM_THREADS = `lpNumThreads` (and Mesa
/// forced to its software rasterizer), which loads `sceneArgument` again, renders with
/// renderWithLlvmpipe and hands the result back through files in DIR (a fresh temporary
/// folder, removed afterwards). Throws std::runtime_error when the worker fails.
/// Main thread.
LlvmpipeResult runLlvmpipeWorker(const std::string& selfExe, const std::string& sceneArgument,
                                 const CameraSetup& camera, int frames, bool readback,
                                 int lpNumThreads);

/// The worker's side of runLlvmpipeWorker: reads DIR/request.json, writes DIR/result.json
/// and DIR/readback.bin. Returns the process exit status (0, or 1 after printing the error).
int llvmpipeWorkerMain(const std::string& dir);

}  // namespace tessera::bench
