// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/drill_audio.h"

#include <QAudioFormat>
#include <QIODevice>

#include <algorithm>
#include <array>
#include <cmath>

#include "audio_output.h"

namespace tetdrill::gui {

namespace {

/// Pull-mode source: renders what the sink asks for from the newest published input, in
/// fixed-size blocks (no allocation, no lock, never waits).
class DrillSource final : public QIODevice {
 public:
  DrillSource(haptics::TripleBuffer<haptics::DrillSoundInput>& input,
              std::atomic<std::uint64_t>& pulled, std::atomic<std::uint64_t>& audible,
              QObject* parent)
      : QIODevice(parent), input_(input), pulled_(pulled), audible_(audible) {}
  bool isSequential() const override { return true; }
  qint64 bytesAvailable() const override { return 4096 + QIODevice::bytesAvailable(); }

 protected:
  qint64 readData(char* data, qint64 maxSize) override {
    const haptics::DrillSoundInput& in = input_.read();
    auto* out = reinterpret_cast<std::int16_t*>(data);
    const auto want = static_cast<std::size_t>(std::max<qint64>(0, maxSize / 2));
    std::size_t done = 0;
    std::uint64_t audible = 0;
    while (done < want) {
      const std::size_t n = std::min(block_.size(), want - done);
      haptics::renderDrillSound(in, state_, std::span<float>(block_.data(), n));
      for (std::size_t i = 0; i < n; ++i) {
        const float v = std::clamp(block_[i], -1.0f, 1.0f);
        out[done + i] = static_cast<std::int16_t>(std::lround(v * 32767.0f));
        if (out[done + i] != 0) ++audible;
      }
      done += n;
    }
    pulled_.fetch_add(want, std::memory_order_relaxed);
    audible_.fetch_add(audible, std::memory_order_relaxed);
    return static_cast<qint64>(2 * want);
  }
  qint64 writeData(const char*, qint64) override { return -1; }

 private:
  haptics::TripleBuffer<haptics::DrillSoundInput>& input_;
  std::atomic<std::uint64_t>& pulled_;
  std::atomic<std::uint64_t>& audible_;
  haptics::DrillSoundState state_{};
  std::array<float, 1024> block_{};
};

}  // namespace

DrillAudio::DrillAudio(QObject* parent)
    : QObject(parent), out_(std::make_unique<detail::PullSink>()) {
  input_.sampleRateHz = kSampleRateHz;
  input_.rpm = 0.0;
  publish();
}

DrillAudio::~DrillAudio() { setEnabled(false); }

bool DrillAudio::enabled() const { return out_->isOpen(); }

void DrillAudio::publish() { shared_.write(input_); }

void DrillAudio::setDrill(double rpm, double maxRpm, double forceN, double forceLimitN) {
  input_.rpm = std::isfinite(rpm) ? std::max(0.0, rpm) : 0.0;
  if (std::isfinite(maxRpm) && maxRpm > 0.0) input_.maxRpm = maxRpm;
  input_.forceN = std::isfinite(forceN) ? std::max(0.0, forceN) : 0.0;
  if (std::isfinite(forceLimitN) && forceLimitN > 0.0) input_.forceLimitN = forceLimitN;
  publish();
}

void DrillAudio::setTimbre(const haptics::DrillTimbre& timbre) {
  input_.timbre = timbre;
  publish();
}

bool DrillAudio::setEnabled(bool on) {
  if (!on) {
    out_->close();
    return false;
  }
  if (out_->isOpen()) return true;
  QAudioFormat format;
  format.setSampleRate(kSampleRateHz);
  format.setChannelCount(1);
  format.setSampleFormat(QAudioFormat::Int16);
  auto fail = [this](const QString& why) {
    out_->close();
    emit unavailable(why);
  };
  const QString why = out_->open(this, format, new DrillSource(shared_, pulled_, audible_, this),
                                 tr("the drill sound"), fail);
  if (!why.isEmpty()) {
    fail(why);
    return false;
  }
  return true;
}

}  // namespace tetdrill::gui
