// SPDX-License-Identifier: AGPL-3.0-or-later
// The clock of a replayed recording (issue 12): which recorded erosion steps are due at a replay
// time, play/pause at a speed, and seeking to a time or to a warning event. No Qt widgets and no
// mesh: the replay dock (replay_panel) shows it and MainWindow applies the steps it asks for.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace tetdrill::gui {

/// A warning event on the timeline (from the recording's event rows).
struct TimelineEvent {
  double timeS = 0.0;    ///< recording time of the step that raised it, s
  std::size_t step = 0;  ///< 0-based index of that step
  std::string label;     ///< e.g. "spinal_cord: inside margin (0.84 mm)"
};

/// Replay time and speed over the step times of a recording (seconds from its start, not
/// decreasing). stepsDue() is how many steps have happened at the current time: step i is due once
/// time >= stepTimes[i] (steps with equal times are due together).
class ReplayTimeline {
 public:
  ReplayTimeline() = default;
  /// Throws InputError when the times decrease or are not finite.
  explicit ReplayTimeline(std::vector<double> stepTimesS, std::vector<TimelineEvent> events = {});

  [[nodiscard]] std::size_t stepCount() const { return times_.size(); }
  [[nodiscard]] double durationS() const { return times_.empty() ? 0.0 : times_.back(); }
  [[nodiscard]] double timeS() const { return time_; }
  [[nodiscard]] bool playing() const { return playing_; }
  [[nodiscard]] double speed() const { return speed_; }
  [[nodiscard]] const std::vector<TimelineEvent>& events() const { return events_; }

  /// Steps due at the current time (0..stepCount()).
  [[nodiscard]] std::size_t stepsDue() const;
  /// Time at which `steps` steps are due (0 for 0 steps).
  [[nodiscard]] double timeOfSteps(std::size_t steps) const;

  /// Plays from the current time (nothing when at the end).
  void play() { playing_ = time_ < durationS(); }
  void pause() { playing_ = false; }
  /// Replay speed factor, clamped to [1/16, 64].
  void setSpeed(double factor);
  /// Advances by `wallS` seconds of wall time × speed while playing; stops at the end.
  void advance(double wallS);
  /// Moves to a time (clamped to [0, duration]).
  void seekTime(double timeS);
  /// Moves to the moment `steps` steps are due.
  void seekSteps(std::size_t steps);
  /// Moves to event `index` (its step included); out-of-range indices are ignored.
  void seekEvent(std::size_t index);

 private:
  std::vector<double> times_;
  std::vector<TimelineEvent> events_;
  double time_ = 0.0;
  double speed_ = 1.0;
  bool playing_ = false;
};

}  // namespace tetdrill::gui
