// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/replay_panel.h"

#include <QComboBox>
#include <QGridLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>
#include <QStyle>
#include <QTimer>
#include <QToolButton>

#include <cmath>

namespace tetdrill::gui {

namespace {

/// The slider moves in steps of this many seconds of recording time.
constexpr double kSliderResolutionS = 0.01;
/// Replay clock period while playing.
constexpr int kTickMs = 30;

}  // namespace

ReplayPanel::ReplayPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("replayPanel");
  auto* grid = new QGridLayout(this);
  playButton_ = new QToolButton();
  playButton_->setObjectName("replayPlay");
  playButton_->setIcon(style()->standardIcon(QStyle::SP_MediaPlay));
  playButton_->setToolTip(tr("Play / pause the recording (Space)"));
  slider_ = new QSlider(Qt::Horizontal);
  slider_->setObjectName("replaySlider");
  slider_->setToolTip(tr("Recording time: drag to seek"));
  speed_ = new QComboBox();
  speed_->setObjectName("replaySpeed");
  for (const double f : {0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0})
    speed_->addItem(QString("%1×").arg(f), f);
  speed_->setCurrentIndex(2);
  speed_->setToolTip(tr("Replay speed"));
  events_ = new QComboBox();
  events_->setObjectName("replayEvents");
  events_->setToolTip(tr("Warning events of the recording: choose one to jump to it"));
  events_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
  events_->setMinimumContentsLength(18);
  time_ = new QLabel();
  time_->setObjectName("replayTime");
  grid->addWidget(playButton_, 0, 0);
  grid->addWidget(slider_, 0, 1, 1, 2);
  grid->addWidget(new QLabel(tr("Speed:")), 1, 0);
  grid->addWidget(speed_, 1, 1);
  grid->addWidget(time_, 1, 2);
  grid->addWidget(new QLabel(tr("Events:")), 2, 0);
  grid->addWidget(events_, 2, 1, 1, 2);
  grid->setColumnStretch(2, 1);

  timer_ = new QTimer(this);
  timer_->setInterval(kTickMs);
  connect(timer_, &QTimer::timeout, this, &ReplayPanel::tick);
  connect(playButton_, &QToolButton::clicked, this, [this] {
    if (timeline_.playing())
      pause();
    else
      play();
  });
  connect(slider_, &QSlider::valueChanged, this,
          [this](int v) { seekTime(v * kSliderResolutionS); });
  connect(speed_, &QComboBox::currentIndexChanged, this,
          [this](int i) { setSpeed(speed_->itemData(i).toDouble()); });
  connect(events_, &QComboBox::activated, this, [this](int i) {
    if (i > 0) seekEvent(static_cast<std::size_t>(i - 1));
  });
  clear();
}

void ReplayPanel::setTimeline(ReplayTimeline timeline) {
  timer_->stop();
  timeline_ = std::move(timeline);
  timeline_.setSpeed(speed_->currentData().toDouble());
  loaded_ = true;
  published_ = 0;
  {
    const QSignalBlocker block(slider_);
    slider_->setRange(0, static_cast<int>(std::ceil(timeline_.durationS() / kSliderResolutionS)));
    slider_->setValue(0);
  }
  events_->clear();
  events_->addItem(timeline_.events().empty() ? tr("(no warning events)")
                                              : tr("Jump to an event…"));
  for (const TimelineEvent& e : timeline_.events())
    events_->addItem(
        QString("%1 s  %2").arg(e.timeS, 0, 'f', 2).arg(QString::fromStdString(e.label)));
  setEnabled(true);
  refreshLabels();
}

void ReplayPanel::clear() {
  timer_->stop();
  timeline_ = ReplayTimeline();
  loaded_ = false;
  published_ = 0;
  events_->clear();
  time_->setText(tr("No recording (File ▸ Open recording…)"));
  setEnabled(false);
}

void ReplayPanel::play() {
  if (!loaded_) return;
  if (timeline_.timeS() >= timeline_.durationS()) timeline_.seekTime(0.0);
  timeline_.play();
  wall_.start();
  timer_->start();
  refreshLabels();
  publish();
}

void ReplayPanel::pause() {
  timeline_.pause();
  timer_->stop();
  refreshLabels();
}

void ReplayPanel::setSpeed(double factor) {
  timeline_.setSpeed(factor);
  refreshLabels();
}

void ReplayPanel::seekTime(double timeS) {
  if (!loaded_) return;
  timeline_.seekTime(timeS);
  refreshLabels();
  publish();
}

void ReplayPanel::seekEvent(std::size_t index) {
  if (!loaded_) return;
  timeline_.seekEvent(index);
  refreshLabels();
  publish();
}

void ReplayPanel::tick() {
  const double wallS = static_cast<double>(wall_.restart()) / 1000.0;
  timeline_.advance(wallS);
  refreshLabels();
  publish();
  if (!timeline_.playing()) {
    timer_->stop();
    refreshLabels();
    emit finished();
  }
}

void ReplayPanel::publish() {
  const std::size_t due = timeline_.stepsDue();
  if (due == published_) return;
  published_ = due;
  emit stepsWanted(due);
}

void ReplayPanel::refreshLabels() {
  playButton_->setIcon(
      style()->standardIcon(timeline_.playing() ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
  {
    const QSignalBlocker block(slider_);
    slider_->setValue(static_cast<int>(std::lround(timeline_.timeS() / kSliderResolutionS)));
  }
  time_->setText(tr("%1 / %2 s · step %3 of %4")
                     .arg(timeline_.timeS(), 0, 'f', 2)
                     .arg(timeline_.durationS(), 0, 'f', 2)
                     .arg(timeline_.stepsDue())
                     .arg(timeline_.stepCount()));
}

}  // namespace tetdrill::gui
