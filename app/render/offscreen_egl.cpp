// SPDX-License-Identifier: AGPL-3.0-or-later
// The EGL backend: VTK renders into its own framebuffer objects inside an EGL context that we made
// (issue 17), so no X server is involved at any point.
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkRenderer.h>

#include <string>

#include "offscreen_backends.h"
#include "tetdrill/core/error.h"
#include "tetdrill/render/egl_context.h"
#include "tetdrill/render/vtk_error_filter.h"

namespace tetdrill::render {

RgbImage renderWithEgl(const EglContext& context, vtkRenderer* renderer, int width, int height,
                       StereoMode stereo) {
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  // Before anything touches GL: the window's own errors come to the filter, which drops the
  // harmless GLEW line and forwards the rest (vtk_error_filter.cpp).
  const VtkErrorFilter errors(window);
  // The context is ours and stays current: tell VTK it is current, usable and ready, and that
  // there is no window system framebuffer to blit to (a surfaceless context has none); VTK then
  // renders into its render framebuffer object and we read the pixels back from its display
  // framebuffer object.
  // Not owning the context makes VTK initialise its OpenGL state cache at the start of every
  // frame. That matters here: after the GLEW failure (vtk_error_filter.cpp) VTK 9.1 leaves its
  // one-time initialisation undone, and with an uninitialised state cache it rendered black and
  // warned "Hardware does not support the number of textures defined".
  window->SetOwnContext(0);
  window->SetIsCurrent(true);
  window->SetSupportsOpenGL(1);
  window->SetReadyForRendering(true);
  window->SetFrameBlitModeToNoBlit();
  window->SetMultiSamples(0);
  window->SetSize(width, height);
  applyStereo(window, stereo);
  window->AddRenderer(renderer);
  // OpenGL errors are collected after each step: VTK drains the error flags itself before some
  // of its own queries (e.g. before reading pixels), so one check at the end could miss them.
  std::string glErrors = context.takeGlErrors();
  auto note = [&glErrors](const std::string& more) {
    if (!more.empty()) glErrors += (glErrors.empty() ? "" : ", ") + more;
  };
  window->Render();
  note(context.takeGlErrors());
  window->Render();  // as the X11 backend: the first frame after a context is made can be blank
  note(context.takeGlErrors());
  RgbImage img;
  std::string problem;
  try {
    img = readPixels(window, width, height, 1);
  } catch (const ProcessingError& e) {
    problem = e.what();
  }
  note(context.takeGlErrors());
  window->RemoveRenderer(renderer);
  window->Finalize();
  if (!glErrors.empty()) problem = "OpenGL errors: " + glErrors;
  if (!errors.firstError().empty()) {
    std::string first = errors.firstError();
    // VTK's messages are "ERROR: In file, line N\nvtkClass (0x...): text"; keep the text.
    const std::size_t colon = first.find("): ");
    if (colon != std::string::npos) first = first.substr(colon + 3);
    while (!first.empty() && (first.back() == '\n' || first.back() == ' ')) first.pop_back();
    problem = "VTK reported: " + first.substr(0, first.find('\n'));
  }
  if (!problem.empty()) throw ProcessingError("render (EGL): " + problem);
  return img;
}

}  // namespace tetdrill::render
