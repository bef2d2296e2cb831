// SPDX-License-Identifier: AGPL-3.0-or-later
// Session recordings (`.tdrec`, doc/03-formats.md): what a drilling run did, step by step, so that
// `tetdrill replay` reproduces the drilled mesh bit for bit and `tetdrill report` can measure the
// session afterwards. A documented line format (not HDF5): core stays library-free, a recording
// can be appended to one step at a time and read with a text editor, and a truncated file is
// detected by its missing `end` line. Units: mm, s, N, mm^3, J; frame: the mesh frame (patient
// LPS mm for meshes made from a CT).
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/core/tool_path.h"

namespace tetdrill::core {

/// The format's version (line 1: `TETDRILL-RECORDING 1`).
inline constexpr int kRecordingVersion = 1;
/// File extension of recordings.
inline constexpr const char* kRecordingExtension = ".tdrec";

/// How a recorded step eroded the mesh (what a replay calls).
enum class StepErosion : std::uint8_t {
  None = 0,       ///< not eroded (burr not spinning or not pressed): measured only
  Kinematic = 1,  ///< HierarchicalMesh::erode(burr)
  Budget = 2,     ///< HierarchicalMesh::erode(burr, budget) with budget.energyJ = energyJ
};

/// Everything a replay needs besides the steps, and what a report prints about the run.
struct RecordingHeader {
  std::string source;  ///< "gui", "drill" or "simulate"
  /// The mesh as given ("cube12" or a file; a relative path is tried from the working directory,
  /// then from the recording's folder) and its identity: root-tet count and volume (mm^3).
  std::string mesh;
  std::uint64_t meshRootTets = 0;
  double meshVolumeMm3 = 0.0;
  int dMax = 5;                 ///< ErosionParams::dMax
  double aMinMm2 = 0.0;         ///< ErosionParams::aMin
  double minFragmentMm3 = 0.0;  ///< chips below this were deleted after the last step (drill)
  double specificEnergyJPerMm3 = 0.05;  ///< ErosionBudget (steps with StepErosion::Budget)
  double minDensityHu = 100.0;          ///< ErosionBudget
  /// Time the run started (s, same clock as the steps' t_s): a step covers (previous t, t], the
  /// first one (startS, t]. Duration = last t - startS.
  double startS = 0.0;
  double burrRadiusMm = 0.0;
  /// The catalogue burr of the first step ("cutting:4", haptics/burr.h); "" none chosen (a
  /// plain radius). Later changes are RecordedBurr rows.
  std::string burr;
  bool forces = false;       ///< steps carry measured forces (simulate, gui); false: all zero
  double forceLimitN = 0.0;  ///< the run's force limit (0: none, e.g. drill)
  // Structures at risk, as the options were given (tetdrill drill --structures ...).
  std::string labelMap;  ///< empty: none
  std::string labelTable;
  std::vector<std::string> structureChoices;  ///< each "LABEL[=NAME]" (--structure)
  std::string boneLabels;                     ///< "25,26" (--bone-labels)
  double marginMm = 1.0;
  bool protect = false;  ///< sub-tets within the margins were undrillable (--protect)
  /// Keys this version does not know, kept in order (written back unchanged).
  std::vector<std::pair<std::string, std::string>> extra;
};

/// One erosion/collision step.
struct RecordedStep {
  double tS = 0.0;           ///< time since the start of the run, s (non-decreasing)
  Capsule burr{};            ///< swept burr of this step, mm, mesh frame
  Vec3 axis{0.0, 0.0, 1.0};  ///< unit tool axis, burr towards handle
  bool spinning = true;
  StepErosion erosion = StepErosion::Kinematic;
  double energyJ = 0.0;        ///< StepErosion::Budget: ErosionBudget::energyJ given to erode
  Vec3 forceN{};               ///< force commanded to the device at this step, N
  double removedMm3 = 0.0;     ///< volume this step removed
  double cumulativeMm3 = 0.0;  ///< removed so far, this step included (the writer sums)
};

/// A structure changed its warning level (StructureMonitor's WarningEvent, by name).
struct RecordedEvent {
  std::size_t step = 0;  ///< index of the step it happened at (written after that step)
  std::string structure;
  WarningLevel level = WarningLevel::Clear;
  WarningLevel previous = WarningLevel::Clear;
  double distanceMm = 0.0;
  Vec3 burrCentre{};
};

/// The burr was changed (the GUI's burr rack): from step `step` on, the steps are cut with it. A
/// `B` row written just before that step's row (or after the last step when no step followed).
struct RecordedBurr {
  std::size_t step = 0;  ///< index of the first step cut with this burr
  std::string id;        ///< "cutting:4"; "" a plain radius (no catalogue burr)
  double radiusMm = 1.0;
  /// ErosionBudget::specificEnergyJPerMm3 of this burr's StepErosion::Budget steps.
  double specificEnergyJPerMm3 = 0.05;
};

/// A whole recording.
struct Recording {
  RecordingHeader header;
  std::vector<RecordedStep> steps;
  std::vector<RecordedEvent> events;
  std::vector<RecordedBurr> burrs;  ///< burr changes, by step (none in older files)
  /// Volume deleted as loose fragments after the last step (HierarchicalMesh::fragments with
  /// header.minFragmentMm3); absent when the run did not delete fragments.
  bool hasFragments = false;
  double fragmentsRemovedMm3 = 0.0;
};

/// Appends a recording one step at a time (the GUI calls it from its own thread after each step,
/// never from the haptic loop). Writes to a temporary file beside `file`; close() finishes it with
/// the `end` line and renames it into place. Destroyed without close(): nothing is left behind.
class RecordingWriter {
 public:
  /// Throws InputError when the folder does not exist, the file cannot be created, or the header
  /// is unusable (unknown source, a value with a line break, a non-finite number).
  RecordingWriter(const std::filesystem::path& file, const RecordingHeader& header);
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;
  ~RecordingWriter();

