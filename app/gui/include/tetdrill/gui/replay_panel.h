// SPDX-License-Identifier: AGPL-3.0-or-later
// The replay dock of tetdrill-gui (issue 12): a timeline slider over a recording's time,
// play/pause, speed, and a list of warning events to jump to. It owns the ReplayTimeline clock;
// MainWindow applies the erosion steps it asks for (stepsWanted) to the mesh.
#pragma once
#include <QElapsedTimer>
#include <QWidget>

#include "tetdrill/gui/replay_timeline.h"

class QComboBox;
class QLabel;
class QSlider;
class QTimer;
class QToolButton;

namespace tetdrill::gui {

class ReplayPanel : public QWidget {
  Q_OBJECT

 public:
  explicit ReplayPanel(QWidget* parent = nullptr);
  /// Shows a new recording's timeline (paused at its start).
  void setTimeline(ReplayTimeline timeline);
  /// Forgets the recording (the dock shows "no recording").
  void clear();
  [[nodiscard]] const ReplayTimeline& timeline() const { return timeline_; }

  void play();
  void pause();
  void setSpeed(double factor);
  void seekTime(double timeS);
  void seekEvent(std::size_t index);

 signals:
  /// The number of recorded steps that should now be applied to the undrilled mesh.
  void stepsWanted(std::size_t steps);
  /// Playing reached the end.
  void finished();

 private:
  void tick();
  void publish();
  void refreshLabels();

  ReplayTimeline timeline_;
  bool loaded_ = false;
  std::size_t published_ = 0;
  QSlider* slider_ = nullptr;
  QToolButton* playButton_ = nullptr;
  QComboBox* speed_ = nullptr;
  QComboBox* events_ = nullptr;
  QLabel* time_ = nullptr;
  QTimer* timer_ = nullptr;
  QElapsedTimer wall_;
};

}  // namespace tetdrill::gui
