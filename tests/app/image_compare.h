// SPDX-License-Identifier: AGPL-3.0-or-later
// Image baselines for rendering tests (STYLE.md: a missing baseline writes the image it got and
// fails, so that a person can look at it and commit it).
#pragma once
#include <gtest/gtest.h>

#include <string>

#include "tetdrill/render/offscreen.h"

namespace tetdrill::test {

/// How two images differ.
struct ImageDiff {
  double meanAbs = 0.0;       ///< mean absolute difference per channel, 0..255
  double fractionOver = 0.0;  ///< fraction of pixels whose largest channel difference > 40
  bool sameSize = false;
};

/// Compares two images of the same size.
ImageDiff diffImages(const render::RgbImage& a, const render::RgbImage& b);

/// Compares `image` with tests/app/baselines/NAME.png: passes when the mean difference is below
/// 2.5 levels and at most 0.5 % of the pixels differ by more than 40 levels (antialiasing and
/// rasterizer differences). Always writes the image to TETDRILL_TEST_OUTPUT/NAME.png; fails when
/// the baseline is missing.
::testing::AssertionResult matchesBaseline(const render::RgbImage& image, const std::string& name);

/// Whether two renders of the same scene agree within the baseline threshold above (mean
/// difference below 2.5 levels, at most 0.5 % of the pixels over 40 levels).
::testing::AssertionResult sameWithinBaselineThreshold(const render::RgbImage& a,
                                                       const render::RgbImage& b);

/// Fraction of pixels inside the rectangle [x0,x1) x [y0,y1) (rows bottom-up) that differ by more
/// than `threshold` in some channel.
double changedFraction(const render::RgbImage& a, const render::RgbImage& b, int x0, int y0, int x1,
                       int y1, int threshold = 30);

}  // namespace tetdrill::test
