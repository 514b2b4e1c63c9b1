// SPDX-License-Identifier: Apache-2.0
//
// llvmpipe_peer.cpp — Mesa llvmpipe as a peer renderer (llvmpipe_peer.h): EGL surfaceless
// context, GL functions loaded with eglGetProcAddress, static vertex buffers per
// primitive, one GLSL program implementing conventions.md's shading, and the child-process
// protocol that gives each measurement its own LP_NUM_THREADS. Used by peer_compare only.
#include "bench/llvmpipe_peer.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/vertex_stage.h"
#include "scene/material.h"
#include "tools/cli.h"

extern char** environ;

namespace tessera::bench {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// --- GL entry points ---
// Loaded through eglGetProcAddress (EGL_KHR_get_all_proc_addresses, which Mesa has), so
// the peer needs neither a loader library nor libOpenGL's exported symbols.
struct Gl {
    PFNGLGETSTRINGPROC GetString = nullptr;
    PFNGLGETERRORPROC GetError = nullptr;
    PFNGLVIEWPORTPROC Viewport = nullptr;
    PFNGLENABLEPROC Enable = nullptr;
    PFNGLDISABLEPROC Disable = nullptr;
    PFNGLFRONTFACEPROC FrontFace = nullptr;
    PFNGLCULLFACEPROC CullFace = nullptr;
    PFNGLDEPTHFUNCPROC DepthFunc = nullptr;
    PFNGLCLEARBUFFERFVPROC ClearBufferfv = nullptr;
    PFNGLCLEARBUFFERUIVPROC ClearBufferuiv = nullptr;
    PFNGLFINISHPROC Finish = nullptr;
    PFNGLREADPIXELSPROC ReadPixels = nullptr;
    PFNGLREADBUFFERPROC ReadBuffer = nullptr;
    PFNGLPIXELSTOREIPROC PixelStorei = nullptr;
    PFNGLGENFRAMEBUFFERSPROC GenFramebuffers = nullptr;
    PFNGLDELETEFRAMEBUFFERSPROC DeleteFramebuffers = nullptr;
    PFNGLBINDFRAMEBUFFERPROC BindFramebuffer = nullptr;
    PFNGLFRAMEBUFFERRENDERBUFFERPROC FramebufferRenderbuffer = nullptr;
    PFNGLCHECKFRAMEBUFFERSTATUSPROC CheckFramebufferStatus = nullptr;
    PFNGLDRAWBUFFERSPROC DrawBuffers = nullptr;
    PFNGLGENRENDERBUFFERSPROC GenRenderbuffers = nullptr;
    PFNGLDELETERENDERBUFFERSPROC DeleteRenderbuffers = nullptr;
    PFNGLBINDRENDERBUFFERPROC BindRenderbuffer = nullptr;
    PFNGLRENDERBUFFERSTORAGEPROC RenderbufferStorage = nullptr;
    PFNGLCREATESHADERPROC CreateShader = nullptr;
    PFNGLSHADERSOURCEPROC ShaderSource = nullptr;
    PFNGLCOMPILESHADERPROC CompileShader = nullptr;
    PFNGLGETSHADERIVPROC GetShaderiv = nullptr;
    PFNGLGETSHADERINFOLOGPROC GetShaderInfoLog = nullptr;
    PFNGLDELETESHADERPROC DeleteShader = nullptr;
    PFNGLCREATEPROGRAMPROC CreateProgram = nullptr;
    PFNGLATTACHSHADERPROC AttachShader = nullptr;
    PFNGLLINKPROGRAMPROC LinkProgram = nullptr;
    PFNGLGETPROGRAMIVPROC GetProgramiv = nullptr;
    PFNGLGETPROGRAMINFOLOGPROC GetProgramInfoLog = nullptr;
    PFNGLUSEPROGRAMPROC UseProgram = nullptr;
    PFNGLDELETEPROGRAMPROC DeleteProgram = nullptr;
    PFNGLGETUNIFORMLOCATIONPROC GetUniformLocation = nullptr;
    PFNGLUNIFORM1IPROC Uniform1i = nullptr;
    PFNGLUNIFORM1UIPROC Uniform1ui = nullptr;
    PFNGLUNIFORM1FPROC Uniform1f = nullptr;
    PFNGLUNIFORM1IVPROC Uniform1iv = nullptr;
    PFNGLUNIFORM1FVPROC Uniform1fv = nullptr;
    PFNGLUNIFORM3FVPROC Uniform3fv = nullptr;
    PFNGLUNIFORM4FVPROC Uniform4fv = nullptr;
    PFNGLUNIFORMMATRIX3FVPROC UniformMatrix3fv = nullptr;
    PFNGLUNIFORMMATRIX4FVPROC UniformMatrix4fv = nullptr;
    PFNGLGENVERTEXARRAYSPROC GenVertexArrays = nullptr;
    PFNGLDELETEVERTEXARRAYSPROC DeleteVertexArrays = nullptr;
    PFNGLBINDVERTEXARRAYPROC BindVertexArray = nullptr;
    PFNGLGENBUFFERSPROC GenBuffers = nullptr;
    PFNGLDELETEBUFFERSPROC DeleteBuffers = nullptr;
    PFNGLBINDBUFFERPROC BindBuffer = nullptr;
    PFNGLBUFFERDATAPROC BufferData = nullptr;
    PFNGLVERTEXATTRIBPOINTERPROC VertexAttribPointer = nullptr;
    PFNGLENABLEVERTEXATTRIBARRAYPROC EnableVertexAttribArray = nullptr;
    PFNGLVERTEXATTRIB4FPROC VertexAttrib4f = nullptr;
    PFNGLDRAWELEMENTSPROC DrawElements = nullptr;
    PFNGLGENTEXTURESPROC GenTextures = nullptr;
    PFNGLDELETETEXTURESPROC DeleteTextures = nullptr;
    PFNGLBINDTEXTUREPROC BindTexture = nullptr;
    PFNGLACTIVETEXTUREPROC ActiveTexture = nullptr;
    PFNGLTEXIMAGE2DPROC TexImage2D = nullptr;
    PFNGLTEXPARAMETERIPROC TexParameteri = nullptr;
    PFNGLGENSAMPLERSPROC GenSamplers = nullptr;
    PFNGLDELETESAMPLERSPROC DeleteSamplers = nullptr;
    PFNGLSAMPLERPARAMETERIPROC SamplerParameteri = nullptr;
    PFNGLBINDSAMPLERPROC BindSampler = nullptr;

