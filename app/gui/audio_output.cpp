// SPDX-License-Identifier: AGPL-3.0-or-later
#include "audio_output.h"

#include <QAudioSink>
#include <QIODevice>
#include <QMediaDevices>

#include <cstdlib>
#include <cstring>
#include <utility>

namespace tetdrill::gui::detail {

namespace {

QtMessageHandler previousHandler = nullptr;

void dropPulseWarnings(QtMsgType type, const QMessageLogContext& context, const QString& message) {
  if (message.startsWith("PulseAudioService")) return;
  if (previousHandler != nullptr) previousHandler(type, context, message);
}

}  // namespace

QAudioDevice quietDefaultOutput() {
  const char* forced = std::getenv("TETDRILL_TEST_NO_AUDIO");
  if (forced != nullptr && std::strcmp(forced, "1") == 0) return {};
  previousHandler = qInstallMessageHandler(dropPulseWarnings);
  QAudioDevice device = QMediaDevices::defaultAudioOutput();
  qInstallMessageHandler(previousHandler);
  previousHandler = nullptr;
  return device;
}

QString PullSink::open(QObject* owner, const QAudioFormat& format, QIODevice* source,
                       const QString& what, std::function<void(const QString&)> onFailure) {
  close();
  const QAudioDevice device = quietDefaultOutput();
  if (device.isNull()) {
    delete source;
    return QObject::tr("No audio output device: %1 is off").arg(what);
  }
  if (!device.isFormatSupported(format)) {
    delete source;
    return QObject::tr("The audio output %1 cannot play %2 Hz %3 mono: %4 is off")
        .arg(device.description())
        .arg(format.sampleRate())
        .arg(QString::fromLatin1(format.sampleFormat() == QAudioFormat::Float ? "float" : "16-bit"))
        .arg(what);
  }
  source->open(QIODevice::ReadOnly);
  source_ = source;
  sink_ = new QAudioSink(device, format, owner);
  QObject::connect(sink_, &QAudioSink::stateChanged, owner,
                   [this, what, onFailure = std::move(onFailure)](QAudio::State state) {
                     if (sink_ != nullptr && state == QAudio::StoppedState &&
                         sink_->error() != QAudio::NoError) {
                       close();
                       if (onFailure)
                         onFailure(QObject::tr("The audio output failed: %1 is off").arg(what));
                     }
                   });
  sink_->start(source_);
  if (sink_->error() != QAudio::NoError) {
    close();
    return QObject::tr("The audio output could not start: %1 is off").arg(what);
  }
  return {};
}

void PullSink::close() {
  if (sink_ != nullptr) {
    sink_->disconnect();
    sink_->stop();
    sink_->deleteLater();  // may be inside one of its own signals
    sink_ = nullptr;
  }
  if (source_ != nullptr) source_->deleteLater();
  source_ = nullptr;
}

}  // namespace tetdrill::gui::detail
