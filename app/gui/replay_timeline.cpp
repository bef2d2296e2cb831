// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/replay_timeline.h"

#include <algorithm>
#include <cmath>

#include "tetdrill/core/error.h"

namespace tetdrill::gui {

ReplayTimeline::ReplayTimeline(std::vector<double> stepTimesS, std::vector<TimelineEvent> events)
    : times_(std::move(stepTimesS)), events_(std::move(events)) {
  for (std::size_t i = 0; i < times_.size(); ++i) {
    if (!std::isfinite(times_[i]) || times_[i] < 0.0 || (i > 0 && times_[i] < times_[i - 1]))
      throw InputError("recording: step " + std::to_string(i) +
                       " has a time that is negative, not finite or before the previous step's");
  }
  for (const TimelineEvent& e : events_) {
    if (e.step >= times_.size())
      throw InputError("recording: an event refers to step " + std::to_string(e.step) + " of " +
                       std::to_string(times_.size()));
  }
}

std::size_t ReplayTimeline::stepsDue() const {
  return static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), time_) -
                                  times_.begin());
}

double ReplayTimeline::timeOfSteps(std::size_t steps) const {
  if (steps == 0 || times_.empty()) return 0.0;
  return times_[std::min(steps, times_.size()) - 1];
}

void ReplayTimeline::setSpeed(double factor) {
  if (!std::isfinite(factor)) return;
  speed_ = std::clamp(factor, 1.0 / 16.0, 64.0);
}

void ReplayTimeline::advance(double wallS) {
  if (!playing_ || !(wallS > 0.0) || !std::isfinite(wallS)) return;
  time_ = std::min(durationS(), time_ + wallS * speed_);
  if (time_ >= durationS()) playing_ = false;
}

void ReplayTimeline::seekTime(double timeS) {
  if (!std::isfinite(timeS)) return;
  time_ = std::clamp(timeS, 0.0, durationS());
  if (time_ >= durationS()) playing_ = false;
}

void ReplayTimeline::seekSteps(std::size_t steps) { seekTime(timeOfSteps(steps)); }

void ReplayTimeline::seekEvent(std::size_t index) {
  if (index >= events_.size()) return;
  seekSteps(events_[index].step + 1);
}

}  // namespace tetdrill::gui
