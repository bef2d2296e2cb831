// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal: the atomic writer now lives in core (tetdrill/core/atomic_file.h, issue 15). This alias
// remains only for io/src/segmentation.cpp until that file includes the core header itself.
#pragma once
#include "tetdrill/core/atomic_file.h"

namespace tetdrill::io::detail {

using core::writeAtomically;

}  // namespace tetdrill::io::detail
