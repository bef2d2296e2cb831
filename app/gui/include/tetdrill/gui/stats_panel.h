// SPDX-License-Identifier: AGPL-3.0-or-later
// The stats dock: counters of the erosion hierarchy and live plots in the manner of the paper's
// Figure 4 (nodes and visible faces; update rates of rendering and erosion).
#pragma once
#include <QWidget>

class QFormLayout;
class QLabel;
class QLineSeries;
class QValueAxis;
class QChart;

namespace tetdrill::gui {

/// One sample of the live plots.
struct StatsSample {
  double timeS = 0.0;
  double nodes = 0.0;
  double visibleFaces = 0.0;
  double frameMs = 0.0;
  double erodeMs = 0.0;
  double updateMs = 0.0;
};

/// One sample of the loop-rate and force plots (a device session, paper §3's three threads).
struct LoopSample {
  double timeS = 0.0;
  double renderHz = 0.0;
  double collisionHz = 0.0;
  double hapticHz = 0.0;
  double forceN = 0.0;
};

/// Labels plus QtCharts plots over the last two minutes.
class StatsPanel : public QWidget {
  Q_OBJECT

 public:
  explicit StatsPanel(QWidget* parent = nullptr);
  /// Sets a label ("nodes", "faces", "roots", "triangles", "removed", "frame", "erode", "update",
  /// "force").
  void setValue(const QString& key, const QString& text);
  /// Appends a sample to the plots.
  void addSample(const StatsSample& s);
  /// Appends a sample to the loop-rate and force plots (device sessions).
  void addLoopSample(const LoopSample& s);
  /// Clears the plots (new mesh) and leaves device mode.
  void clearPlots();
  /// Device mode shows the device rows and the loop-rate and force plots in place of the
  /// hierarchy rows and plots (which cannot update while the simulator owns the mesh), so the
  /// dock keeps its size.
  void setDeviceMode(bool on);
  [[nodiscard]] bool deviceMode() const { return deviceMode_; }

 private:
  QLabel* label(const QString& key);
  QMap<QString, QLabel*> labels_;
  QFormLayout* form_ = nullptr;
  QWidget* countsView_ = nullptr;
  QWidget* timesView_ = nullptr;
  QWidget* ratesView_ = nullptr;
  QWidget* forceView_ = nullptr;
  bool deviceMode_ = true;
  QLineSeries* nodes_ = nullptr;
  QLineSeries* faces_ = nullptr;
  QLineSeries* frame_ = nullptr;
  QLineSeries* erode_ = nullptr;
  QLineSeries* update_ = nullptr;
  QValueAxis* countX_ = nullptr;
  QValueAxis* countY_ = nullptr;
  QValueAxis* timeX_ = nullptr;
  QValueAxis* timeY_ = nullptr;
  QLineSeries* renderHz_ = nullptr;
  QLineSeries* collisionHz_ = nullptr;
  QLineSeries* hapticHz_ = nullptr;
  QLineSeries* force_ = nullptr;
  QValueAxis* rateX_ = nullptr;
  QValueAxis* rateY_ = nullptr;
  QValueAxis* forceX_ = nullptr;
  QValueAxis* forceY_ = nullptr;
  double maxHz_ = 10.0;
  double maxForce_ = 0.5;
  double maxCount_ = 1.0;
  double maxMs_ = 1.0;
};

}  // namespace tetdrill::gui