  /// Appends a step (its cumulativeMm3 is ignored: the writer sums removedMm3). InputError on a
  /// non-finite number or time going backwards.
  void step(const RecordedStep& step);
  /// Appends an event of a step already written (event.step < steps()).
  void event(const RecordedEvent& event);
  /// Appends a burr change that takes effect at the next step (burr.step == steps()).
  void burr(const RecordedBurr& burr);
  /// Records the final fragment deletion (after the last step; at most once).
  void fragments(double removedMm3);
  /// Writes the `end` line, flushes and renames into place; InputError "FILE: cannot write".
  void close();

  [[nodiscard]] std::size_t steps() const { return steps_; }
  [[nodiscard]] double cumulativeMm3() const { return cumulative_; }
  [[nodiscard]] const std::filesystem::path& file() const;

 private:
  void checkOpen() const;
  struct Staged;
  std::unique_ptr<Staged> staged_;
  std::ofstream out_;
  std::size_t steps_ = 0;
  std::size_t events_ = 0;
  double cumulative_ = 0.0;
  double lastT_ = 0.0;
  bool fragments_ = false;
  bool closed_ = false;
};

/// Writes a whole recording atomically (RecordingWriter). Steps' cumulativeMm3 are recomputed.
void writeRecording(const std::filesystem::path& file, const Recording& recording);

/// Reads a recording. Throws InputError with one line "FILE:LINE: problem" on anything else: not a
/// recording, a newer version, a malformed or duplicate header key, a bad row, a step out of
/// order, an event of an unknown step, a cumulative volume that does not add up, or a truncated
/// file (no `end` line, or counts that disagree with it). Never crashes on garbage.
Recording readRecording(const std::filesystem::path& file);

/// The burr change in force at step `step` (the last one with .step <= step), or nullptr when
/// the step is cut with the header's burr.
const RecordedBurr* burrAtStep(const Recording& recording, std::size_t step);
/// The burr id at step `step`: burrAtStep()'s, else header.burr.
std::string burrIdAtStep(const Recording& recording, std::size_t step);
/// The specific energy of step `step`'s Budget erosion: burrAtStep()'s, else the header's.
double specificEnergyAtStep(const Recording& recording, std::size_t step);

/// "drill" etc. are the known sources; true for "gui", "drill", "simulate".
bool isRecordingSource(const std::string& source);

/// The time (s) at the end of each capsule of sweepCapsules(path, r, maxSegmentMm): capsule k of
/// n along segment i ends at t[i-1] + (k+1)/n (t[i] - t[i-1]); a single placement gives t[0].
std::vector<double> sweepCapsuleTimes(const std::vector<ToolPlacement>& path, double maxSegmentMm);

}  // namespace tetdrill::core