    template <class Fn>
    static void get(Fn& fn, const char* name) {
        fn = reinterpret_cast<Fn>(eglGetProcAddress(name));
        if (!fn) throw std::runtime_error(std::string("llvmpipe: eglGetProcAddress(") + name + ") failed");
    }

    void load() {
        get(GetString, "glGetString");
        get(GetError, "glGetError");
        get(Viewport, "glViewport");
        get(Enable, "glEnable");
        get(Disable, "glDisable");
        get(FrontFace, "glFrontFace");
        get(CullFace, "glCullFace");
        get(DepthFunc, "glDepthFunc");
        get(ClearBufferfv, "glClearBufferfv");
        get(ClearBufferuiv, "glClearBufferuiv");
        get(Finish, "glFinish");
        get(ReadPixels, "glReadPixels");
        get(ReadBuffer, "glReadBuffer");
        get(PixelStorei, "glPixelStorei");
        get(GenFramebuffers, "glGenFramebuffers");
        get(DeleteFramebuffers, "glDeleteFramebuffers");
        get(BindFramebuffer, "glBindFramebuffer");
        get(FramebufferRenderbuffer, "glFramebufferRenderbuffer");
        get(CheckFramebufferStatus, "glCheckFramebufferStatus");
        get(DrawBuffers, "glDrawBuffers");
        get(GenRenderbuffers, "glGenRenderbuffers");
        get(DeleteRenderbuffers, "glDeleteRenderbuffers");
        get(BindRenderbuffer, "glBindRenderbuffer");
        get(RenderbufferStorage, "glRenderbufferStorage");
        get(CreateShader, "glCreateShader");
        get(ShaderSource, "glShaderSource");
        get(CompileShader, "glCompileShader");
        get(GetShaderiv, "glGetShaderiv");
        get(GetShaderInfoLog, "glGetShaderInfoLog");
        get(DeleteShader, "glDeleteShader");
        get(CreateProgram, "glCreateProgram");
        get(AttachShader, "glAttachShader");
        get(LinkProgram, "glLinkProgram");
        get(GetProgramiv, "glGetProgramiv");
        get(GetProgramInfoLog, "glGetProgramInfoLog");
        get(UseProgram, "glUseProgram");
        get(DeleteProgram, "glDeleteProgram");
        get(GetUniformLocation, "glGetUniformLocation");
        get(Uniform1i, "glUniform1i");
        get(Uniform1ui, "glUniform1ui");
        get(Uniform1f, "glUniform1f");
        get(Uniform1iv, "glUniform1iv");
        get(Uniform1fv, "glUniform1fv");
        get(Uniform3fv, "glUniform3fv");
        get(Uniform4fv, "glUniform4fv");
        get(UniformMatrix3fv, "glUniformMatrix3fv");
        get(UniformMatrix4fv, "glUniformMatrix4fv");
        get(GenVertexArrays, "glGenVertexArrays");
        get(DeleteVertexArrays, "glDeleteVertexArrays");
        get(BindVertexArray, "glBindVertexArray");
        get(GenBuffers, "glGenBuffers");
        get(DeleteBuffers, "glDeleteBuffers");
        get(BindBuffer, "glBindBuffer");
        get(BufferData, "glBufferData");
        get(VertexAttribPointer, "glVertexAttribPointer");
        get(EnableVertexAttribArray, "glEnableVertexAttribArray");
        get(VertexAttrib4f, "glVertexAttrib4f");
        get(DrawElements, "glDrawElements");
        get(GenTextures, "glGenTextures");
        get(DeleteTextures, "glDeleteTextures");
        get(BindTexture, "glBindTexture");
        get(ActiveTexture, "glActiveTexture");
        get(TexImage2D, "glTexImage2D");
        get(TexParameteri, "glTexParameteri");
        get(GenSamplers, "glGenSamplers");
        get(DeleteSamplers, "glDeleteSamplers");
        get(SamplerParameteri, "glSamplerParameteri");
        get(BindSampler, "glBindSampler");
    }

    void check(const char* what) const {
        const GLenum e = GetError();
        if (e != GL_NO_ERROR) {
            char code[16];
            std::snprintf(code, sizeof code, "0x%04x", unsigned(e));
            throw std::runtime_error(std::string("llvmpipe: GL error ") + code + " after " + what);
        }
    }
};

// --- Shaders ---
// Vertex attribute locations, shared by the VAO setup and the GLSL below.
constexpr GLuint kAttrPosition = 0, kAttrNormal = 1, kAttrUv0 = 2, kAttrUv1 = 3, kAttrColor = 4;
constexpr int kMaxLights = 32;  // uniform array size; more lights fail loudly

constexpr const char* kVertexShader = R"(#version 450 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv0;
layout(location = 3) in vec2 aUv1;
layout(location = 4) in vec4 aColor;

uniform mat4 uObjectToClip;      // Tessera's float x, w, y negated; glTF's z (GL depth)
uniform mat4 uObjectToEyeWorld;  // world, translated so that the eye is the origin
uniform mat3 uNormalToWorld;

out vec3 vPosRel;
out vec3 vNormal;      // normalize(N * n_i), or 0 where that is unusable
out float vBadNormal;  // 1 at a vertex with an unusable normal: > 0 inside its triangles
out vec2 vUv0;
out vec2 vUv1;
out vec4 vColor;

bool usable(vec3 v) { return !any(isnan(v)) && !any(isinf(v)) && any(notEqual(v, vec3(0.0))); }

void main() {
    gl_Position = uObjectToClip * vec4(aPosition, 1.0);
    vPosRel = (uObjectToEyeWorld * vec4(aPosition, 1.0)).xyz;
    vec3 n = uNormalToWorld * aNormal;
    bool ok = usable(n);
    vNormal = ok ? normalize(n) : vec3(0.0);
    vBadNormal = ok ? 0.0 : 1.0;
    vUv0 = aUv0;
    vUv1 = aUv1;
    vColor = aColor;
}
)";

// conventions.md "Shading", line by line as core/shade.cpp, core/blinn_phong.h and
// scene/material.cpp do it. GL's interpolation is perspective-correct, which is what the
// contract's shared barycentrics compute, so the varyings are the contract's sums.
constexpr const char* kFragmentShader = R"(#version 450 core
const int kMaxLights = 32;
const float kFltMax = 3.402823466e38;

in vec3 vPosRel;
in vec3 vNormal;
in float vBadNormal;
in vec2 vUv0;
in vec2 vUv1;
in vec4 vColor;

layout(location = 0) out vec4 oColor;
layout(location = 1) out uint oInstId;
layout(location = 2) out uint oPrimId;

