// SPDX-License-Identifier: AGPL-3.0-or-later
// Part of tetdrill_render_tests (label `render`): the tests of this executable run with no X
// display, whoever starts them (scripts/test.sh runs them outside xvfb-run as well). DISPLAY is
// removed before main, so it is unset for the tests and for the `tetdrill` processes they start:
// no X connection can be made, and every picture must come from the headless (EGL) backend.
#include <cstdlib>

namespace {

const bool kDisplayUnset = [] {
  unsetenv("DISPLAY");
  return true;
}();

}  // namespace
