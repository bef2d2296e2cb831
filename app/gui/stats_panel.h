// SPDX-License-Identifier: AGPL-3.0-or-later
// The stats dock: counters of the erosion hierarchy and live plots in the manner of the paper's
// Figure 4 (nodes and visible faces; update rates of rendering and erosion).
#pragma once
#include <QWidget>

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

/// Labels plus two QtCharts plots over the last two minutes.
class StatsPanel : public QWidget {
  Q_OBJECT

 public:
  explicit StatsPanel(QWidget* parent = nullptr);
  /// Sets a label ("nodes", "faces", "roots", "triangles", "removed", "frame", "erode", "update",
  /// "force").
  void setValue(const QString& key, const QString& text);
  /// Appends a sample to the plots.
  void addSample(const StatsSample& s);
  /// Clears the plots (new mesh).
  void clearPlots();

 private:
  QLabel* label(const QString& key);
  QMap<QString, QLabel*> labels_;
  QLineSeries* nodes_ = nullptr;
  QLineSeries* faces_ = nullptr;
  QLineSeries* frame_ = nullptr;
  QLineSeries* erode_ = nullptr;
  QLineSeries* update_ = nullptr;
  QValueAxis* countX_ = nullptr;
  QValueAxis* countY_ = nullptr;
  QValueAxis* timeX_ = nullptr;
  QValueAxis* timeY_ = nullptr;
  double maxCount_ = 1.0;
  double maxMs_ = 1.0;
};

}  // namespace tetdrill::gui