uniform uint uInstId;
uniform bool uHasNormals;
uniform bool uDoubleSided;
uniform bool uPerspective;
uniform vec3 uForward;

uniform vec4 uBaseColorFactor;
uniform float uMetallicFactor;
uniform float uRoughnessFactor;
uniform vec3 uEmitted;  // emissiveFactor * KHR_materials_emissive_strength
uniform bool uHasBaseTex;
uniform bool uHasMrTex;
uniform bool uHasEmTex;
uniform int uBaseTexCoord;
uniform int uMrTexCoord;
uniform int uEmTexCoord;
uniform mat3 uBaseUvTransform;
uniform mat3 uMrUvTransform;
uniform mat3 uEmUvTransform;
uniform sampler2D uBaseTex;
uniform sampler2D uMrTex;
uniform sampler2D uEmTex;

uniform int uLightCount;
uniform int uLightType[kMaxLights];  // 0 directional, 1 point, 2 spot
uniform vec3 uLightRadiance[kMaxLights];
uniform vec3 uLightPosRel[kMaxLights];
uniform vec3 uLightDir[kMaxLights];  // unit, the way the light travels
uniform float uLightRange[kMaxLights];
uniform float uLightCosOuter[kMaxLights];
uniform float uLightCosInner[kMaxLights];

bool usable(vec3 v) { return !any(isnan(v)) && !any(isinf(v)) && any(notEqual(v, vec3(0.0))); }

vec4 sampleRef(sampler2D tex, int set, mat3 uvTransform) {
    vec2 uv = set == 1 ? vUv1 : vUv0;
    return texture(tex, (uvTransform * vec3(uv, 1.0)).xy);
}

vec3 blinnPhong(vec3 n, vec3 toLight, vec3 toEye, vec3 radiance, vec3 rd, vec3 rs, float h) {
    float nLen = length(n), lLen = length(toLight), eLen = length(toEye);
    if (!(nLen > 0.0) || !(lLen > 0.0)) return vec3(0.0);
    vec3 l = toLight / lLen;
    float nDotL = dot(n, l);
    vec3 result = radiance * rd * max(0.0, nDotL / nLen);
    if (nDotL > 0.0 && eLen > 0.0) {
        vec3 b = (l + toEye / eLen) / 2.0;
        float bLen = length(b);
        if (bLen > 0.0) result += radiance * rs * pow(max(0.0, dot(n, b) / (nLen * bLen)), h);
    }
    return result;
}

float finiteOrClamped(float v) { return isnan(v) ? 0.0 : clamp(v, -kFltMax, kFltMax); }

void main() {
    vec3 toEye = uPerspective ? -vPosRel : -uForward;

    // Shading normal: interpolated unit vertex normals, else the face normal, which points
    // to the triangle's front side (towards the eye on a front face).
    vec3 n = vec3(0.0);
    bool haveNormal = false;
    if (uHasNormals && vBadNormal == 0.0) {
        n = vNormal;
        haveNormal = usable(n);
    }
    if (!haveNormal) {
        n = cross(dFdx(vPosRel), dFdy(vPosRel));
        float side = dot(n, toEye);
        if (gl_FrontFacing ? side < 0.0 : side > 0.0) n = -n;
        if (!usable(n)) n = -uForward;
    }
    n = normalize(n);
    if (uDoubleSided && !gl_FrontFacing) n = -n;

    // Material mapping (scene/material.cpp evaluateMaterial).
    vec4 base = uBaseColorFactor * vColor;
    if (uHasBaseTex) base *= sampleRef(uBaseTex, uBaseTexCoord, uBaseUvTransform);
    float metallic = uMetallicFactor, roughness = uRoughnessFactor;
    if (uHasMrTex) {
        vec4 mr = sampleRef(uMrTex, uMrTexCoord, uMrUvTransform);
        metallic *= mr.b;
        roughness *= mr.g;
    }
    metallic = clamp(metallic, 0.0, 1.0);
    roughness = clamp(roughness, 0.0, 1.0);
    vec3 emitted = uEmitted;
    if (uHasEmTex) emitted *= sampleRef(uEmTex, uEmTexCoord, uEmUvTransform).rgb;
    vec3 rd = base.rgb * (1.0 - metallic);
    vec3 ra = base.rgb;
    vec3 rs = mix(vec3(0.04), base.rgb, metallic);
    float alpha = roughness * roughness;
    float alpha2 = alpha * alpha;
    float h = alpha2 > 0.0 ? clamp(2.0 / alpha2 - 2.0, 1.0, 10000.0) : 10000.0;

    vec3 rgb = 0.05 * ra + emitted;
    for (int i = 0; i < uLightCount; ++i) {
        vec3 radiance = uLightRadiance[i];
        vec3 toLight;
        if (uLightType[i] == 0) {
            toLight = -uLightDir[i];
        } else {
            toLight = uLightPosRel[i] - vPosRel;
            float d = length(toLight);
            if (!(d > 0.0)) continue;  // a light at the point contributes nothing
            float scale = 1.0 / max(d * d, 1e-8);
            if (uLightRange[i] > 0.0) {
                float q = d / uLightRange[i];
                scale *= clamp(1.0 - q * q * q * q, 0.0, 1.0);
            }
            if (uLightType[i] == 2) {
                float cosTheta = dot(uLightDir[i], -toLight / d);
                float t = clamp((cosTheta - uLightCosOuter[i]) /
                                    max(1e-3, uLightCosInner[i] - uLightCosOuter[i]), 0.0, 1.0);
                scale *= t * t;
            }
            if (scale == 0.0) continue;
            radiance *= scale;
        }
        rgb += blinnPhong(n, toLight, toEye, radiance, rd, rs, h);
    }
    oColor = vec4(finiteOrClamped(rgb.r), finiteOrClamped(rgb.g), finiteOrClamped(rgb.b), 1.0);
    oInstId = uInstId;
    oPrimId = uint(gl_PrimitiveID);  // index within the draw's triangle list = primId
}
)";

GLuint compileShader(const Gl& gl, GLenum type, const char* source) {
    const GLuint s = gl.CreateShader(type);
    gl.ShaderSource(s, 1, &source, nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096] = {};
        gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
        throw std::runtime_error(std::string("llvmpipe: ") +
                                 (type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                                 " shader does not compile: " + log);
    }
    return s;
}

