// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal: collects VTK error/warning events of one algorithm so that failures become our own
// exceptions (one line) instead of text on VTK's output window, which is ours too.
#pragma once
#include <vtkCommand.h>
#include <vtkObject.h>
#include <vtkSmartPointer.h>

#include <string>

#include "tetdrill/io/library_messages.h"

namespace tetdrill::io::detail {

/// Observer that remembers the first error message of the objects it is attached to.
class VtkErrorCatcher : public vtkCommand {
 public:
  static VtkErrorCatcher* New() { return new VtkErrorCatcher; }
  void Execute(vtkObject* /*caller*/, unsigned long event, void* data) override {
    if (event == vtkCommand::ErrorEvent) {
      if (!error_) message_ = firstLine(data);
      error_ = true;
    }
  }
  /// Watches errors and warnings of `object` (warnings are swallowed: they are noise here).
  /// Text of objects not watched (a reader's inner parser) goes to our output window instead
  /// of the terminal (see library_messages.h).
  void watch(vtkObject* object) {
    routeLibraryMessages();
    object->AddObserver(vtkCommand::ErrorEvent, this);
    object->AddObserver(vtkCommand::WarningEvent, this);
  }
  [[nodiscard]] bool failed() const { return error_; }
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  static std::string firstLine(void* data) {
    std::string text = data != nullptr ? static_cast<const char*>(data) : "unknown VTK error";
    // VTK messages start with "ERROR: In file, line N\nvtkClass (0x...): text"; keep the text.
    if (auto pos = text.find("): "); pos != std::string::npos) text = text.substr(pos + 3);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    for (char& c : text) {
      if (c == '\n') c = ' ';
    }
    return text;
  }
  bool error_ = false;
  std::string message_;
};

}  // namespace tetdrill::io::detail
