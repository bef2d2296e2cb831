// SPDX-License-Identifier: AGPL-3.0-or-later
// The display check of the tests that open windows (run under xvfb-run; skipped without X).
#pragma once
#include <gtest/gtest.h>

#include "tetdrill/render/offscreen.h"

/// Skips a test that needs an X display when there is none.
#define REQUIRE_DISPLAY()                                                                        \
  do {                                                                                           \
    if (!::tetdrill::render::haveDisplay()) GTEST_SKIP() << "no X display (run under xvfb-run)"; \
  } while (0)
