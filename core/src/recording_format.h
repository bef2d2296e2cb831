// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to the `.tdrec` format (recording.h, doc/03-formats.md): what the writer
// (recording_writer.cpp) and the reader (recording_reader.cpp) must agree on.
#pragma once
#include <charconv>
#include <string>

namespace tetdrill::core {

inline constexpr const char* kMagic = "TETDRILL-RECORDING";
inline constexpr const char* kUnits = "length mm, time s, force N, volume mm3, energy J";
inline constexpr const char* kStepColumns =
    "S,step,t_s,ax_mm,ay_mm,az_mm,bx_mm,by_mm,bz_mm,radius_mm,dx,dy,dz,spin,erode,energy_j,"
    "fx_n,fy_n,fz_n,removed_mm3,cumulative_mm3";
inline constexpr const char* kEventColumns =
    "E,step,structure,level,previous,distance_mm,cx_mm,cy_mm,cz_mm";
inline constexpr const char* kBurrColumns = "B,step,burr,radius_mm,specific_energy_j_per_mm3";

/// The shortest text that reads back to the same double (std::to_chars): a replay sees the
/// recorded capsules and energies bit for bit.
inline std::string num(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace tetdrill::core
