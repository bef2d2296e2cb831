// SPDX-License-Identifier: AGPL-3.0-or-later
// The headless render backend (issue 17): the EGL context, backend selection, the GLEW filter and
// the reporting of real OpenGL and VTK errors. Runs with DISPLAY unset (no_display.cpp).
#include <gtest/gtest.h>

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkObject.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTransform.h>

#include <cstdlib>
#include <string>

#include "image_compare.h"
#include "render_scenes.h"
#include "tetdrill/core/error.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/egl_context.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/vtk_error_filter.h"

namespace tetdrill {
namespace {

TEST(RenderBackend, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(render::parseRenderBackend("auto"), render::RenderBackend::kAuto);
  EXPECT_EQ(render::parseRenderBackend("egl"), render::RenderBackend::kEgl);
  EXPECT_EQ(render::parseRenderBackend("x11"), render::RenderBackend::kX11);
  try {
    (void)render::parseRenderBackend("vulkan");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'vulkan'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("auto, egl, x11"), std::string::npos) << e.what();
  }
  EXPECT_STREQ(render::renderBackendName(render::RenderBackend::kEgl), "egl");
}

TEST(EglContext, MakesAnOpenGlCoreContextWithoutADisplay) {
  ASSERT_EQ(std::getenv("DISPLAY"), nullptr);
  const render::EglContext ctx;
  const std::string what = ctx.description();
  EXPECT_NE(what.find("Core Profile"), std::string::npos) << what;
  EXPECT_EQ(ctx.takeGlErrors(), "");
}

TEST(EglContext, ReportsRealOpenGlErrors) {
  const render::EglContext ctx;
  // glEnable of a capability that does not exist: GL_INVALID_ENUM, a real GL error.
  using EnableFn = void (*)(unsigned);
  auto glEnable = reinterpret_cast<EnableFn>(render::EglContext::glFunction("glEnable"));
  ASSERT_NE(glEnable, nullptr);
  glEnable(0xFFFFu);
  EXPECT_EQ(ctx.takeGlErrors(), "GL_INVALID_ENUM");
  EXPECT_EQ(ctx.takeGlErrors(), "");  // drained
}

/// An output window that keeps what reaches it: the test installs it for its duration, so what
/// the filter forwards does not depend on the window an earlier test left installed (io's
/// routeLibraryMessages replaces VTK's for the whole process).
class RecordingOutputWindow : public vtkOutputWindow {
 public:
  static RecordingOutputWindow* New();
  vtkTypeMacro(RecordingOutputWindow, vtkOutputWindow) void DisplayText(const char* t) override {
    text += t;
  }
  void DisplayErrorText(const char* t) override { errors += t; }
  std::string text, errors;

