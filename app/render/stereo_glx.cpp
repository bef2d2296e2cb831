// SPDX-License-Identifier: AGPL-3.0-or-later
// displayOffersStereoVisual: asks GLX for a stereo frame buffer configuration. In a file of its
// own because Xlib's and GLX's macros (None, Bool, Status) must not reach VTK's headers.
#include <string>

#include "tetdrill/render/stereo.h"

// Last: Xlib's macros.
#include <GL/glx.h>
#include <X11/Xlib.h>

namespace tetdrill::render {

bool displayOffersStereoVisual(void* xDisplay, std::string* why) {
  auto* display = static_cast<Display*>(xDisplay);
  auto explain = [why](const char* text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (display == nullptr) return explain("There is no X display.");
  int errorBase = 0;
  int eventBase = 0;
  if (glXQueryExtension(display, &errorBase, &eventBase) == False)
    return explain("The X display has no GLX (OpenGL) extension.");
  const int attributes[] = {GLX_X_RENDERABLE,
                            True,
                            GLX_DRAWABLE_TYPE,
                            GLX_WINDOW_BIT,
                            GLX_RENDER_TYPE,
                            GLX_RGBA_BIT,
                            GLX_DOUBLEBUFFER,
                            True,
                            GLX_STEREO,
                            True,
                            None};
  int count = 0;
  GLXFBConfig* configs =
      glXChooseFBConfig(display, DefaultScreen(display), attributes, &count);  // NOLINT
  if (configs != nullptr) XFree(configs);
  if (count <= 0)
    return explain(
        "This display offers no stereo (quad-buffered) OpenGL visual: crystal-eyes needs a "
        "stereo-capable graphics card, driver and screen.");
  if (why != nullptr) why->clear();
  return true;
}

}  // namespace tetdrill::render
