// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/burr_rack.h"

#include <QAbstractButton>
#include <QButtonGroup>
#include <QGridLayout>
#include <QLabel>
#include <QToolButton>

#include <algorithm>
#include <cmath>

#include "tetdrill/core/error.h"

namespace tetdrill::gui {

namespace {

QString diameterText(double mm) { return QString::number(mm, 'g', 4); }

}  // namespace

BurrRack::BurrRack(QWidget* parent) : QWidget(parent) {
  setObjectName("burrRack");
  // The chosen burr stands out in every style (some draw a checked tool button like the others).
  setStyleSheet(
      "QToolButton:checked { background: palette(highlight); color: "
      "palette(highlighted-text); font-weight: bold; }");
  group_ = new QButtonGroup(this);
  group_->setExclusive(false);  // a second click on the chosen burr chooses none
  connect(group_, &QButtonGroup::idClicked, this, [this](int id) {
    select(id == current_ ? QString() : QString::fromStdString(burrs_[id].id()));
  });
}

void BurrRack::loadCatalogue(const QString& folder) {
  for (QAbstractButton* b : group_->buttons()) {
    group_->removeButton(b);
    delete b;
  }
  delete layout();
  qDeleteAll(findChildren<QWidget*>(Qt::FindDirectChildrenOnly));
  summary_ = nullptr;
  burrs_.clear();
  current_ = -1;
  auto* grid = new QGridLayout(this);
  grid->setContentsMargins(0, 0, 0, 0);
  grid->setHorizontalSpacing(2);
  grid->setVerticalSpacing(2);
  summary_ = new QLabel();
  summary_->setObjectName("burrRackSummary");
  // Never widens the dock (and with it moves the 3D view) when the burr changes.
  summary_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  try {
    burrs_ = haptics::loadBurrCatalogue(haptics::burrFolder(folder.toStdString()));
  } catch (const std::exception& e) {
    summary_->setText(tr("No burr catalogue: %1").arg(QString::fromLocal8Bit(e.what())));
    summary_->setWordWrap(true);
    grid->addWidget(summary_, 0, 0);
    throw;
  }
  // One row per type, one column per diameter (the catalogue's, in order of size).
  std::vector<double> diameters;
  for (const haptics::Burr& b : burrs_) {
    if (std::find(diameters.begin(), diameters.end(), b.diameterMm) == diameters.end())
      diameters.push_back(b.diameterMm);
  }
  std::sort(diameters.begin(), diameters.end());
  const haptics::BurrType types[] = {haptics::BurrType::kCutting, haptics::BurrType::kDiamond};
  for (int row = 0; row < 2; ++row) {
    auto* name = new QLabel(row == 0 ? tr("Cutting") : tr("Diamond"));
    grid->addWidget(name, row, 0);
    for (std::size_t i = 0; i < burrs_.size(); ++i) {
      const haptics::Burr& b = burrs_[i];
      if (b.type != types[row]) continue;
      const auto col = static_cast<int>(
          std::find(diameters.begin(), diameters.end(), b.diameterMm) - diameters.begin());
      auto* button = new QToolButton();
      button->setObjectName(QString("burr-%1").arg(QString::fromStdString(b.id())));
      button->setText(diameterText(b.diameterMm));
      button->setCheckable(true);
      button->setAutoRaise(false);
      button->setMinimumWidth(28);
      button->setToolTip(
          tr("%1 burr, %2 mm: %3 J/mm³ at 1000 HU, friction %4, stiffness %5 N/mm")
              .arg(row == 0 ? tr("Cutting") : tr("Diamond"), diameterText(b.diameterMm))
              .arg(b.specificEnergyJPerMm3)
              .arg(b.friction)
              .arg(b.stiffnessNPerMm));
      group_->addButton(button, static_cast<int>(i));
      grid->addWidget(button, row, 1 + col);
    }
  }
  grid->addWidget(new QLabel(tr("mm")), 0, 1 + static_cast<int>(diameters.size()));
  grid->addWidget(summary_, 2, 0, 1, 2 + static_cast<int>(diameters.size()));
  // The burr chosen is the checked button and the Statistics dock's "Burr" row; a third line here
  // pushed a device session's docks past a 1000 px screen (the status bar was cut off).
  summary_->setVisible(false);
  grid->setColumnStretch(2 + static_cast<int>(diameters.size()), 1);
  showCurrent();
}

const haptics::Burr* BurrRack::current() const {
  return current_ >= 0 ? &burrs_[static_cast<std::size_t>(current_)] : nullptr;
}

QString BurrRack::currentId() const {
  return current_ >= 0 ? QString::fromStdString(burrs_[static_cast<std::size_t>(current_)].id())
                       : QString();
}

QString BurrRack::describe(const haptics::Burr* burr) {
  if (burr == nullptr) return tr("none (plain radius)");
  return tr("%1 %2 mm").arg(haptics::burrTypeName(burr->type), diameterText(burr->diameterMm));
}

void BurrRack::select(const QString& id, bool notify) {
  int index = -1;
  if (!id.isEmpty()) {
    const haptics::Burr& b = haptics::findBurr(burrs_, id.toStdString());  // InputError
    index = static_cast<int>(&b - burrs_.data());
  }
  const bool changed = index != current_;
  current_ = index;
  showCurrent();
  if (changed && notify) emit burrChanged(currentId());
}

void BurrRack::showCurrent() {
  for (QAbstractButton* b : group_->buttons()) {
    const QSignalBlocker block(b);
    b->setChecked(group_->id(b) == current_);
  }
  if (summary_ != nullptr) summary_->setText(tr("Burr: %1").arg(describe(current())));
}

}  // namespace tetdrill::gui
