// SPDX-License-Identifier: AGPL-3.0-or-later
#include "image_compare.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace tetdrill::test {

ImageDiff diffImages(const render::RgbImage& a, const render::RgbImage& b) {
  ImageDiff d;
  d.sameSize = a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size();
  if (!d.sameSize || a.rgb.empty()) return d;
  double sum = 0.0;
  std::size_t over = 0;
  const std::size_t n = a.rgb.size() / 3;
  for (std::size_t i = 0; i < n; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int diff = std::abs(int(a.rgb[3 * i + c]) - int(b.rgb[3 * i + c]));
      sum += diff;
      worst = std::max(worst, diff);
    }
    if (worst > 40) ++over;
  }
  d.meanAbs = sum / static_cast<double>(a.rgb.size());
  d.fractionOver = static_cast<double>(over) / static_cast<double>(n);
  return d;
}

::testing::AssertionResult matchesBaseline(const render::RgbImage& image, const std::string& name) {
  const std::filesystem::path got = std::filesystem::path(TETDRILL_TEST_OUTPUT) / (name + ".png");
  render::writePng(image, got);
  const std::filesystem::path base =
      std::filesystem::path(TETDRILL_APP_BASELINES) / (name + ".png");
  if (!std::filesystem::exists(base)) {
    return ::testing::AssertionFailure()
           << "no baseline " << base << "; the rendered image was written to " << got
           << " (look at it, then copy it there)";
  }
  const render::RgbImage expected = render::readPng(base);
  ::testing::AssertionResult same = sameWithinBaselineThreshold(image, expected);
  if (!same) return same << " (baseline " << base << ", got " << got << ")";
  return same;
}

::testing::AssertionResult sameWithinBaselineThreshold(const render::RgbImage& a,
                                                       const render::RgbImage& b) {
  const ImageDiff d = diffImages(a, b);
  if (!d.sameSize) {
    return ::testing::AssertionFailure() << "size " << a.width << "x" << a.height
                                         << " differs from " << b.width << "x" << b.height;
  }
  if (d.meanAbs > 2.5 || d.fractionOver > 0.005) {
    return ::testing::AssertionFailure() << "images differ: mean " << d.meanAbs
                                         << ", pixels over 40: " << 100.0 * d.fractionOver << " %";
  }
  return ::testing::AssertionSuccess()
         << "mean " << d.meanAbs << ", pixels over 40: " << 100.0 * d.fractionOver << " %";
}

double changedFraction(const render::RgbImage& a, const render::RgbImage& b, int x0, int y0, int x1,
                       int y1, int threshold) {
  if (a.width != b.width || a.height != b.height) return 1.0;
  x0 = std::clamp(x0, 0, a.width);
  x1 = std::clamp(x1, 0, a.width);
  y0 = std::clamp(y0, 0, a.height);
  y1 = std::clamp(y1, 0, a.height);
  std::size_t changed = 0;
  std::size_t total = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * a.width + x);
      int worst = 0;
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(int(a.rgb[i + c]) - int(b.rgb[i + c])));
      if (worst > threshold) ++changed;
      ++total;
    }
  }
  return total == 0 ? 0.0 : static_cast<double>(changed) / static_cast<double>(total);
}

}  // namespace tetdrill::test
