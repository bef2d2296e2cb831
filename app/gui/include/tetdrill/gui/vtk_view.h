// SPDX-License-Identifier: AGPL-3.0-or-later
// A Qt 6 widget hosting a VTK render window in its own native X11 window. VTK's Qt module is built
// against Qt 5 and cannot be loaded next to Qt 6 (../shared/PLATFORM.md, trap 2), so the widget
// hands its X window to a vtkXOpenGLRenderWindow and forwards Qt's input as signals.
// This widget (vtk_view.h/.cpp) is the one place in app/gui that uses VTK directly: the scene,
// picking and camera are reached through tetdrill_render (bone_scene.h, surface_picker.h).
#pragma once
#include <QWidget>

#include <vtkSmartPointer.h>

class vtkRenderWindow;
class vtkRenderer;

namespace tetdrill::gui {

/// Native-window VTK view. Camera navigation (rotate, pan, zoom) is built in; left-button drags
/// are reported through signals so that the owner can drill with them.
class VtkView : public QWidget {
  Q_OBJECT

 public:
  explicit VtkView(QWidget* parent = nullptr);
  ~VtkView() override;

  /// The render window (created with the widget; attached to the X window once shown).
  [[nodiscard]] vtkRenderWindow* renderWindow() const;
  /// Adds a renderer to the window.
  void setRenderer(vtkRenderer* renderer);
  /// Renders now if the widget is visible; returns the frame time in ms (0 when not rendered).
  double renderNow();
  /// Left-button drags rotate the camera instead of being reported (navigation mode).
  void setNavigateWithLeftButton(bool on) { navigateLeft_ = on; }
  /// A plain wheel emits zoomWheel() instead of dollying the camera (the microscope, which
  /// keeps its working distance and steps its zoom).
  void setWheelStepsZoom(bool on) { wheelStepsZoom_ = on; }
  /// Converts a widget position into VTK display coordinates (origin bottom-left, device pixels).
  [[nodiscard]] QPointF toDisplay(const QPointF& widgetPos) const;

  QPaintEngine* paintEngine() const override { return nullptr; }

 signals:
  /// Mouse moved over the view (no button or left button); `left` tells whether it is pressed.
  void hovered(QPointF displayPos, bool left);
  /// Left button pressed / released (when not navigating with it).
  void leftPressed(QPointF displayPos);
  void leftReleased(QPointF displayPos);
  /// A frame was rendered (frame time in ms).
  void rendered(double milliseconds);
  /// The mouse left the view.
  void left();
  /// Shift+wheel (sideways = false) or Ctrl+Shift+wheel (sideways = true) turned by `steps`
  /// notches: tilt the mouse drill's handpiece instead of zooming.
  void tiltWheel(double steps, bool sideways);
  /// A plain wheel turned by `steps` notches (+ away from the user) while setWheelStepsZoom(true).
  void zoomWheel(double steps);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void showEvent(QShowEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void leaveEvent(QEvent* event) override;
  bool event(QEvent* event) override;

 private:
  void attach();
  vtkRenderer* firstRenderer() const;

  vtkSmartPointer<vtkRenderWindow> window_;
  bool attached_ = false;
  bool navigateLeft_ = false;
  bool wheelStepsZoom_ = false;
  enum class Drag { kNone, kRotate, kPan, kReport } drag_ = Drag::kNone;
  QPointF lastPos_;
};

}  // namespace tetdrill::gui
