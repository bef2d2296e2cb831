// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/tool_path.h"
