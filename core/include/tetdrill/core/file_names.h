// SPDX-License-Identifier: AGPL-3.0-or-later
// File-name tests shared by every module: formats are chosen by extension, case-insensitively.
#pragma once
#include <filesystem>
#include <string>

namespace tetdrill::core {

/// ASCII lower case of `text` (locale-independent).
[[nodiscard]] std::string toLower(std::string text);

/// The extension of `file` in lower case, with its dot (".vtu"; "" when there is none).
[[nodiscard]] std::string lowerExtension(const std::filesystem::path& file);

/// Whether the file name of `file` ends in `suffix` (lower case, e.g. ".nii.gz"), ignoring case.
[[nodiscard]] bool hasSuffix(const std::filesystem::path& file, const std::string& suffix);

}  // namespace tetdrill::core
