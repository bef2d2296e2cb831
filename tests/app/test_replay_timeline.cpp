// SPDX-License-Identifier: AGPL-3.0-or-later
// ReplayTimeline (the GUI's replay clock) against hand-worked cases: which steps are due at a
// time, play/pause at a speed, seeking by time, step count and event.
#include <gtest/gtest.h>

#include "tetdrill/core/error.h"
#include "tetdrill/gui/replay_timeline.h"

namespace tetdrill::gui {
namespace {

ReplayTimeline fourSteps() {
  // Steps at 0.5, 1.0, 1.0 and 3.0 s; one event raised by step 2 (the second at 1.0 s).
  return ReplayTimeline({0.5, 1.0, 1.0, 3.0}, {{1.0, 2, "cord: inside margin"}});
}

TEST(ReplayTimeline, StepsDueFollowTheRecordedTimes) {
  ReplayTimeline t = fourSteps();
  EXPECT_EQ(t.stepCount(), 4u);
  EXPECT_DOUBLE_EQ(t.durationS(), 3.0);
  EXPECT_EQ(t.stepsDue(), 0u);
  t.seekTime(0.49);
  EXPECT_EQ(t.stepsDue(), 0u);
  t.seekTime(0.5);
  EXPECT_EQ(t.stepsDue(), 1u);
  t.seekTime(1.0);  // two steps share 1.0 s: both are due together
  EXPECT_EQ(t.stepsDue(), 3u);
  t.seekTime(2.999);
  EXPECT_EQ(t.stepsDue(), 3u);
  t.seekTime(99.0);  // clamped to the end
  EXPECT_DOUBLE_EQ(t.timeS(), 3.0);
  EXPECT_EQ(t.stepsDue(), 4u);
  t.seekTime(-5.0);
  EXPECT_EQ(t.stepsDue(), 0u);
}

TEST(ReplayTimeline, PlaysAtItsSpeedAndStopsAtTheEnd) {
  ReplayTimeline t = fourSteps();
  t.advance(1.0);  // paused: nothing moves
  EXPECT_DOUBLE_EQ(t.timeS(), 0.0);
  t.setSpeed(2.0);
  t.play();
  EXPECT_TRUE(t.playing());
  t.advance(0.25);  // 0.5 s of recording
  EXPECT_DOUBLE_EQ(t.timeS(), 0.5);
  EXPECT_EQ(t.stepsDue(), 1u);
  t.pause();
  t.advance(10.0);
  EXPECT_DOUBLE_EQ(t.timeS(), 0.5);
  t.play();
  t.advance(10.0);
  EXPECT_DOUBLE_EQ(t.timeS(), 3.0);
  EXPECT_FALSE(t.playing());
  t.play();  // at the end: stays paused
  EXPECT_FALSE(t.playing());
  t.setSpeed(1000.0);
  EXPECT_DOUBLE_EQ(t.speed(), 64.0);
  t.setSpeed(0.0);
  EXPECT_DOUBLE_EQ(t.speed(), 1.0 / 16.0);
}

TEST(ReplayTimeline, SeeksToStepsAndEvents) {
  ReplayTimeline t = fourSteps();
  t.seekSteps(1);
  EXPECT_EQ(t.stepsDue(), 1u);
  t.seekSteps(4);
  EXPECT_EQ(t.stepsDue(), 4u);
  t.seekSteps(0);
  EXPECT_EQ(t.stepsDue(), 0u);
  t.seekEvent(0);  // the event's own step is applied
  EXPECT_DOUBLE_EQ(t.timeS(), 1.0);
  EXPECT_GE(t.stepsDue(), 3u);
  t.seekEvent(7);  // no such event: nothing moves
  EXPECT_DOUBLE_EQ(t.timeS(), 1.0);
}

TEST(ReplayTimeline, RefusesTimesThatGoBackOrEventsBeyondTheSteps) {
  EXPECT_THROW(ReplayTimeline({1.0, 0.5}), InputError);
  EXPECT_THROW(ReplayTimeline({-1.0}), InputError);
  EXPECT_THROW(ReplayTimeline({0.0, 1.0}, {{1.0, 2, "x"}}), InputError);
  EXPECT_NO_THROW(ReplayTimeline({}, {}));
}

}  // namespace
}  // namespace tetdrill::gui
