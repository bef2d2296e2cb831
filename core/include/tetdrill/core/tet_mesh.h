// SPDX-License-Identifier: AGPL-3.0-or-later
// The coarse (physical) tetrahedral mesh: roots of the erosion hierarchies (paper §2).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

namespace tetdrill::core {

/// A point or vector in millimetres, in the patient frame of the input (LPS for CT-derived meshes).
using Vec3 = std::array<double, 3>;

/// Sentinel for "no tetrahedron" (mesh boundary) in adjacency tables.
inline constexpr std::uint32_t kNoTet = 0xFFFFFFFFu;

/// Plain tetrahedral mesh. Units: millimetres; density in Hounsfield units (HU).
struct TetMesh {
  std::vector<double> points;                      ///< x0,y0,z0,x1,... in mm
  std::vector<std::array<std::uint32_t, 4>> tets;  ///< 4 vertex ids per tet
  std::vector<float> density;          ///< per-tet mean HU (side array); empty = unknown
  std::vector<std::int32_t> material;  ///< per-tet material id (side array); empty = 0

  [[nodiscard]] std::size_t numPoints() const { return points.size() / 3; }
  [[nodiscard]] std::size_t numTets() const { return tets.size(); }
  [[nodiscard]] Vec3 point(std::uint32_t i) const {
    return {points[3 * i], points[3 * i + 1], points[3 * i + 2]};
  }
};

/// One side of a face: tet t's face f (face f is opposite vertex f).
struct FaceRef {
  std::uint32_t tet = kNoTet;
  std::uint8_t face = 0;
};

/// Face adjacency of a TetMesh: for (tet, face) the neighbouring (tet, face) and the vertex
/// permutation that maps this face's 3 vertices (in order of the tet's vertex slots, face vertex
/// slot k = k-th vertex of the tet after skipping vertex `face`) onto the neighbour's face slots.
struct Adjacency {
  struct Entry {
    std::uint32_t tet = kNoTet;          ///< neighbour tet, kNoTet on the boundary
    std::uint8_t face = 0;               ///< neighbour's face index
    std::array<std::uint8_t, 3> perm{};  ///< our face slot k == neighbour face slot perm[k]
  };
  std::vector<std::array<Entry, 4>> faces;  ///< per tet, per face
  std::vector<FaceRef> boundary;            ///< boundary faces (no neighbour)
};

/// The paper's test object (§4): a cube of side `side` mm centred at the origin, split into 12 tets
/// by its centre vertex (each face into 2 triangles joined with the centre). Density 1000 HU.
TetMesh makeCube12(double side = 10.0);

/// Validates a mesh and makes every tet positively oriented (swaps two vertices where needed).
/// Throws tetdrill::InputError naming the problem: no tets, a vertex id out of range, NaN/inf
/// coordinates, a degenerate (zero-volume) tet, a face shared by more than two tets
/// (non-manifold), side arrays of the wrong length. `what` names the source (e.g. a file name).
void validateAndOrient(TetMesh& mesh, const char* what = "mesh");

/// Face adjacency (requires a validated mesh).
Adjacency buildAdjacency(const TetMesh& mesh);

/// Signed volume of the tet (a,b,c,d): positive when (b-a, c-a, d-a) is right-handed. mm^3.
double signedVolume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// Sum of tet volumes, mm^3.
double totalVolume(const TetMesh& mesh);

}  // namespace tetdrill::core
