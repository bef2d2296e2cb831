// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/vtk_view.h"

#include <QtGui/qguiapplication_platform.h>
#include <QGuiApplication>
#include <QMouseEvent>
#include <QWheelEvent>

#include <vtkCamera.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkXOpenGLRenderWindow.h>

#include <algorithm>
#include <chrono>

namespace tetdrill::gui {

VtkView::VtkView(QWidget* parent) : QWidget(parent) {
  // Qt must neither paint nor clear this window: VTK draws into it with OpenGL.
  setAttribute(Qt::WA_NativeWindow);
  setAttribute(Qt::WA_PaintOnScreen);
  setAttribute(Qt::WA_NoSystemBackground);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setMouseTracking(true);
  setFocusPolicy(Qt::StrongFocus);
  setMinimumSize(320, 240);
  window_ = vtkSmartPointer<vtkXOpenGLRenderWindow>::New();
  window_->SetMultiSamples(0);
}

VtkView::~VtkView() {
  if (attached_) window_->Finalize();
}

vtkRenderWindow* VtkView::renderWindow() const { return window_; }

void VtkView::setRenderer(vtkRenderer* renderer) {
  // Overlays (e.g. the structures drawn over the bone) sit on layers above 0.
  window_->SetNumberOfLayers(std::max(window_->GetNumberOfLayers(), renderer->GetLayer() + 1));
  window_->AddRenderer(renderer);
}

vtkRenderer* VtkView::firstRenderer() const { return window_->GetRenderers()->GetFirstRenderer(); }

void VtkView::attach() {
  if (attached_) return;
  auto* x11 = qGuiApp->nativeInterface<QNativeInterface::QX11Application>();
  if (x11 == nullptr) return;  // not on xcb: nothing we can draw into
  window_->SetDisplayId(x11->display());
  window_->SetWindowId(reinterpret_cast<void*>(winId()));
  const qreal dpr = devicePixelRatioF();
  window_->SetSize(static_cast<int>(width() * dpr), static_cast<int>(height() * dpr));
  attached_ = true;
}

double VtkView::renderNow() {
  if (!isVisible()) return 0.0;
  attach();
  if (!attached_) return 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  window_->Render();
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  emit rendered(ms);
  return ms;
}

QPointF VtkView::toDisplay(const QPointF& p) const {
  const qreal dpr = devicePixelRatioF();
  return {p.x() * dpr, (height() - 1 - p.y()) * dpr};
}

bool VtkView::event(QEvent* e) {
  // Qt would otherwise try to back this widget with its own GL surface.
  if (e->type() == QEvent::UpdateRequest) {
    renderNow();
    return true;
  }
  return QWidget::event(e);
}

void VtkView::paintEvent(QPaintEvent*) { renderNow(); }

void VtkView::showEvent(QShowEvent* e) {
  QWidget::showEvent(e);
  attach();
}

void VtkView::resizeEvent(QResizeEvent* e) {
  QWidget::resizeEvent(e);
  const qreal dpr = devicePixelRatioF();
  window_->SetSize(static_cast<int>(width() * dpr), static_cast<int>(height() * dpr));
  if (attached_) renderNow();
}

void VtkView::mousePressEvent(QMouseEvent* e) {
  lastPos_ = e->position();
  if (e->button() == Qt::LeftButton && !navigateLeft_ && !(e->modifiers() & Qt::ShiftModifier)) {
    drag_ = Drag::kReport;
    emit leftPressed(toDisplay(e->position()));
  } else if (e->button() == Qt::RightButton || e->button() == Qt::LeftButton) {
    drag_ = (e->modifiers() & Qt::ShiftModifier) ? Drag::kPan : Drag::kRotate;
  } else if (e->button() == Qt::MiddleButton) {
    drag_ = Drag::kPan;
  }
}

void VtkView::mouseReleaseEvent(QMouseEvent* e) {
  if (drag_ == Drag::kReport && e->button() == Qt::LeftButton)
    emit leftReleased(toDisplay(e->position()));
  drag_ = Drag::kNone;
}

void VtkView::mouseMoveEvent(QMouseEvent* e) {
  const QPointF d = e->position() - lastPos_;
  lastPos_ = e->position();
  vtkRenderer* ren = firstRenderer();
  if (ren == nullptr) return;
  vtkCamera* cam = ren->GetActiveCamera();
  switch (drag_) {
    case Drag::kRotate:
      cam->Azimuth(-0.4 * d.x());
      cam->Elevation(0.4 * d.y());
      cam->OrthogonalizeViewUp();
      ren->ResetCameraClippingRange();
      renderNow();
      break;
    case Drag::kPan: {
      // Move focal point and position together by the drag in world units at the focal plane.
      double fp[3], pos[3];
      cam->GetFocalPoint(fp);
      cam->GetPosition(pos);
      const double scale = 2.0 * cam->GetDistance() *
                           std::tan(0.5 * cam->GetViewAngle() * M_PI / 180.0) /
                           std::max(1, height());
      double up[3], right[3], dir[3];
      cam->GetViewUp(up);
      cam->GetDirectionOfProjection(dir);
      right[0] = dir[1] * up[2] - dir[2] * up[1];
      right[1] = dir[2] * up[0] - dir[0] * up[2];
      right[2] = dir[0] * up[1] - dir[1] * up[0];
      for (int k = 0; k < 3; ++k) {
        const double m = (-d.x() * right[k] + d.y() * up[k]) * scale;
        fp[k] += m;
        pos[k] += m;
      }
      cam->SetFocalPoint(fp);
      cam->SetPosition(pos);
      renderNow();
      break;
    }
    case Drag::kReport:
      emit hovered(toDisplay(e->position()), true);
      break;
    case Drag::kNone:
      emit hovered(toDisplay(e->position()), false);
      break;
  }
}

void VtkView::wheelEvent(QWheelEvent* e) {
  if (e->modifiers() & Qt::ShiftModifier) {
    // Some platforms turn Shift+wheel into a horizontal wheel: take whichever turned.
    const QPoint a = e->angleDelta();
    const double tiltSteps = (a.y() != 0 ? a.y() : a.x()) / 120.0;
    emit tiltWheel(tiltSteps, (e->modifiers() & Qt::ControlModifier) != 0);
    return;
  }
  const double steps = e->angleDelta().y() / 120.0;
  if (wheelStepsZoom_) {
    emit zoomWheel(steps);
    return;
  }
  vtkRenderer* ren = firstRenderer();
  if (ren == nullptr) return;
  ren->GetActiveCamera()->Dolly(std::pow(1.1, steps));
  ren->ResetCameraClippingRange();
  renderNow();
}

void VtkView::leaveEvent(QEvent* e) {
  QWidget::leaveEvent(e);
  emit left();
}

}  // namespace tetdrill::gui
