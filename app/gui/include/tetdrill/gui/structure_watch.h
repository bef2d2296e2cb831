// SPDX-License-Identifier: AGPL-3.0-or-later
// Structures at risk in tetdrill-gui (issue 12 part 3): loading a label map beside the mesh
// (the CLI's option names), measuring every drilling step against the structures
// (core::StructureMonitor), and what the window shows of it (highlight, status text, report).
// The actors are render::StructureActors; the list is StructuresPanel; the sound is AudioCue.
#pragma once
#include <QString>
#include <QStringList>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/io/structures.h"
#include "tetdrill/render/structure_actors.h"

class vtkRenderer;

namespace tetdrill::gui {

/// The structure options as typed (command line or the Load structures dialog).
struct StructureOptions {
  QString labelMap;        ///< --structures
  QString labelTable;      ///< --label-table ("" none)
  QStringList structure;   ///< --structure LABEL[=NAME], repeatable
  QString boneLabels;      ///< --bone-labels 25,26 ("" none)
  QString margin = "1.0";  ///< --margin, mm
};

/// Checks the options as the CLI does (files exist, labels and the margin parse). Throws
/// InputError naming the option ("--structures: 'x' not found").
io::StructureInputs parseStructureOptions(const StructureOptions& options);

/// Structures loaded from a label map: distance fields (for the monitor) and surfaces (display).
struct StructureSet {
  std::vector<core::Structure> structures;
  std::vector<render::StructureSurface> surfaces;  ///< same order
  std::vector<std::string> notes;                  ///< what loading/resampling did
  std::string file;                                ///< the label map
};

/// Loads the label map once: chooses the structures (names from the file, the table or the
/// choices), builds each non-bone structure's signed distance field and its closed smoothed
/// surface (about `trianglesPerStructure`). Throws InputError as io does.
StructureSet loadStructureSet(const io::StructureInputs& inputs, int trianglesPerStructure = 12000);

/// The structure the burr is nearest to in warning terms, at one burr position.
struct StructureReading {
  int structure = -1;  ///< index, -1 when there are no structures
  double distanceMm = 0.0;
  core::WarningLevel level = core::WarningLevel::Clear;
};

/// The most severe reading: highest level, then smallest distance (-1 for an empty list).
StructureReading mostSevere(const std::vector<core::Structure>& structures,
                            const std::vector<core::BurrDistance>& distances);

/// "Approaching", "Inside margin", "Touching" or "Clear" (for the panel and the status bar).
QString levelLabel(core::WarningLevel level);

/// The status-bar line: "spinal_cord 0.80 mm — inside margin" (distance to 2 decimals).
QString warningText(const QString& name, double distanceMm, core::WarningLevel level);

/// Structures of the open mesh: the actors in the view and a monitor that records every drilling
/// step (closest approaches, warning events). GUI thread only; the haptic loop gets shared().
class StructureWatch {
 public:
  /// `boneRenderer` is the BoneScene's renderer; add overlay() to the same render window.
  explicit StructureWatch(vtkRenderer* boneRenderer);
  ~StructureWatch();

  [[nodiscard]] vtkRenderer* overlay() const;
  render::StructureActors& actors() { return actors_; }

  /// Shows `set` (replaces the structures, forgets the record).
  void load(StructureSet set);
  void clear();
  [[nodiscard]] bool empty() const { return !monitor_; }
  [[nodiscard]] const std::vector<core::Structure>& structures() const;
  /// The structures for another thread (the haptic loop's virtual fixture); null when empty.
  [[nodiscard]] std::shared_ptr<const core::StructureMonitor> shared() const { return shared_; }

  /// One drilling step: recorded (closest approach, events), highlights updated. Returns the
  /// reading at the burr's end position.
  StructureReading observe(const core::Capsule& burr);
  /// The burr resting or hovering at `burr` (not drilling): highlights and distances only.
  StructureReading show(const core::Capsule& burr);
  /// Distances of the last observe()/show() (one per structure; +inf before the first).
  [[nodiscard]] const std::vector<core::BurrDistance>& distances() const { return distances_; }
  [[nodiscard]] const StructureReading& last() const { return last_; }
  /// Steps recorded since load().
  [[nodiscard]] std::size_t steps() const { return steps_; }
  /// Level sequence of the most severe reading, one entry per change (the report's
  /// `level_sequence`).
  [[nodiscard]] const std::vector<core::WarningLevel>& levelSequence() const { return sequence_; }

  /// The record as JSON (the body of --report's "structures" object): frame, per structure the
  /// closest approach, the ordered warning events and the level sequence.
  [[nodiscard]] QString json() const;

 private:
  StructureReading measureEnd(const core::Capsule& burr);

  render::StructureActors actors_;
  std::optional<core::StructureMonitor> monitor_;
  std::shared_ptr<const core::StructureMonitor> shared_;
  std::vector<core::BurrDistance> distances_;
  std::vector<core::WarningLevel> sequence_;
  StructureReading last_;
  std::size_t steps_ = 0;
  std::string file_;
};

}  // namespace tetdrill::gui
