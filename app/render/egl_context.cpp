// SPDX-License-Identifier: AGPL-3.0-or-later
// EGL on Mesa's surfaceless platform: the form of "offscreen with Mesa" that works with Debian's
// VTK (../shared/PLATFORM.md, section 3). OSMesa proper does not: VTK reaches GL through libGL's
// dispatch, which does not see an OSMesa context. An EGL context made current through libglvnd
// is seen by that dispatch, so VTK's GL calls land in it.
#include "tetdrill/render/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "tetdrill/core/error.h"

#ifndef EGL_PLATFORM_SURFACELESS_MESA
#define EGL_PLATFORM_SURFACELESS_MESA 0x31DD
#endif

namespace tetdrill::render {

namespace {

std::string eglErrorName(EGLint code) {
  switch (code) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "EGL error 0x%04X", static_cast<unsigned>(code));
      return buf;
    }
  }
}

[[noreturn]] void fail(const std::string& what) {
  throw ProcessingError("EGL: " + what + " (" + eglErrorName(eglGetError()) + ")");
}

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + n, name))
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

constexpr unsigned kGlNoError = 0;
constexpr unsigned kGlRenderer = 0x1F01;
constexpr unsigned kGlVersion = 0x1F02;
using GetErrorFn = unsigned (*)();
using GetStringFn = const unsigned char* (*)(unsigned);

std::string glErrorName(unsigned code) {
  switch (code) {
    case 0x0500:
      return "GL_INVALID_ENUM";
    case 0x0501:
      return "GL_INVALID_VALUE";
    case 0x0502:
      return "GL_INVALID_OPERATION";
    case 0x0505:
      return "GL_OUT_OF_MEMORY";
    case 0x0506:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "GL error 0x%04X", code);
      return buf;
    }
  }
}

}  // namespace

EglContext::EglContext() {
  // Client extensions (queried without a display) say whether this libEGL has a Mesa vendor
  // with the surfaceless platform; without it eglGetPlatformDisplayEXT would just fail vaguely.
  const char* clientExt = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(clientExt, "EGL_MESA_platform_surfaceless"))
    throw ProcessingError(
        "EGL: no surfaceless platform (EGL_MESA_platform_surfaceless missing; is libegl-mesa0 "
        "installed?)");
  auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (getPlatformDisplay == nullptr) fail("eglGetPlatformDisplayEXT is not available");
  EGLDisplay dpy = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (dpy == EGL_NO_DISPLAY) fail("no surfaceless display");
  EGLint major = 0;
  EGLint minor = 0;
  if (eglInitialize(dpy, &major, &minor) != EGL_TRUE)
    fail("eglInitialize failed on the surfaceless platform");
  display_ = dpy;
  try {
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) fail("desktop OpenGL is not available");
    const EGLint configAttribs[] = {EGL_SURFACE_TYPE,
                                    EGL_PBUFFER_BIT,
                                    EGL_RENDERABLE_TYPE,
                                    EGL_OPENGL_BIT,
                                    EGL_RED_SIZE,
                                    8,
                                    EGL_GREEN_SIZE,
                                    8,
                                    EGL_BLUE_SIZE,
                                    8,
                                    EGL_DEPTH_SIZE,
                                    24,
                                    EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (eglChooseConfig(dpy, configAttribs, &config, 1, &count) != EGL_TRUE || count < 1)
      fail("no RGB8 + depth 24 OpenGL config");
    // 3.2 core: what VTK's OpenGL2 backend asks for on every platform.
    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                     3,
                                     EGL_CONTEXT_MINOR_VERSION,
                                     2,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                     EGL_NONE};
    EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, contextAttribs);
    if (ctx == EGL_NO_CONTEXT) fail("cannot create an OpenGL 3.2 core context");
    context_ = ctx;
    // No surface: EGL_KHR_surfaceless_context, which the surfaceless platform always has.
    if (eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx) != EGL_TRUE)
      fail("cannot make the context current");
  } catch (...) {
    if (context_ != nullptr) eglDestroyContext(dpy, context_);
    eglTerminate(dpy);
    throw;
  }
}

EglContext::~EglContext() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
  eglTerminate(display_);
  eglReleaseThread();
}

void* EglContext::glFunction(const char* name) {
  return reinterpret_cast<void*>(eglGetProcAddress(name));
}

std::string EglContext::description() const {
  auto getString = reinterpret_cast<GetStringFn>(glFunction("glGetString"));
  if (getString == nullptr) return "unknown OpenGL";
  const unsigned char* renderer = getString(kGlRenderer);
  const unsigned char* version = getString(kGlVersion);
  return std::string(renderer != nullptr ? reinterpret_cast<const char*>(renderer) : "?") + ", " +
         (version != nullptr ? reinterpret_cast<const char*>(version) : "?");
}

std::string EglContext::takeGlErrors() const {
  auto getError = reinterpret_cast<GetErrorFn>(glFunction("glGetError"));
  if (getError == nullptr) return "glGetError is not available";
  std::string out;
  // Bounded: a lost context can report an error forever.
  for (int i = 0; i < 16; ++i) {
    const unsigned code = getError();
    if (code == kGlNoError) break;
    out += (out.empty() ? "" : ", ") + glErrorName(code);
  }
  return out;
}

}  // namespace tetdrill::render
