// SPDX-License-Identifier: AGPL-3.0-or-later
// The burr rack of tetdrill-gui (issue 13): the catalogue's burrs (data/burrs, haptics/burr.h) as
// two rows of buttons, cutting and diamond, by diameter (1-6 mm). Choosing one sets the drill's
// burr (MainWindow: radius, and the removal parameters of the mouse and device drills). None
// chosen means a plain radius (the Burr radius box), as before the catalogue.
#pragma once
#include <QString>
#include <QWidget>

#include <vector>

#include "tetdrill/haptics/burr.h"

class QButtonGroup;
class QLabel;

namespace tetdrill::gui {

class BurrRack : public QWidget {
  Q_OBJECT

 public:
  explicit BurrRack(QWidget* parent = nullptr);

  /// Loads the catalogue (burrFolder(folder): "" searches as the CLI does) and builds the buttons.
  /// A catalogue that cannot be read leaves the rack empty, with the one-line reason shown, and
  /// is rethrown (InputError) for the caller to report.
  void loadCatalogue(const QString& folder = {});
  [[nodiscard]] const std::vector<haptics::Burr>& catalogue() const { return burrs_; }
  /// Chooses the burr "TYPE:MM" (InputError naming the known ones when it is not in the
  /// catalogue); "" chooses none. Emits burrChanged() when the choice changed and `notify`.
  void select(const QString& id, bool notify = true);
  /// The burr chosen, or nullptr.
  [[nodiscard]] const haptics::Burr* current() const;
  /// "cutting:4", "" for none.
  [[nodiscard]] QString currentId() const;
  /// "cutting 4 mm" (what the stats dock shows), "none (plain radius)" for none.
  [[nodiscard]] static QString describe(const haptics::Burr* burr);

 signals:
  /// The user (or select()) chose another burr; `id` "" for none.
  void burrChanged(const QString& id);

 private:
  void showCurrent();

  QButtonGroup* group_ = nullptr;
  QLabel* summary_ = nullptr;
  std::vector<haptics::Burr> burrs_;
  int current_ = -1;  // index into burrs_
};

}  // namespace tetdrill::gui
