// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/audio_cue.h"

#include <QAudioFormat>
#include <QIODevice>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "audio_output.h"

namespace tetdrill::gui {

double cueRepetitionHz(core::WarningLevel level) {
  switch (level) {
    case core::WarningLevel::Clear:
      return 0.0;
    case core::WarningLevel::Approaching:
      return 2.0;
    case core::WarningLevel::InsideMargin:
      return 5.0;
    case core::WarningLevel::Touching:
      return 10.0;
  }
  return 0.0;
}

double cueToneHz(core::WarningLevel level) {
  switch (level) {
    case core::WarningLevel::Clear:
    case core::WarningLevel::Approaching:
      return 660.0;
    case core::WarningLevel::InsideMargin:
      return 880.0;
    case core::WarningLevel::Touching:
      return 1100.0;
  }
  return 660.0;
}

double cueDutyCycle(core::WarningLevel level) {
  return level == core::WarningLevel::Touching ? 0.6 : 0.35;
}

void fillCue(std::span<std::int16_t> out, int sampleRate, core::WarningLevel level,
             std::uint64_t& clock) {
  const double rate = cueRepetitionHz(level);
  if (rate <= 0.0 || sampleRate <= 0) {
    std::fill(out.begin(), out.end(), std::int16_t{0});
    clock += out.size();
    return;
  }
  const double sr = sampleRate;
  const double period = sr / rate;                     // samples per repetition
  const double on = cueDutyCycle(level) * period;      // samples of tone per repetition
  const double fade = std::min(0.004 * sr, 0.5 * on);  // 4 ms ramps
  const double w = 2.0 * std::numbers::pi * cueToneHz(level) / sr;
  constexpr double kPeak = 0.3 * 32767.0;
  for (std::int16_t& s : out) {
    const double n = static_cast<double>(clock++);
    const double inPeriod = std::fmod(n, period);
    double v = 0.0;
    if (inPeriod < on) {
      const double envelope = std::min({1.0, inPeriod / fade, (on - inPeriod) / fade});
      v = kPeak * envelope * std::sin(w * inPeriod);
    }
    s = static_cast<std::int16_t>(std::lround(v));
  }
}

namespace {

/// Pull-mode source of the sink: fills whatever the sink asks for with the cue of the current
/// level. Never blocks; allocates only its reusable buffer.
class CueSource final : public QIODevice {
 public:
  CueSource(const std::atomic<std::uint8_t>& level, int sampleRate, QObject* parent)
      : QIODevice(parent), level_(level), sampleRate_(sampleRate) {}
  bool isSequential() const override { return true; }
  qint64 bytesAvailable() const override { return 4096 + QIODevice::bytesAvailable(); }

 protected:
  qint64 readData(char* data, qint64 maxSize) override {
    const auto n = static_cast<std::size_t>(maxSize / 2);
    buffer_.resize(n);
    fillCue(buffer_, sampleRate_,
            static_cast<core::WarningLevel>(level_.load(std::memory_order_relaxed)), clock_);
    std::copy_n(reinterpret_cast<const char*>(buffer_.data()), 2 * n, data);
    return static_cast<qint64>(2 * n);
  }
  qint64 writeData(const char*, qint64) override { return -1; }

 private:
  const std::atomic<std::uint8_t>& level_;
  int sampleRate_;
  std::uint64_t clock_ = 0;
  std::vector<std::int16_t> buffer_;
};

}  // namespace

AudioCue::AudioCue(QObject* parent) : QObject(parent), out_(std::make_unique<detail::PullSink>()) {}

AudioCue::~AudioCue() { setEnabled(false); }

bool AudioCue::enabled() const { return out_->isOpen(); }

void AudioCue::fail(const QString& why) {
  setEnabled(false);
  if (reported_) return;
  reported_ = true;
  emit unavailable(why);
}

bool AudioCue::setEnabled(bool on) {
  if (!on) {
    out_->close();
    return false;
  }
  if (out_->isOpen()) return true;
  QAudioFormat format;
  format.setSampleRate(22050);
  format.setChannelCount(1);
  format.setSampleFormat(QAudioFormat::Int16);
  const QString why = out_->open(this, format, new CueSource(level_, format.sampleRate(), this),
                                 tr("the audible cue"), [this](const QString& w) { fail(w); });
  if (!why.isEmpty()) {
    fail(why);
    return false;
  }
  return true;
}

}  // namespace tetdrill::gui
