// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/io/mesh_files.h"
