// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/tet_mesh.h"
