// SPDX-License-Identifier: AGPL-3.0-or-later
// The one percentile rule of the project (CLI statistics, benchmarks): nearest rank, and one
// spelling of the keys under which percentiles are stored in JSON ("p50", "p95", "p99", "p999").
#pragma once
#include <span>
#include <string>
#include <vector>

namespace tetdrill::core {

/// Nearest-rank percentile of values sorted ascending: the ceil(q * n)-th smallest (at least the
/// first), q in 0..1 (clamped). 0 when there are no values.
[[nodiscard]] double percentileOfSorted(std::span<const double> sorted, double q);

/// The same of unsorted values (sorts its own copy).
[[nodiscard]] double percentile(std::vector<double> values, double q);

/// The JSON key of the q-percentile: "p" and the percent without its decimal point, e.g. 0.5 ->
/// "p50", 0.95 -> "p95", 0.99 -> "p99", 0.999 -> "p999". (Older files also said "median" for p50;
/// writers keep that alias for one release, see doc/03-formats.md.)
[[nodiscard]] std::string percentileKey(double q);

}  // namespace tetdrill::core
