// SPDX-License-Identifier: AGPL-3.0-or-later
// Placeholder registration, replaced by the module owner.
#include "commands.h"

namespace tetdrill::cli {
void addDrillCommand(CLI::App& app) { (void)app; }
}  // namespace tetdrill::cli
