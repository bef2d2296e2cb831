// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to tetdrill_gui_lib: the QAudioSink handling shared by the structure cue
// (audio_cue.cpp) and the drill sound (drill_audio.cpp): the default output (quietly: Qt's
// PulseAudio backend warns on stderr when there is no sound server), a pull-mode sink started on
// a source, and its failures reported once as one status-bar line.
// Test hook: TETDRILL_TEST_NO_AUDIO=1 makes the default output "none" (the CI case on a machine
// that has one).
#pragma once
#include <QAudioDevice>
#include <QAudioFormat>
#include <QObject>
#include <QString>

#include <functional>

class QAudioSink;
class QIODevice;

namespace tetdrill::gui::detail {

/// The default audio output, or a null device when there is none (or TETDRILL_TEST_NO_AUDIO=1).
QAudioDevice quietDefaultOutput();

/// One pull-mode sink. Not copyable; close() (or the destructor) stops it.
class PullSink {
 public:
  PullSink() = default;
  PullSink(const PullSink&) = delete;
  PullSink& operator=(const PullSink&) = delete;
  ~PullSink() { close(); }

  /// Opens the default output in `format` and starts pulling from `source` (opened here; its
  /// parent should be `owner`). On failure nothing stays open and the reason is returned, naming
  /// `what` ("the audible cue"): "No audio output device: the audible cue is off". A later
  /// failure of the running sink calls `onFailure` with such a line (after close()).
  QString open(QObject* owner, const QAudioFormat& format, QIODevice* source, const QString& what,
               std::function<void(const QString&)> onFailure);
  /// Stops the sink and deletes sink and source (later: it may be inside one of their signals).
  void close();
  [[nodiscard]] bool isOpen() const { return sink_ != nullptr; }
  [[nodiscard]] QAudioSink* sink() const { return sink_; }

 private:
  QAudioSink* sink_ = nullptr;
  QIODevice* source_ = nullptr;
};

}  // namespace tetdrill::gui::detail