 protected:
  RecordingOutputWindow() = default;
  ~RecordingOutputWindow() override = default;
};
vtkStandardNewMacro(RecordingOutputWindow);

TEST(VtkErrorFilter, DropsOnlyTheGlewLineAndForwardsOtherErrors) {
  EXPECT_TRUE(render::isHarmlessGlewMessage(
      "ERROR: In vtkOpenGLRenderWindow.cxx, line 1\nvtkGenericOpenGLRenderWindow (0x1): GLEW "
      "could not be initialized: Unknown error\n"));
  EXPECT_FALSE(render::isHarmlessGlewMessage("failed to create framebuffer"));
  const vtkSmartPointer<vtkOutputWindow> previous = vtkOutputWindow::GetInstance();
  const auto window = vtkSmartPointer<RecordingOutputWindow>::New();
  vtkOutputWindow::SetInstance(window);
  auto source = vtkSmartPointer<vtkTransform>::New();
  {
    render::VtkErrorFilter filter(source);
    vtkErrorWithObjectMacro(source, << "GLEW could not be initialized: Unknown error");
    vtkErrorWithObjectMacro(source, << "GL_INVALID_OPERATION after glDrawArrays");
    EXPECT_EQ(filter.dropped(), 1);
    EXPECT_NE(filter.firstError().find("GL_INVALID_OPERATION"), std::string::npos);
  }
  vtkOutputWindow::SetInstance(previous);
  const std::string shown = window->text + window->errors;
  EXPECT_EQ(shown.find("GLEW"), std::string::npos) << shown;
  EXPECT_NE(window->errors.find("GL_INVALID_OPERATION after glDrawArrays"), std::string::npos)
      << shown;
}

TEST(RenderBackend, AutoUsesEglWithoutADisplayAndPrintsNothing) {
  core::HierarchicalMesh mesh = test::cube();
  render::BoneScene scene;
  scene.setMesh(mesh);
  scene.applyCamera(render::CameraPreset::kIso);
  render::RenderBackend used = render::RenderBackend::kAuto;
  ::testing::internal::CaptureStderr();
  const render::RgbImage img =
      render::renderOffscreen(scene, 200, 150, render::RenderBackend::kAuto, &used);
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(used, render::RenderBackend::kEgl);
  EXPECT_EQ(printed, "");  // in particular, no GLEW line
  // Not a blank frame: the cube (bright, warm) in the middle, the dark background in a corner.
  const std::size_t mid = 3 * (static_cast<std::size_t>(75) * 200 + 100);
  EXPECT_GT(img.rgb[mid], 100);
  EXPECT_GT(img.rgb[mid], img.rgb[mid + 2]);
  EXPECT_LT(img.rgb[0], 60);
}

// A real OpenGL error in the middle of a frame (injected when the renderer finishes drawing)
// fails the render with one line naming it: the GLEW filter hides nothing else.
TEST(RenderBackend, OpenGlErrorDuringAFrameFailsTheRender) {
  core::HierarchicalMesh mesh = test::cube();
  render::BoneScene scene;
  scene.setMesh(mesh);
  auto inject = vtkSmartPointer<vtkCallbackCommand>::New();
  inject->SetCallback([](vtkObject*, unsigned long, void*, void*) {
    using EnableFn = void (*)(unsigned);
    reinterpret_cast<EnableFn>(render::EglContext::glFunction("glEnable"))(0xFFFFu);
  });
  const unsigned long tag = scene.renderer()->AddObserver(vtkCommand::EndEvent, inject);
  try {
    (void)render::renderOffscreen(scene, 64, 64, render::RenderBackend::kEgl);
    ADD_FAILURE() << "no exception";
  } catch (const ProcessingError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("GL_INVALID_ENUM"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  scene.renderer()->RemoveObserver(tag);
  // Without the injected error the same scene renders.
  EXPECT_NO_THROW((void)render::renderOffscreen(scene, 64, 64, render::RenderBackend::kEgl));
}

TEST(RenderBackend, X11WithoutADisplayIsOneClearInputError) {
  render::BoneScene scene;
  core::HierarchicalMesh mesh = test::cube();
  scene.setMesh(mesh);
  try {
    (void)render::renderOffscreen(scene, 64, 64, render::RenderBackend::kX11);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("x11"), std::string::npos) << what;
    EXPECT_NE(what.find("DISPLAY is unset"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

// Many contexts one after another (every test picture makes one): no leak of EGL state that
// makes a later context fail, and the same scene gives the same pixels each time.
TEST(RenderBackend, RepeatedEglRendersAgree) {
  core::HierarchicalMesh mesh = test::cube();
  render::BoneScene scene;
  scene.setMesh(mesh);
  scene.applyCamera(render::CameraPreset::kFront);
  const render::RgbImage first =
      render::renderOffscreen(scene, 96, 96, render::RenderBackend::kEgl);
  for (int i = 0; i < 5; ++i) {
    const render::RgbImage again =
        render::renderOffscreen(scene, 96, 96, render::RenderBackend::kEgl);
    EXPECT_EQ(test::diffImages(first, again).meanAbs, 0.0) << "render " << i;
  }
}

}  // namespace
}  // namespace tetdrill
