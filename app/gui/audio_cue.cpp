// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/audio_cue.h"

#include <QAudioDevice>
#include <QAudioFormat>
#include <QAudioSink>
#include <QIODevice>
#include <QMediaDevices>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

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

QtMessageHandler previousHandler = nullptr;

/// Qt's PulseAudio backend warns on stderr when there is no sound server (CI, Xvfb); the cue
/// reports that itself, once, in the status bar.
void dropPulseWarnings(QtMsgType type, const QMessageLogContext& context, const QString& message) {
  if (message.startsWith("PulseAudioService")) return;
  if (previousHandler != nullptr) previousHandler(type, context, message);
}

QAudioDevice quietDefaultOutput() {
  previousHandler = qInstallMessageHandler(dropPulseWarnings);
  QAudioDevice device = QMediaDevices::defaultAudioOutput();
  qInstallMessageHandler(previousHandler);
  previousHandler = nullptr;
  return device;
}

}  // namespace

AudioCue::AudioCue(QObject* parent) : QObject(parent) {}

AudioCue::~AudioCue() { setEnabled(false); }

void AudioCue::fail(const QString& why) {
  setEnabled(false);
  if (reported_) return;
  reported_ = true;
  emit unavailable(why);
}

bool AudioCue::setEnabled(bool on) {
  if (!on) {
    if (sink_ != nullptr) {
      sink_->disconnect(this);
      sink_->stop();
      sink_->deleteLater();  // may be inside one of its own signals
      sink_ = nullptr;
    }
    if (source_ != nullptr) source_->deleteLater();
    source_ = nullptr;
    return false;
  }
  if (sink_ != nullptr) return true;
  const QAudioDevice device = quietDefaultOutput();
  if (device.isNull()) {
    fail(tr("No audio output device: the audible cue is off"));
    return false;
  }
  QAudioFormat format;
  format.setSampleRate(22050);
  format.setChannelCount(1);
  format.setSampleFormat(QAudioFormat::Int16);
  if (!device.isFormatSupported(format)) {
    fail(tr("The audio output %1 cannot play 16-bit mono: the audible cue is off")
             .arg(device.description()));
    return false;
  }
  auto* source = new CueSource(level_, format.sampleRate(), this);
  source->open(QIODevice::ReadOnly);
  source_ = source;
  sink_ = new QAudioSink(device, format, this);
  connect(sink_, &QAudioSink::stateChanged, this, [this](QAudio::State state) {
    if (sink_ != nullptr && state == QAudio::StoppedState && sink_->error() != QAudio::NoError) {
      fail(tr("The audio output failed: the audible cue is off"));
    }
  });
  sink_->start(source_);
  if (sink_->error() != QAudio::NoError) {
    fail(tr("The audio output could not start: the audible cue is off"));
    return false;
  }
  return true;
}

}  // namespace tetdrill::gui
