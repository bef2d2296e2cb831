// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/vtk_error_filter.h"

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkObject.h>
#include <vtkOutputWindow.h>

namespace tetdrill::render {

// Why the GLEW line is harmless: VTK 9.1 calls Debian's GLEW 2.2 (built for GLX), whose glewInit()
// first loads the OpenGL entry points of the current context (glewContextInit), which succeeds in
// our EGL context (libglvnd dispatches them to it), and then its GLX half (glxewInit), which asks
// GLX for the current X display. There is none (no X server; the context is EGL's), so glxewInit
// returns GLEW_ERROR_NO_GLX_DISPLAY, which glewGetErrorString does not know ("Unknown error"),
// and VTK logs it, once per frame. VTK never uses GLX through a vtkGenericOpenGLRenderWindow, and
// the GL functions were already loaded. What VTK skips after the message (its one-time state
// set-up) is redone every frame because the EGL backend tells VTK it does not own the context
// (offscreen_egl.cpp); the only setting left at VTK's default is the widest line width (1 px,
// and the scene draws no lines wider than that). The image baselines, and the EGL-against-X11
// test, show the pictures are the same. Any other error, GL or not, is forwarded.
bool isHarmlessGlewMessage(std::string_view text) {
  return text.find("GLEW could not be initialized") != std::string_view::npos;
}

VtkErrorFilter::VtkErrorFilter(vtkObject* source)
    : source_(source), command_(vtkCallbackCommand::New()) {
  command_->SetClientData(this);
  command_->SetCallback(&VtkErrorFilter::onError);
  tag_ = source_->AddObserver(vtkCommand::ErrorEvent, command_);
}

VtkErrorFilter::~VtkErrorFilter() {
  source_->RemoveObserver(tag_);
  command_->Delete();
}

void VtkErrorFilter::onError(vtkObject* /*caller*/, unsigned long /*event*/, void* self,
                             void* text) {
  auto* filter = static_cast<VtkErrorFilter*>(self);
  const char* msg = static_cast<const char*>(text);
  if (msg == nullptr) return;
  if (isHarmlessGlewMessage(msg)) {
    ++filter->dropped_;
    return;
  }
  if (filter->firstError_.empty()) filter->firstError_ = msg;
  vtkOutputWindow::GetInstance()->DisplayErrorText(msg);
}

}  // namespace tetdrill::render