GLuint linkProgram(const Gl& gl) {
    const GLuint vs = compileShader(gl, GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compileShader(gl, GL_FRAGMENT_SHADER, kFragmentShader);
    const GLuint p = gl.CreateProgram();
    gl.AttachShader(p, vs);
    gl.AttachShader(p, fs);
    gl.LinkProgram(p);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096] = {};
        gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
        throw std::runtime_error(std::string("llvmpipe: program does not link: ") + log);
    }
    return p;
}

// Uniform locations of the program, looked up once.
struct Uniforms {
    GLint objectToClip, objectToEyeWorld, normalToWorld;
    GLint instId, hasNormals, doubleSided, perspective, forward;
    GLint baseColorFactor, metallicFactor, roughnessFactor, emitted;
    GLint hasBaseTex, hasMrTex, hasEmTex, baseTexCoord, mrTexCoord, emTexCoord;
    GLint baseUvTransform, mrUvTransform, emUvTransform, baseTex, mrTex, emTex;
    GLint lightCount, lightType, lightRadiance, lightPosRel, lightDir, lightRange, lightCosOuter,
        lightCosInner;

    void find(const Gl& gl, GLuint p) {
        auto at = [&](const char* name) { return gl.GetUniformLocation(p, name); };
        objectToClip = at("uObjectToClip");
        objectToEyeWorld = at("uObjectToEyeWorld");
        normalToWorld = at("uNormalToWorld");
        instId = at("uInstId");
        hasNormals = at("uHasNormals");
        doubleSided = at("uDoubleSided");
        perspective = at("uPerspective");
        forward = at("uForward");
        baseColorFactor = at("uBaseColorFactor");
        metallicFactor = at("uMetallicFactor");
        roughnessFactor = at("uRoughnessFactor");
        emitted = at("uEmitted");
        hasBaseTex = at("uHasBaseTex");
        hasMrTex = at("uHasMrTex");
        hasEmTex = at("uHasEmTex");
        baseTexCoord = at("uBaseTexCoord");
        mrTexCoord = at("uMrTexCoord");
        emTexCoord = at("uEmTexCoord");
        baseUvTransform = at("uBaseUvTransform");
        mrUvTransform = at("uMrUvTransform");
        emUvTransform = at("uEmUvTransform");
        baseTex = at("uBaseTex");
        mrTex = at("uMrTex");
        emTex = at("uEmTex");
        lightCount = at("uLightCount");
        lightType = at("uLightType");
        lightRadiance = at("uLightRadiance");
        lightPosRel = at("uLightPosRel");
        lightDir = at("uLightDir");
        lightRange = at("uLightRange");
        lightCosOuter = at("uLightCosOuter");
        lightCosInner = at("uLightCosInner");
    }
};

// The GL clip-space matrix of one draw: rows x, w of Tessera's float objectToClip as they
// are, row y negated (an exact operation), and row z from glTF's projection (GL's depth
// convention, z_ndc in [-1, 1]) evaluated in double and rounded once.
// Negating y turns GL's lower-left window convention into the contract's y-down one, so
// llvmpipe's fill rule becomes the contract's top-left rule (dependencies.md).
glm::mat4 glObjectToClip(const FrameGeometry& g, const scene::Draw& draw, const glm::mat4& objectToClip,
                         double orthoFar) {
    const CameraSetup& c = g.camera;
    const double n = c.znear;
    glm::dvec4 zRowView(0.0);  // acts on view-space (x, y, z, 1)
    if (c.projection == scene::Projection::Perspective) {
        if (c.infiniteFar()) {
            zRowView = {0.0, 0.0, -1.0, -2.0 * n};
        } else {
            const double f = c.zfar;
            zRowView = {0.0, 0.0, (f + n) / (n - f), 2.0 * f * n / (n - f)};
        }
    } else {
        const double f = c.infiniteFar() ? orthoFar : c.zfar;
        zRowView = {0.0, 0.0, 2.0 / (n - f), (f + n) / (n - f)};
    }
    const glm::dvec4 zRowObject = zRowView * (g.matrices.worldToView * draw.world);
    glm::mat4 m = objectToClip;
    for (int col = 0; col < 4; ++col) {
        m[col][1] = -m[col][1];
        m[col][2] = float(zRowObject[col]);
    }
    return m;
}

GLint glWrap(scene::WrapMode mode) {
    switch (mode) {
        case scene::WrapMode::ClampToEdge: return GL_CLAMP_TO_EDGE;
        case scene::WrapMode::MirroredRepeat: return GL_MIRRORED_REPEAT;
        default: return GL_REPEAT;
    }
}

// One primitive's GPU copy, shared by every draw of it.
struct GpuPrimitive {
    GLuint vao = 0;
    std::vector<GLuint> buffers;
    GLsizei indexCount = 0;
    bool hasNormals = false, hasUv0 = false, hasUv1 = false, hasColors = false;
};

// Everything the context owns; torn down before the display is terminated.
struct Context {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    Gl gl;
    GLuint program = 0, framebuffer = 0;
    std::array<GLuint, 4> renderbuffers{};
    std::vector<GpuPrimitive> primitives;
    std::vector<GLuint> textures;          // parallel to Scene::images, 0 = unused
    std::map<std::pair<GLint, GLint>, GLuint> samplers;  // by (wrap s, wrap t)

    ~Context() {
        if (context != EGL_NO_CONTEXT) {
            for (GpuPrimitive& p : primitives) {
                if (p.vao) gl.DeleteVertexArrays(1, &p.vao);
                if (!p.buffers.empty()) gl.DeleteBuffers(GLsizei(p.buffers.size()), p.buffers.data());
            }
            for (GLuint t : textures)
                if (t) gl.DeleteTextures(1, &t);
            for (auto& [wrap, s] : samplers) gl.DeleteSamplers(1, &s);
            if (framebuffer) gl.DeleteFramebuffers(1, &framebuffer);
            if (renderbuffers[0]) gl.DeleteRenderbuffers(GLsizei(renderbuffers.size()), renderbuffers.data());
            if (program) gl.DeleteProgram(program);
            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            eglDestroyContext(display, context);
        }
        if (display != EGL_NO_DISPLAY) eglTerminate(display);
    }
};

