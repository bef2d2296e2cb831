// SPDX-License-Identifier: AGPL-3.0-or-later
// Keeps one known-harmless VTK message from users while every other VTK error still shows.
#pragma once
#include <string>
#include <string_view>

class vtkObject;
class vtkCallbackCommand;

namespace tetdrill::render {

/// True for the line VTK 9.1 logs when its bundled GLEW runs in an EGL context:
/// "GLEW could not be initialized: Unknown error". See vtk_error_filter.cpp for why it is harmless.
bool isHarmlessGlewMessage(std::string_view text);

/// While alive, observes `source`'s ErrorEvent (VTK then sends that object's errors to the
/// observer instead of printing them): drops the harmless GLEW line, forwards every other error to
/// vtkOutputWindow as VTK would have (so it is still printed) and keeps the first one.
class VtkErrorFilter {
 public:
  explicit VtkErrorFilter(vtkObject* source);
  ~VtkErrorFilter();
  VtkErrorFilter(const VtkErrorFilter&) = delete;
  VtkErrorFilter& operator=(const VtkErrorFilter&) = delete;

  /// The first error that was not dropped, "" when none.
  [[nodiscard]] const std::string& firstError() const { return firstError_; }
  /// How many harmless GLEW lines were dropped.
  [[nodiscard]] int dropped() const { return dropped_; }

 private:
  static void onError(vtkObject* caller, unsigned long event, void* self, void* text);

  vtkObject* source_;
  vtkCallbackCommand* command_;
  unsigned long tag_ = 0;
  std::string firstError_;
  int dropped_ = 0;
};

}  // namespace tetdrill::render
