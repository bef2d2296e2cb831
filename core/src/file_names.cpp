// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/file_names.h"

#include <algorithm>

namespace tetdrill::core {

std::string toLower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) {
    return static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  });
  return text;
}

std::string lowerExtension(const std::filesystem::path& file) {
  return toLower(file.extension().string());
}

bool hasSuffix(const std::filesystem::path& file, const std::string& suffix) {
  const std::string name = toLower(file.filename().string());
  return name.size() >= suffix.size() &&
         name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace tetdrill::core