void createContext(Context& ctx) {
    ctx.display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (ctx.display == EGL_NO_DISPLAY)
        throw std::runtime_error("llvmpipe: eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA) failed");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(ctx.display, &major, &minor))
        throw std::runtime_error("llvmpipe: eglInitialize failed (error " + std::to_string(eglGetError()) + ")");
    if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error("llvmpipe: eglBindAPI(EGL_OPENGL_API) failed");

    // No surface at all: the context renders into our FBO only.
    const char* extensions = eglQueryString(ctx.display, EGL_EXTENSIONS);
    EGLConfig config = EGL_NO_CONFIG_KHR;
    if (!extensions || !std::strstr(extensions, "EGL_KHR_no_config_context")) {
        const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
        EGLint count = 0;
        if (!eglChooseConfig(ctx.display, want, &config, 1, &count) || count < 1)
            throw std::runtime_error("llvmpipe: no EGL config for desktop OpenGL");
    }
    const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                 EGL_NONE};
    ctx.context = eglCreateContext(ctx.display, config, EGL_NO_CONTEXT, attributes);
    if (ctx.context == EGL_NO_CONTEXT)
        throw std::runtime_error("llvmpipe: no OpenGL 4.5 core context (error " +
                                 std::to_string(eglGetError()) + ")");
    if (!eglMakeCurrent(ctx.display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx.context))
        throw std::runtime_error("llvmpipe: eglMakeCurrent without a surface failed");
    ctx.gl.load();
}

// FBO of the contract's targets: RGBA32F colour, instId and primId as R32UI, D32F depth.
void createFramebuffer(Context& ctx, int width, int height) {
    const Gl& gl = ctx.gl;
    gl.GenFramebuffers(1, &ctx.framebuffer);
    gl.BindFramebuffer(GL_FRAMEBUFFER, ctx.framebuffer);
    gl.GenRenderbuffers(GLsizei(ctx.renderbuffers.size()), ctx.renderbuffers.data());
    const GLenum formats[4] = {GL_RGBA32F, GL_R32UI, GL_R32UI, GL_DEPTH_COMPONENT32F};
    const GLenum points[4] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2,
                              GL_DEPTH_ATTACHMENT};
    for (int i = 0; i < 4; ++i) {
        gl.BindRenderbuffer(GL_RENDERBUFFER, ctx.renderbuffers[size_t(i)]);
        gl.RenderbufferStorage(GL_RENDERBUFFER, formats[i], width, height);
        gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, points[i], GL_RENDERBUFFER, ctx.renderbuffers[size_t(i)]);
    }
    const GLenum drawBuffers[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    gl.DrawBuffers(3, drawBuffers);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("llvmpipe: framebuffer RGBA32F + 2x R32UI + D32F is incomplete");
    gl.check("framebuffer setup");
}

template <class T>
GLuint uploadArray(const Gl& gl, GLenum target, const std::vector<T>& data) {
    GLuint buffer = 0;
    gl.GenBuffers(1, &buffer);
    gl.BindBuffer(target, buffer);
    gl.BufferData(target, GLsizeiptr(data.size() * sizeof(T)), data.data(), GL_STATIC_DRAW);
    return buffer;
}

