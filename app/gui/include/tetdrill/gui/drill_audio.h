// SPDX-License-Identifier: AGPL-3.0-or-later
// The drill sound of tetdrill-gui (issue 13): haptics' pure synthesiser (drill_sound.h) played
// through a pull-mode QAudioSink (the sink handling is the structure cue's, audio_output.h). The
// GUI thread publishes what the drill does (speed, load, the burr's timbre) through a lock-free
// triple buffer; the sink's pull renders from the newest value. Nothing here runs on, or waits
// for, the haptic loop: the GUI reads the simulator's live telemetry as it always does.
// With no audio output (CI, Xvfb; TETDRILL_TEST_NO_AUDIO=1 forces that case) it stays off and
// says so once (unavailable()).
#pragma once
#include <QObject>
#include <QString>

#include <atomic>
#include <cstdint>
#include <memory>

#include "tetdrill/haptics/drill_sound.h"
#include "tetdrill/haptics/lockfree.h"

namespace tetdrill::gui {

namespace detail {
class PullSink;
}

class DrillAudio : public QObject {
  Q_OBJECT

 public:
  /// Output format: mono 16-bit at this rate.
  static constexpr int kSampleRateHz = 48000;

  explicit DrillAudio(QObject* parent = nullptr);
  ~DrillAudio() override;

  /// Starts or stops the sound; returns whether it plays. Without a usable output it emits
  /// unavailable() (each time it is asked to start) and stays off.
  bool setEnabled(bool on);
  [[nodiscard]] bool enabled() const;
  /// What the drill does now (GUI thread; lock-free): speed and its maximum (rpm), |F| on the
  /// burr and the force limit (N).
  void setDrill(double rpm, double maxRpm, double forceN, double forceLimitN);
  /// The burr's timbre (burr.h), from the next buffer on.
  void setTimbre(const haptics::DrillTimbre& timbre);
  /// The input the next buffer is rendered from (as published).
  [[nodiscard]] const haptics::DrillSoundInput& published() const { return input_; }
  /// Samples the sink has pulled so far, and how many of them were not silent (any thread).
  [[nodiscard]] std::uint64_t samplesPulled() const {
    return pulled_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t audibleSamples() const {
    return audible_.load(std::memory_order_relaxed);
  }

 signals:
  void unavailable(const QString& why);

 private:
  void publish();

  std::unique_ptr<detail::PullSink> out_;
  haptics::DrillSoundInput input_{};  // GUI thread's copy
  haptics::TripleBuffer<haptics::DrillSoundInput> shared_;
  std::atomic<std::uint64_t> pulled_{0};
  std::atomic<std::uint64_t> audible_{0};
};

}  // namespace tetdrill::gui
