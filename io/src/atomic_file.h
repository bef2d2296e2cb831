// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal: atomic file output. Writers write a temporary file in the destination's folder and
// rename it over the destination only when writing succeeded, so no half-written file is ever seen.
#pragma once
#include <filesystem>
#include <functional>

namespace tetdrill::io::detail {

/// Calls write(tempPath), then renames tempPath to `file`. On any exception (or rename failure)
/// the temporary file is removed and the error is rethrown (rename failure -> InputError).
/// The destination's folder must exist (InputError otherwise).
void writeAtomically(const std::filesystem::path& file,
                     const std::function<void(const std::filesystem::path&)>& write);

}  // namespace tetdrill::io::detail
