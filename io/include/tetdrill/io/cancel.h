// SPDX-License-Identifier: AGPL-3.0-or-later
// Cooperative cancellation of long io operations (segmentation, meshing) run on worker threads.
#pragma once
#include <atomic>
#include <string>

#include "tetdrill/core/error.h"

namespace tetdrill::io {

/// Thrown when the caller's cancel flag was raised; the operation left no partial result.
class Cancelled : public ProcessingError {
 public:
  using ProcessingError::ProcessingError;
};

/// Throws Cancelled("<what> cancelled") when `cancel` is set (null: never).
inline void throwIfCancelled(const std::atomic<bool>* cancel, const char* what) {
  if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) {
    throw Cancelled(std::string(what) + " cancelled");
  }
}

}  // namespace tetdrill::io
