// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/structure_dialog.h"

#include <QDialogButtonBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QPushButton>
#include <QSettings>

namespace tetdrill::gui {

namespace {

/// A line edit with a "Browse…" button that opens a file dialog.
QWidget* fileRow(QLineEdit* edit, const QString& title, const QString& filter, QWidget* parent) {
  auto* row = new QWidget(parent);
  auto* h = new QHBoxLayout(row);
  h->setContentsMargins(0, 0, 0, 0);
  h->addWidget(edit, 1);
  auto* browse = new QPushButton(QObject::tr("Browse…"), row);
  h->addWidget(browse);
  QObject::connect(browse, &QPushButton::clicked, row, [edit, title, filter, parent] {
    QSettings settings;
    const QString dir = edit->text().isEmpty()
                            ? settings.value("lastDir", QDir::homePath()).toString()
                            : QFileInfo(edit->text()).absolutePath();
    const QString file = QFileDialog::getOpenFileName(parent, title, dir, filter);
    if (file.isEmpty()) return;
    settings.setValue("lastDir", QFileInfo(file).absolutePath());
    edit->setText(file);
  });
  return row;
}

}  // namespace

StructureDialog::StructureDialog(QWidget* parent) : QDialog(parent) {
  setObjectName("structureDialog");
  setWindowTitle(tr("Load structures at risk"));
  auto* form = new QFormLayout(this);
  labelMap_ = new QLineEdit();
  labelMap_->setObjectName("labelMap");
  labelMap_->setPlaceholderText(tr("segmentation beside the CT"));
  form->addRow(tr("Label map:"),
               fileRow(labelMap_, tr("Label map"),
                       tr("Label maps (*.seg.nrrd *.nrrd *.nhdr *.nii *.nii.gz *.mha *.mhd);;"
                          "All files (*)"),
                       this));
  table_ = new QLineEdit();
  table_->setObjectName("labelTable");
  table_->setPlaceholderText(tr("optional: names and colours"));
  form->addRow(tr("Label table:"),
               fileRow(table_, tr("Label table"),
                       tr("Label tables (*.json *.txt *.ctbl *.tsv *.lut);;All files (*)"), this));
  choices_ = new QLineEdit();
  choices_->setObjectName("structureChoices");
  choices_->setPlaceholderText(tr("e.g. 79=spinal_cord, 52 (empty: every label)"));
  form->addRow(tr("Structures:"), choices_);
  bone_ = new QLineEdit();
  bone_->setObjectName("boneLabels");
  bone_->setPlaceholderText(tr("e.g. 32,33 (labels that are bone, not at risk)"));
  form->addRow(tr("Bone labels:"), bone_);
  margin_ = new QDoubleSpinBox();
  margin_->setObjectName("margin");
  margin_->setRange(0.1, 10.0);
  margin_->setSingleStep(0.25);
  margin_->setDecimals(2);
  margin_->setSuffix(" mm");
  margin_->setValue(1.0);
  form->addRow(tr("Margin:"), margin_);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  form->addRow(buttons);
  setMinimumWidth(520);
}

StructureOptions StructureDialog::options() const {
  StructureOptions o;
  o.labelMap = labelMap_->text().trimmed();
  o.labelTable = table_->text().trimmed();
  for (const QString& s : choices_->text().split(',', Qt::SkipEmptyParts)) {
    if (!s.trimmed().isEmpty()) o.structure << s.trimmed();
  }
  o.boneLabels = bone_->text().remove(' ');
  o.margin = QString::number(margin_->value(), 'f', 2);
  return o;
}

}  // namespace tetdrill::gui