void uploadScene(Context& ctx, const scene::Scene& scene) {
    const Gl& gl = ctx.gl;
    ctx.primitives.resize(scene.primitives.size());
    std::vector<bool> wanted(scene.primitives.size(), false);
    for (const scene::Draw& d : scene.draws) wanted[d.primitive] = true;
    for (size_t p = 0; p < scene.primitives.size(); ++p) {
        const scene::Primitive& prim = scene.primitives[p];
        if (!wanted[p] || prim.indices.empty() || prim.positions.empty()) continue;
        const scene::Material& material =
            prim.material >= 0 ? scene.materials[size_t(prim.material)] : scene::Material{};
        GpuPrimitive& gp = ctx.primitives[p];
        gl.GenVertexArrays(1, &gp.vao);
        gl.BindVertexArray(gp.vao);
        auto attribute = [&](GLuint location, GLint components, auto& data) {
            gp.buffers.push_back(uploadArray(gl, GL_ARRAY_BUFFER, data));
            gl.VertexAttribPointer(location, components, GL_FLOAT, GL_FALSE, 0, nullptr);
            gl.EnableVertexAttribArray(location);
        };
        attribute(kAttrPosition, 3, prim.positions);
        // Only what shading reads is fetched, as Tessera's shade reads only those.
        gp.hasNormals = !prim.normals.empty();
        if (gp.hasNormals) attribute(kAttrNormal, 3, prim.normals);
        gp.hasUv0 = !prim.uv0.empty() && scene::materialUsesUv(material, 0);
        if (gp.hasUv0) attribute(kAttrUv0, 2, prim.uv0);
        gp.hasUv1 = !prim.uv1.empty() && scene::materialUsesUv(material, 1);
        if (gp.hasUv1) attribute(kAttrUv1, 2, prim.uv1);
        gp.hasColors = !prim.colors.empty();
        if (gp.hasColors) attribute(kAttrColor, 4, prim.colors);
        gp.buffers.push_back(uploadArray(gl, GL_ELEMENT_ARRAY_BUFFER, prim.indices));
        gp.indexCount = GLsizei(prim.indices.size());
    }
    gl.BindVertexArray(0);

    // Float RGBA level 0 only, bilinear: the contract's filtering (GL's texel centres are
    // the contract's (i + 0.5) / size). Images arrive already decoded to linear.
    ctx.textures.assign(scene.images.size(), 0);
    auto useImage = [&](const scene::TextureRef& ref) {
        if (!ref.present() || size_t(ref.image) >= scene.images.size() || ctx.textures[size_t(ref.image)]) return;
        const scene::Image& image = scene.images[size_t(ref.image)];
        GLuint t = 0;
        gl.GenTextures(1, &t);
        gl.BindTexture(GL_TEXTURE_2D, t);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        std::vector<glm::vec4> texels(image.texelCount());  // Image::texel's floats, uploaded as such
        for (size_t i = 0; i < texels.size(); ++i) texels[i] = image.texel(i);
        gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, image.width, image.height, 0, GL_RGBA, GL_FLOAT,
                      texels.data());
        ctx.textures[size_t(ref.image)] = t;
    };
    auto useSampler = [&](const scene::TextureRef& ref) {
        if (!ref.present()) return;
        const auto key = std::make_pair(glWrap(ref.wrapS), glWrap(ref.wrapT));
        if (ctx.samplers.count(key)) return;
        GLuint s = 0;
        gl.GenSamplers(1, &s);
        gl.SamplerParameteri(s, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        gl.SamplerParameteri(s, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        gl.SamplerParameteri(s, GL_TEXTURE_WRAP_S, key.first);
        gl.SamplerParameteri(s, GL_TEXTURE_WRAP_T, key.second);
        ctx.samplers[key] = s;
    };
    for (const scene::Draw& d : scene.draws) {
        const scene::Material& m = scene.materialOf(d);
        for (const scene::TextureRef* ref : {&m.baseColorTexture, &m.metallicRoughnessTexture, &m.emissiveTexture}) {
            useImage(*ref);
            useSampler(*ref);
        }
    }
    gl.check("upload");
}

// Per-draw constants, computed before timing (Tessera's transform stage computes the same
// matrices inside its frame, a negligible cost next to the vertices).
struct DrawState {
    glm::mat4 objectToClip, objectToEyeWorld;
    glm::mat3 normalToWorld;
    const scene::Material* material = nullptr;
    const GpuPrimitive* primitive = nullptr;
    uint32_t instId = 0;
    bool mirrored = false;
};

void bindTexture(const Context& ctx, const scene::TextureRef& ref, int unit) {
    if (!ref.present() || size_t(ref.image) >= ctx.textures.size()) return;
    const Gl& gl = ctx.gl;
    gl.ActiveTexture(GLenum(GL_TEXTURE0 + unit));
    gl.BindTexture(GL_TEXTURE_2D, ctx.textures[size_t(ref.image)]);
    gl.BindSampler(GLuint(unit), ctx.samplers.at({glWrap(ref.wrapS), glWrap(ref.wrapT)}));
}

void setMaterial(const Context& ctx, const Uniforms& u, const scene::Material& m) {
    const Gl& gl = ctx.gl;
    gl.Uniform4fv(u.baseColorFactor, 1, &m.baseColorFactor[0]);
    gl.Uniform1f(u.metallicFactor, m.metallicFactor);
    gl.Uniform1f(u.roughnessFactor, m.roughnessFactor);
    const glm::vec3 emitted = m.emissiveFactor * m.emissiveStrength;
    gl.Uniform3fv(u.emitted, 1, &emitted[0]);
    const scene::TextureRef* refs[3] = {&m.baseColorTexture, &m.metallicRoughnessTexture, &m.emissiveTexture};
    const GLint has[3] = {u.hasBaseTex, u.hasMrTex, u.hasEmTex};
    const GLint set[3] = {u.baseTexCoord, u.mrTexCoord, u.emTexCoord};
    const GLint xf[3] = {u.baseUvTransform, u.mrUvTransform, u.emUvTransform};
    for (int i = 0; i < 3; ++i) {
        const bool present = refs[i]->present() && size_t(refs[i]->image) < ctx.textures.size();
        gl.Uniform1i(has[i], present ? 1 : 0);
        if (!present) continue;
        gl.Uniform1i(set[i], refs[i]->texCoord ? 1 : 0);
        gl.UniformMatrix3fv(xf[i], 1, GL_FALSE, &refs[i]->uvTransform[0][0]);
        bindTexture(ctx, *refs[i], i);
    }
}

// --- Child-process protocol ---

nlohmann::json cameraToJson(const CameraSetup& c) {
    // nlohmann writes doubles with round-trip precision, so the worker gets the same bits.
    return {{"projection", int(c.projection)},
            {"eye", {c.eye.x, c.eye.y, c.eye.z}},
            {"target", {c.target.x, c.target.y, c.target.z}},
            {"up", {c.up.x, c.up.y, c.up.z}},
            {"yfov", c.yfov},
            {"ymag", c.ymag},
            {"znear", c.znear},
            {"zfar", c.zfar},
            {"width", c.width},
            {"height", c.height},
            {"source", c.source}};
}

CameraSetup cameraFromJson(const nlohmann::json& j) {
    CameraSetup c;
    c.projection = scene::Projection(j.at("projection").get<int>());
    auto v3 = [&](const char* k) {
        const auto& a = j.at(k);
        return glm::dvec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
    };
    c.eye = v3("eye");
    c.target = v3("target");
    c.up = v3("up");
    c.yfov = j.at("yfov").get<double>();
    c.ymag = j.at("ymag").get<double>();
    c.znear = j.at("znear").get<double>();
    c.zfar = j.at("zfar").get<double>();
    c.width = j.at("width").get<int>();
    c.height = j.at("height").get<int>();
    c.source = j.at("source").get<std::string>();
    return c;
}

template <class T>
void writeRaw(std::ofstream& out, const std::vector<T>& v) {
    out.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(T)));
}

template <class T>
void readRaw(std::ifstream& in, std::vector<T>& v, size_t count) {
    v.resize(count);
    in.read(reinterpret_cast<char*>(v.data()), std::streamsize(count * sizeof(T)));
}

}  // namespace

