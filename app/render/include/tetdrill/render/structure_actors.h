// SPDX-License-Identifier: AGPL-3.0-or-later
// Structures at risk in the 3D view (issue 12 part 3): one semi-transparent actor per structure
// in its colour, depth-tested with the bone, plus a faint "ghost" of it drawn over the bone in an
// overlay renderer so that structures hidden inside the bone stay visible. The level of the
// burr's approach (core::WarningLevel) ramps a structure's colour and opacity.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/core/tet_mesh.h"

class vtkRenderer;

namespace tetdrill::render {

/// How a structure is drawn at a warning level (pure; no VTK).
struct StructureHighlight {
  std::array<double, 3> rgb{};       ///< colour of the depth-tested surface, 0..1
  double opacity = 0.0;              ///< of the depth-tested surface
  std::array<double, 3> ghostRgb{};  ///< colour of the copy drawn over the bone, 0..1
  double ghostOpacity = 0.0;         ///< of that copy
};

/// Warning colours the ramp blends towards: approaching amber, inside the margin orange, touching
/// red (0..1).
inline constexpr std::array<double, 3> kApproachingRgb{1.0, 0.80, 0.10};
inline constexpr std::array<double, 3> kInsideMarginRgb{1.0, 0.45, 0.0};
inline constexpr std::array<double, 3> kTouchingRgb{1.0, 0.0, 0.0};

/// The highlight of a structure of colour `rgb` (0..255) at `level`: Clear is the structure's own
/// colour at opacity 0.35 (ghost 0.12); each higher level blends further towards its warning colour
/// (Approaching 40 %, InsideMargin 70 %, Touching 100 %) and raises both opacities, so opacity
/// and warmth grow strictly with the level. The ghost takes the warning colour itself from
/// Approaching on (a yellow nerve blended towards amber would hardly change).
StructureHighlight structureHighlight(core::WarningLevel level,
                                      const std::array<std::uint8_t, 3>& rgb);

/// One structure's surface for display (LPS mm, as io::structureSurface gives it).
struct StructureSurface {
  std::string name;
  std::array<std::uint8_t, 3> rgb{128, 128, 128};
  core::SurfaceMesh surface;
};

/// The actors of the structures of one view. Not pickable (the burr picks the bone only).
class StructureActors {
 public:
  /// Adds nothing yet; `renderer` (the bone's, layer 0) must outlive this object. The overlay
  /// renderer (layer 1, sharing the bone renderer's camera) is owned here: add it to the same
  /// render window.
  explicit StructureActors(vtkRenderer* renderer);
  ~StructureActors();
  StructureActors(const StructureActors&) = delete;
  StructureActors& operator=(const StructureActors&) = delete;

  /// The overlay renderer of the ghosts (layer 1, not interactive, clears no colour).
  [[nodiscard]] vtkRenderer* overlay() const;

  /// Replaces the structures shown (all visible, level Clear).
  void setStructures(std::span<const StructureSurface> structures);
  /// Removes every structure.
  void clear();
  [[nodiscard]] std::size_t count() const;

  /// Shows or hides structure `i` (both its surface and its ghost).
  void setVisible(std::size_t i, bool visible);
  [[nodiscard]] bool visible(std::size_t i) const;
  /// Draws structure `i` as structureHighlight(level, its colour) does.
  void setLevel(std::size_t i, core::WarningLevel level);
  [[nodiscard]] core::WarningLevel level(std::size_t i) const;
  /// Triangles of structure `i`.
  [[nodiscard]] std::size_t triangleCount(std::size_t i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tetdrill::render
