// SPDX-License-Identifier: AGPL-3.0-or-later
// An OpenGL context with no display server: EGL on Mesa's surfaceless platform (issue 17).
#pragma once
#include <string>

namespace tetdrill::render {

/// Owns an EGL display on Mesa's surfaceless platform (EGL_PLATFORM_SURFACELESS_MESA, no X server,
/// no GPU needed: llvmpipe) and an OpenGL 3.2 core context, current on the calling thread from
/// construction to destruction. There is no window surface: whoever renders into it renders into a
/// framebuffer object (VTK's render window does). Throws ProcessingError, with the EGL call that
/// failed and its error code, when EGL cannot initialise (no libegl-mesa0, no Mesa driver...).
class EglContext {
 public:
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa".
  [[nodiscard]] std::string description() const;

  /// Drains the context's OpenGL error flags: "" when there were none, else their names
  /// ("GL_INVALID_ENUM, GL_INVALID_OPERATION").
  [[nodiscard]] std::string takeGlErrors() const;

  /// Looks up an OpenGL function (eglGetProcAddress; it dispatches to the current context);
  /// nullptr when unknown.
  [[nodiscard]] static void* glFunction(const char* name);

 private:
  void* display_ = nullptr;  ///< EGLDisplay
  void* context_ = nullptr;  ///< EGLContext
};

}  // namespace tetdrill::render
