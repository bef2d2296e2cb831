// SPDX-License-Identifier: AGPL-3.0-or-later
// ITK's and VTK's own text output (warnings, errors printed on their "output windows") never
// reaches the terminal raw: our loaders turn what matters into their own one-line errors or
// notes, and the rest is dropped (printed, prefixed, when TETDRILL_LIBRARY_MESSAGES=1).
#pragma once

namespace tetdrill::io {

/// Installs TetDrill's ITK and VTK output windows (idempotent, thread-safe). Every io loader
/// calls it; a program calls it once at start so that rendering messages are routed too.
void routeLibraryMessages();

}  // namespace tetdrill::io
