// SPDX-License-Identifier: AGPL-3.0-or-later
// The optional audible warning of structures at risk: a generated tone in short beeps whose
// repetition rate rises with the warning level (Qt Multimedia's QAudioSink in pull mode). With no
// audio device (CI, Xvfb, a headless box) it fails quietly, once, with a message for the status
// bar. The tone itself is a pure function (tested without a device).
#pragma once
#include <QObject>
#include <QString>

#include <atomic>
#include <cstdint>
#include <span>

#include "tetdrill/core/structure_monitor.h"

#include <memory>

namespace tetdrill::gui {

namespace detail {
class PullSink;
}

/// Beeps per second at a level: Clear 0 (silent), Approaching 2, InsideMargin 5, Touching 10.
double cueRepetitionHz(core::WarningLevel level);
/// Pitch of the beeps, Hz (rises with the level too: 660, 880, 1100).
double cueToneHz(core::WarningLevel level);
/// Fraction of each repetition period the tone sounds (0.35; Touching 0.6).
double cueDutyCycle(core::WarningLevel level);

/// Fills `out` with mono 16-bit samples of the cue at `level`, continuing at sample `clock`
/// (advanced by out.size()): beeps start at every whole repetition period of the clock, with a
/// 4 ms linear fade in and out; Clear is silence. Peak amplitude 0.3 of full scale.
void fillCue(std::span<std::int16_t> out, int sampleRate, core::WarningLevel level,
             std::uint64_t& clock);

/// The cue player. Off until setEnabled(true); the level can be set at any time.
class AudioCue : public QObject {
  Q_OBJECT

 public:
  explicit AudioCue(QObject* parent = nullptr);
  ~AudioCue() override;

  /// Starts or stops the sound. Starting without a usable audio output emits unavailable() (the
  /// first time only) and leaves the cue off; returns whether it is on.
  bool setEnabled(bool on);
  [[nodiscard]] bool enabled() const;
  /// The level to sound (read by the audio pull; no allocation, no lock).
  void setLevel(core::WarningLevel level) {
    level_.store(static_cast<std::uint8_t>(level), std::memory_order_relaxed);
  }
  [[nodiscard]] core::WarningLevel level() const {
    return static_cast<core::WarningLevel>(level_.load(std::memory_order_relaxed));
  }

 signals:
  /// No audio output could be opened ("no audio output device: the audible cue is off").
  void unavailable(const QString& why);

 private:
  void fail(const QString& why);

  std::unique_ptr<detail::PullSink> out_;  // audio_output.h
  std::atomic<std::uint8_t> level_{0};
  bool reported_ = false;
};

}  // namespace tetdrill::gui
