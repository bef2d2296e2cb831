// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/percentile.h"

#include <algorithm>
#include <cmath>

namespace tetdrill::core {

double percentileOfSorted(std::span<const double> sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double n = static_cast<double>(sorted.size());
  const auto rank = static_cast<std::size_t>(std::ceil(std::clamp(q, 0.0, 1.0) * n));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

double percentile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return percentileOfSorted(values, q);
}

std::string percentileKey(double q) {
  // Per mille first (0.999 -> 999), then drop trailing zeros down to two digits (500 -> 50).
  auto perMille = static_cast<long>(std::lround(std::clamp(q, 0.0, 1.0) * 1000.0));
  std::string digits = std::to_string(perMille);
  if (perMille % 10 == 0) digits = std::to_string(perMille / 10);
  return "p" + digits;
}

}  // namespace tetdrill::core