LlvmpipeResult renderWithLlvmpipe(const scene::Scene& scene, const CameraSetup& camera, int frames,
                                  bool readback) {
    LlvmpipeResult r;
    const char* lp = std::getenv("LP_NUM_THREADS");
    r.lpNumThreads = lp ? lp : "(unset)";
    const int W = camera.width, H = camera.height;

    const auto tContext = Clock::now();
    Context ctx;
    createContext(ctx);
    const Gl& gl = ctx.gl;
    const char* renderer = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
    const char* version = reinterpret_cast<const char*>(gl.GetString(GL_VERSION));
    r.glRenderer = renderer ? renderer : "";
    r.glVersion = version ? version : "";
    if (r.glRenderer.find("llvmpipe") == std::string::npos)
        throw std::runtime_error("llvmpipe: GL_RENDERER is '" + r.glRenderer +
                                 "', not llvmpipe; the peer must be Mesa's llvmpipe (libgl1-mesa-dri)");
    ctx.program = linkProgram(gl);
    Uniforms u{};
    u.find(gl, ctx.program);
    createFramebuffer(ctx, W, H);
    gl.Viewport(0, 0, W, H);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);  // strictly nearer wins; on ties the earlier triangle keeps the pixel
    gl.Disable(GL_DITHER);
    gl.Disable(GL_BLEND);
    r.contextMs = msSince(tContext);

    const auto tUpload = Clock::now();
    uploadScene(ctx, scene);
    r.uploadMs = msSince(tUpload);

    // The frame's constants: the same FrameGeometry every backend gets.
    const FrameGeometry g = transformVertices(scene, camera);
    if (g.lights.size() > size_t(kMaxLights))
        throw std::runtime_error("llvmpipe: the scene has " + std::to_string(g.lights.size()) +
                                 " lights; the peer's shader takes at most " + std::to_string(kMaxLights));
    double orthoFar = 0.0;  // glTF's orthographic matrix needs a far plane: one behind the scene
    if (camera.projection == scene::Projection::Orthographic && camera.infiniteFar()) {
        const Bounds b = sceneBounds(scene);
        const glm::dvec3 lo = b.empty ? glm::dvec3(-1.0) : glm::dvec3(b.min);
        const glm::dvec3 hi = b.empty ? glm::dvec3(1.0) : glm::dvec3(b.max);
        orthoFar = camera.znear + 2.0 * (glm::length(camera.eye - 0.5 * (lo + hi)) + glm::length(hi - lo)) + 1.0;
    }
    std::vector<DrawState> draws;
    for (size_t d = 0; d < scene.draws.size(); ++d) {
        const scene::Draw& draw = scene.draws[d];
        const GpuPrimitive& gp = ctx.primitives[draw.primitive];
        if (!gp.vao) continue;
        DrawState s;
        s.objectToClip = glObjectToClip(g, draw, g.draws[d].objectToClip, orthoFar);
        s.objectToEyeWorld = g.draws[d].objectToEyeWorld;
        s.normalToWorld = g.draws[d].normalToWorld;
        s.material = &scene.materialOf(draw);
        s.primitive = &gp;
        s.instId = draw.instId;
        s.mirrored = draw.mirrored;
        r.texturesUsed = r.texturesUsed || s.material->baseColorTexture.present() ||
                         s.material->metallicRoughnessTexture.present() || s.material->emissiveTexture.present();
        draws.push_back(s);
    }
    std::vector<GLint> lightType;
    std::vector<glm::vec3> lightRadiance, lightPosRel, lightDir;
    std::vector<float> lightRange, lightCosOuter, lightCosInner;
    for (const FrameLight& l : g.lights) {
        lightType.push_back(GLint(l.type));
        lightRadiance.push_back(l.radiance);
        lightPosRel.push_back(l.positionRel);
        lightDir.push_back(l.direction);
        lightRange.push_back(l.range);
        lightCosOuter.push_back(l.cosOuter);
        lightCosInner.push_back(l.cosInner);
    }
    const GLsizei lightCount = GLsizei(g.lights.size());
    const bool perspective = camera.projection == scene::Projection::Perspective;

    // One frame: clear every target, all draws, glFinish (llvmpipe renders on glFinish's
    // fence at the latest, so the time covers the whole frame).
    const GLfloat zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    const GLuint noId[4] = {kNoId, kNoId, kNoId, kNoId};
    const GLfloat farDepth = 1.0f;
    auto frame = [&]() {
        gl.ClearBufferfv(GL_COLOR, 0, zero);
        gl.ClearBufferuiv(GL_COLOR, 1, noId);
        gl.ClearBufferuiv(GL_COLOR, 2, noId);
        gl.ClearBufferfv(GL_DEPTH, 0, &farDepth);
        gl.UseProgram(ctx.program);
        gl.Uniform1i(u.baseTex, 0);
        gl.Uniform1i(u.mrTex, 1);
        gl.Uniform1i(u.emTex, 2);
        gl.Uniform1i(u.perspective, perspective ? 1 : 0);
        gl.Uniform3fv(u.forward, 1, &g.forward[0]);
        gl.Uniform1i(u.lightCount, lightCount);
        gl.Uniform1iv(u.lightType, lightCount, lightType.data());
        gl.Uniform3fv(u.lightRadiance, lightCount, &lightRadiance[0][0]);
        gl.Uniform3fv(u.lightPosRel, lightCount, &lightPosRel[0][0]);
        gl.Uniform3fv(u.lightDir, lightCount, &lightDir[0][0]);
        gl.Uniform1fv(u.lightRange, lightCount, lightRange.data());
        gl.Uniform1fv(u.lightCosOuter, lightCount, lightCosOuter.data());
        gl.Uniform1fv(u.lightCosInner, lightCount, lightCosInner.data());
        for (const DrawState& s : draws) {
            gl.UniformMatrix4fv(u.objectToClip, 1, GL_FALSE, &s.objectToClip[0][0]);
            gl.UniformMatrix4fv(u.objectToEyeWorld, 1, GL_FALSE, &s.objectToEyeWorld[0][0]);
            gl.UniformMatrix3fv(u.normalToWorld, 1, GL_FALSE, &s.normalToWorld[0][0]);
            gl.Uniform1ui(u.instId, s.instId);
            gl.Uniform1i(u.hasNormals, s.primitive->hasNormals ? 1 : 0);
            gl.Uniform1i(u.doubleSided, s.material->doubleSided ? 1 : 0);
            setMaterial(ctx, u, *s.material);
            // The y flip mirrors the image, so the contract's front faces (counter-clockwise
            // as seen by the viewer) are clockwise in GL's window space; mirrored nodes swap.
            gl.FrontFace(s.mirrored ? GL_CCW : GL_CW);
            if (s.material->doubleSided) {
                gl.Disable(GL_CULL_FACE);
            } else {
                gl.Enable(GL_CULL_FACE);
                gl.CullFace(GL_BACK);
            }
            gl.BindVertexArray(s.primitive->vao);
            // Absent attributes read the current generic value (context state, not VAO).
            if (!s.primitive->hasNormals) gl.VertexAttrib4f(kAttrNormal, 0.0f, 0.0f, 0.0f, 0.0f);
            if (!s.primitive->hasUv0) gl.VertexAttrib4f(kAttrUv0, 0.0f, 0.0f, 0.0f, 1.0f);
            if (!s.primitive->hasUv1) gl.VertexAttrib4f(kAttrUv1, 0.0f, 0.0f, 0.0f, 1.0f);
            if (!s.primitive->hasColors) gl.VertexAttrib4f(kAttrColor, 1.0f, 1.0f, 1.0f, 1.0f);
            gl.DrawElements(GL_TRIANGLES, s.primitive->indexCount, GL_UNSIGNED_INT, nullptr);
        }
        gl.BindVertexArray(0);
        gl.Finish();
    };

    // Warm-up: the first draw JIT-compiles the shader variants (dependencies.md).
    const auto tWarm = Clock::now();
    frame();
    r.warmupMs = msSince(tWarm);
    gl.check("warm-up frame");
    for (int f = 0; f < frames; ++f) {
        const auto t0 = Clock::now();
        frame();
        r.frameMs.push_back(msSince(t0));
    }
    gl.check("timed frames");
    r.frameMsMedian = median(r.frameMs);
    r.frameMsMin = r.frameMs.empty() ? 0.0 : *std::min_element(r.frameMs.begin(), r.frameMs.end());

    if (readback) {
        // The y flip put the contract's row 0 at GL's row 0: no reordering needed.
        r.width = W;
        r.height = H;
        const size_t n = size_t(W) * size_t(H);
        r.rgba.resize(n * 4);
        r.instId.resize(n);
        r.primId.resize(n);
        gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
        gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
        gl.ReadPixels(0, 0, W, H, GL_RGBA, GL_FLOAT, r.rgba.data());
        gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
        gl.ReadPixels(0, 0, W, H, GL_RED_INTEGER, GL_UNSIGNED_INT, r.instId.data());
        gl.ReadBuffer(GL_COLOR_ATTACHMENT2);
        gl.ReadPixels(0, 0, W, H, GL_RED_INTEGER, GL_UNSIGNED_INT, r.primId.data());
        gl.check("readback");
    }
    return r;
}

