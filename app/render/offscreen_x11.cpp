// SPDX-License-Identifier: AGPL-3.0-or-later
// The backends where VTK makes the context itself: an offscreen X window (Debian's VTK, built with
// VTK_USE_X) or, with a VTK built for it, OSMesa. Also the pixel readback they share with EGL.
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "offscreen_backends.h"
#include "tetdrill/core/error.h"

// Last: Xlib's macros (None, Bool, Status...) must not reach the headers above.
#include <X11/Xlib.h>

namespace tetdrill::render {

RgbImage readPixels(vtkRenderWindow* window, int width, int height, int front) {
  RgbImage img;
  img.width = width;
  img.height = height;
  img.rgb.resize(static_cast<std::size_t>(width) * height * 3);
  vtkNew<vtkUnsignedCharArray> data;
  window->GetPixelData(0, 0, width - 1, height - 1, front, data, 0);
  if (data->GetNumberOfValues() != static_cast<vtkIdType>(img.rgb.size()))
    throw ProcessingError("could not read back the rendered image");
  std::memcpy(img.rgb.data(), data->GetPointer(0), img.rgb.size());
  return img;
}

namespace {

struct DisplayCloser {
  void operator()(Display* d) const {
    if (d != nullptr) XCloseDisplay(d);
  }
};

/// The X connection for one offscreen render, opened with a few retries: under a loaded Xvfb a
/// connection attempt now and then fails (VTK then reports "bad X server connection" and the
/// image is lost), which made render tests flaky.
std::unique_ptr<Display, DisplayCloser> openDisplay() {
  for (int attempt = 0; attempt < 8; ++attempt) {
    if (Display* d = XOpenDisplay(nullptr)) return std::unique_ptr<Display, DisplayCloser>(d);
    std::this_thread::sleep_for(std::chrono::milliseconds(50 * (attempt + 1)));
  }
  const char* name = std::getenv("DISPLAY");
  // InputError: like a missing EGL, a display that cannot be reached is a backend that cannot
  // start (exit code 2), not a failed render.
  throw InputError(std::string("render backend x11: cannot connect to the X display ") +
                   (name != nullptr ? name : ""));
}

/// One offscreen frame through vtkRenderWindow::New() (whatever window class this VTK makes).
RgbImage renderWithVtkWindow(vtkRenderer* renderer, int width, int height, Display* display,
                             StereoMode stereo) {
  vtkNew<vtkRenderWindow> window;
  if (display != nullptr) window->SetDisplayId(display);
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(width, height);
  applyStereo(window, stereo);
  window->AddRenderer(renderer);
  window->Render();
  window->Render();  // the first frame after creating the context can come back blank
  RgbImage img;
  try {
    img = readPixels(window, width, height, 0);
  } catch (const ProcessingError& e) {
    window->RemoveRenderer(renderer);
    throw ProcessingError(std::string("render: ") + e.what());
  }
  window->RemoveRenderer(renderer);
  window->Finalize();
  return img;
}

}  // namespace

RgbImage renderWithX11(vtkRenderer* renderer, int width, int height, StereoMode stereo) {
  // Declared before the window so that it is closed after the window is gone.
  const std::unique_ptr<Display, DisplayCloser> display = openDisplay();
  return renderWithVtkWindow(renderer, width, height, display.get(), stereo);
}

RgbImage renderWithOsMesa(vtkRenderer* renderer, int width, int height, StereoMode stereo) {
#if TETDRILL_VTK_HAS_OSMESA
  // A VTK built with OSMesa makes a vtkOSOpenGLRenderWindow here: no display involved.
  return renderWithVtkWindow(renderer, width, height, nullptr, stereo);
#else
  (void)renderer;
  (void)width;
  (void)height;
  (void)stereo;
  throw InputError("render backend osmesa: the VTK this program was built with has no OSMesa");
#endif
}

}  // namespace tetdrill::render