int lpNumThreadsFor(int threads) { return threads <= 1 ? 0 : threads; }

LlvmpipeResult runLlvmpipeWorker(const std::string& selfExe, const std::string& sceneArgument,
                                 const CameraSetup& camera, int frames, bool readback, int lpNumThreads) {
    namespace fs = std::filesystem;
    std::string pattern = (fs::temp_directory_path() / "tessera-llvmpipe-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("llvmpipe: mkdtemp failed");
    const fs::path dir = pattern;
    struct Cleanup {
        fs::path dir;
        ~Cleanup() {
            std::error_code ec;
            fs::remove_all(dir, ec);
        }
    } cleanup{dir};
    {
        std::ofstream out(dir / "request.json");
        out << nlohmann::json{{"scene", sceneArgument}, {"camera", cameraToJson(camera)},
                              {"frames", frames}, {"readback", readback}}
                   .dump();
        if (!out) throw std::runtime_error("llvmpipe: cannot write " + (dir / "request.json").string());
    }

    // The child's environment: ours, with LP_NUM_THREADS set before Mesa ever starts, and
    // Mesa's software rasterizer forced (a machine with a GPU would otherwise get it).
    std::vector<std::string> env;
    bool vendorGiven = false;
    for (char** e = environ; *e; ++e) {
        const std::string entry = *e;
        if (entry.rfind("LP_NUM_THREADS=", 0) == 0 || entry.rfind("LIBGL_ALWAYS_SOFTWARE=", 0) == 0 ||
            entry.rfind("GALLIUM_DRIVER=", 0) == 0)
            continue;
        vendorGiven = vendorGiven || entry.rfind("__EGL_VENDOR_LIBRARY_FILENAMES=", 0) == 0;
        env.push_back(entry);
    }
    env.push_back("LP_NUM_THREADS=" + std::to_string(lpNumThreads));
    env.push_back("LIBGL_ALWAYS_SOFTWARE=1");
    env.push_back("GALLIUM_DRIVER=llvmpipe");
    const char* mesaVendor = "/usr/share/glvnd/egl_vendor.d/50_mesa.json";
    if (!vendorGiven && fs::exists(mesaVendor))
        env.push_back(std::string("__EGL_VENDOR_LIBRARY_FILENAMES=") + mesaVendor);
    std::vector<char*> envp;
    for (std::string& s : env) envp.push_back(s.data());
    envp.push_back(nullptr);

    std::string exe = selfExe, mode = "--llvmpipe-worker", dirArg = dir.string();
    char* argv[] = {exe.data(), mode.data(), dirArg.data(), nullptr};
    pid_t pid = 0;
    const int spawned = posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv, envp.data());
    if (spawned != 0)
        throw std::runtime_error("llvmpipe: cannot start " + exe + ": " + std::strerror(spawned));
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR) throw std::runtime_error("llvmpipe: waitpid failed");
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw std::runtime_error("llvmpipe worker for " + sceneArgument + " failed (" +
                                 (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                                    : "signal " + std::to_string(WTERMSIG(status))) +
                                 ")");

    LlvmpipeResult r;
    std::ifstream in(dir / "result.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    r.glRenderer = j.at("gl_renderer").get<std::string>();
    r.glVersion = j.at("gl_version").get<std::string>();
    r.lpNumThreads = j.at("lp_num_threads").get<std::string>();
    r.contextMs = j.at("context_ms").get<double>();
    r.uploadMs = j.at("upload_ms").get<double>();
    r.warmupMs = j.at("warmup_ms").get<double>();
    r.frameMs = j.at("frame_ms").get<std::vector<double>>();
    r.frameMsMedian = j.at("frame_ms_median").get<double>();
    r.frameMsMin = j.at("frame_ms_min").get<double>();
    r.texturesUsed = j.at("textures_used").get<bool>();
    if (readback) {
        r.width = j.at("width").get<int>();
        r.height = j.at("height").get<int>();
        const size_t n = size_t(r.width) * size_t(r.height);
        std::ifstream bin(dir / "readback.bin", std::ios::binary);
        readRaw(bin, r.rgba, n * 4);
        readRaw(bin, r.instId, n);
        readRaw(bin, r.primId, n);
        if (!bin) throw std::runtime_error("llvmpipe: readback file is short");
    }
    return r;
}

int llvmpipeWorkerMain(const std::string& dirText) {
    try {
        const std::filesystem::path dir = dirText;
        std::ifstream in(dir / "request.json");
        const nlohmann::json req = nlohmann::json::parse(in);
        const scene::Scene scene = tools::loadSceneArgument(req.at("scene").get<std::string>());
        const CameraSetup camera = cameraFromJson(req.at("camera"));
        const bool readback = req.at("readback").get<bool>();
        const LlvmpipeResult r = renderWithLlvmpipe(scene, camera, req.at("frames").get<int>(), readback);
        nlohmann::json j = {{"gl_renderer", r.glRenderer},   {"gl_version", r.glVersion},
                            {"lp_num_threads", r.lpNumThreads}, {"context_ms", r.contextMs},
                            {"upload_ms", r.uploadMs},       {"warmup_ms", r.warmupMs},
                            {"frame_ms", r.frameMs},         {"frame_ms_median", r.frameMsMedian},
                            {"frame_ms_min", r.frameMsMin},  {"textures_used", r.texturesUsed},
                            {"width", r.width},              {"height", r.height}};
        if (readback) {
            std::ofstream bin(dir / "readback.bin", std::ios::binary);
            writeRaw(bin, r.rgba);
            writeRaw(bin, r.instId);
            writeRaw(bin, r.primId);
            if (!bin) throw std::runtime_error("cannot write the readback file");
        }
        std::ofstream out(dir / "result.json");
        out << j.dump() << "\n";
        if (!out) throw std::runtime_error("cannot write result.json");
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "peer_compare --llvmpipe-worker: error: " << e.what() << "\n";
        return 1;
    }
}

}  // namespace tessera::bench
