// SPDX-License-Identifier: AGPL-3.0-or-later
// MainWindow's drill kit (issue 13): the burr rack in the Drill dock, the drill sound (View ▸
// Drill sound) and the foot pedal (Device ▸ Foot pedal).
//
// - A rack burr sets the radius and, for the device drill, everything haptics::applyBurr sets
//   (stiffness, specific energy, friction, the speed and load model). The mouse drill then cuts
//   with a budget, as a device does: kMousePressureN of pressure at the simulator's energy scale
//   (1 J per N s at full speed), scaled by the pedal, spent at the burr's specific energy, so a
//   diamond burr removes less per second than a cutting burr. With no burr chosen the mouse cuts
//   every sub-tet the burr touches, as before.
// - A burr change is recorded (core::RecordedBurr) at the step it takes effect.
// - The sound follows the device's live telemetry (rpm, |F|) or, for the mouse, a spin model
//   (haptics::stepSpin) commanded by the left button and the pedal.
#include <QAction>
#include <QActionGroup>
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QMenu>
#include <QSettings>
#include <QStatusBar>
#include <QTimer>

#include <algorithm>
#include <cmath>
#include <memory>

#include "tetdrill/core/error.h"
#include "tetdrill/gui/burr_rack.h"
#include "tetdrill/gui/device_drill.h"
#include "tetdrill/gui/drill_audio.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/stats_panel.h"
#include "tetdrill/haptics/pedal.h"
#include "window_support.h"

namespace tetdrill::gui {

namespace {

/// The mouse presses the burr with this force, N (a light surgical touch; haptics' erosion
/// threshold is 0.3 N).
constexpr double kMousePressureN = 1.5;
/// Energy rate per newton at full speed, J/(N s) (haptics ErosionDriveParams' default).
constexpr double kJoulesPerNewtonSecond = 1.0;
/// Energy carried between mouse cuts at most, J (ErosionDriveParams::maxStoredJ).
constexpr double kMaxStoredJ = 0.5;
/// The sound's refresh, ms.
constexpr int kSoundTickMs = 20;

}  // namespace

void MainWindow::buildBurrRack(QFormLayout* form) {
  rack_ = new BurrRack();
  try {
    rack_->loadCatalogue(options_.burrs);
  } catch (const std::exception& e) {
    // The rack says why; the drill keeps its plain radius.
    statusBar()->showMessage(tr("Burr rack: %1").arg(QString::fromLocal8Bit(e.what())), 8000);
  }
  form->addRow(rack_);
  connect(rack_, &BurrRack::burrChanged, this, &MainWindow::onBurrChanged);
  // A radius typed in: a plain radius, no longer the rack's burr.
  connect(burrRadius_, &QDoubleSpinBox::valueChanged, this, [this](double r) {
    if (rack_->current() != nullptr && std::abs(r - rack_->current()->radiusMm()) > 1e-9)
      rack_->select({});
  });
  // The stats dock is built after the tool dock.
  QTimer::singleShot(0, this,
                     [this] { stats_->setValue("burr", BurrRack::describe(rack_->current())); });
}

void MainWindow::onBurrChanged(const QString&) {
  const haptics::Burr* b = rack_->current();
  if (b != nullptr) {
    const QSignalBlocker block(burrRadius_);
    burrRadius_->setValue(b->radiusMm());
    if (drillAudio_ != nullptr) drillAudio_->setTimbre(b->sound);
  } else if (drillAudio_ != nullptr) {
    drillAudio_->setTimbre(haptics::DrillTimbre{});
  }
  mouseEnergyLeftJ_ = 0.0;
  if (stats_ != nullptr) stats_->setValue("burr", BurrRack::describe(b));
  recordBurrChange();
}

void MainWindow::setBurr(const QString& id) {
  if (deviceRunning()) throw InputError("burr: stop the device session first (Device > Stop)");
  rack_->select(id);
}

QString MainWindow::currentBurr() const {
  return rack_ != nullptr ? rack_->currentId() : QString();
}

void MainWindow::recordBurrChange() {
  const haptics::Burr* b = rack_ != nullptr ? rack_->current() : nullptr;
  const core::ErosionBudget defaults;
  core::RecordedBurr change;
  change.step = recording_.steps.size();
  change.id = b != nullptr ? b->id() : "";
  change.radiusMm = burrRadius_->value();
  change.specificEnergyJPerMm3 =
      b != nullptr ? b->specificEnergyJPerMm3 : defaults.specificEnergyJPerMm3;
  if (recording_.steps.empty() && recording_.burrs.empty()) {
    recording_.header.burr = change.id;  // the burr the recording starts with
    recording_.header.specificEnergyJPerMm3 = change.specificEnergyJPerMm3;
    return;
  }
  if (!recording_.burrs.empty() && recording_.burrs.back().step == change.step) {
    recording_.burrs.back() = change;  // changed again before any step: the last one counts
  } else {
    recording_.burrs.push_back(change);
  }
}

void MainWindow::showReplayBurr(std::size_t steps) {
  if (!replay_ || rack_ == nullptr) return;
  const std::string id = core::burrIdAtStep(*replay_, steps > 0 ? steps - 1 : 0);
  try {
    rack_->select(QString::fromStdString(id), false);
  } catch (const InputError&) {
    rack_->select({}, false);  // a burr this catalogue lacks: the steps still carry its radius
  }
  if (const haptics::Burr* b = rack_->current(); b != nullptr) {
    const QSignalBlocker block(burrRadius_);  // drilling on from here cuts with this burr
    burrRadius_->setValue(b->radiusMm());
  }
  if (stats_ != nullptr) {
    stats_->setValue("burr", id.empty() || rack_->current() != nullptr
                                 ? BurrRack::describe(rack_->current())
                                 : QString::fromStdString(id));
  }
}

bool MainWindow::mouseBurrBudget(core::ErosionBudget& budget) {
  const haptics::Burr* b = rack_ != nullptr ? rack_->current() : nullptr;
  const qint64 now = clock_.elapsed();
  const double dt = mouseCutMs_ < 0
                        ? 0.04
                        : std::clamp(static_cast<double>(now - mouseCutMs_) / 1000.0, 0.0, 0.1);
  mouseCutMs_ = now;
  if (b == nullptr) return false;
  budget.specificEnergyJPerMm3 = b->specificEnergyJPerMm3;
  budget.energyJ = std::min(kMaxStoredJ, mouseEnergyLeftJ_) +
                   kJoulesPerNewtonSecond * kMousePressureN * pedalLevel() * dt;
  return true;
}

// ---- sound ----

void MainWindow::buildSoundAction(QMenu* view) {
  drillAudio_ = new DrillAudio(this);
  // Said when the user turns it on; at start-up (the persisted setting) a missing output is
  // quietly no sound.
  auto quiet = std::make_shared<bool>(false);
  connect(drillAudio_, &DrillAudio::unavailable, this, [this, quiet](const QString& why) {
    if (!*quiet) statusBar()->showMessage(why, 8000);
  });
  soundAction_ = view->addAction(tr("Drill &sound"));
  soundAction_->setObjectName("drillSoundAction");
  soundAction_->setCheckable(true);
  soundAction_->setToolTip(tr("The drill's sound: pitch and loudness follow speed and load"));
  soundTimer_ = new QTimer(this);
  soundTimer_->setInterval(kSoundTickMs);
  connect(soundTimer_, &QTimer::timeout, this, &MainWindow::updateDrillSound);
  connect(soundAction_, &QAction::toggled, this, [this](bool on) {
    if (!options_.automation) QSettings().setValue("drillSound", on);
    setDrillSound(on);
  });
  const bool on = options_.sound.value_or(!options_.automation &&
                                          QSettings().value("drillSound", true).toBool());
  if (on) {
    QTimer::singleShot(0, this, [this, quiet, loud = options_.sound.has_value()] {
      *quiet = !loud;
      setDrillSound(true);
      *quiet = false;
    });
  }
}

void MainWindow::setDrillSound(bool on) {
  if (soundAction_->isChecked() != on) {
    const QSignalBlocker block(soundAction_);
    soundAction_->setChecked(on);
  }
  const bool playing = drillAudio_->setEnabled(on);
  if (on && !playing) {
    const QSignalBlocker block(soundAction_);
    soundAction_->setChecked(false);
  }
  if (playing) {
    soundTimer_->start();
  } else {
    soundTimer_->stop();
  }
}

void MainWindow::updateDrillSound() {
  if (deviceRunning()) {
    const haptics::LiveTelemetry& live = device_->telemetry();
    const double force = std::sqrt(detail::dot(live.forceN, live.forceN));
    // The drill model off (no rack burr, no pedal): full speed while the spin button is held.
    const haptics::SpinParams p;
    const double rpm = live.rpm > 0.0 ? live.rpm : (live.spinning ? p.maxRpm : 0.0);
    drillAudio_->setDrill(rpm, p.maxRpm, force, 3.0);
    mouseSpin_.rpm = rpm;
    return;
  }
  const haptics::SpinParams p;
  const bool cutting = stroking_ && spin_->isChecked();
  const double command = cutting ? pedalLevel() : 0.0;
  const haptics::Burr* b = rack_ != nullptr ? rack_->current() : nullptr;
  const double friction = b != nullptr ? b->friction : 0.3;
  const double pressure = cutting && lastStep_.removedVolumeMm3 > 0.0 ? kMousePressureN : 0.0;
  mouseSpin_ = haptics::stepSpin(p, mouseSpin_, command,
                                 haptics::loadTorqueNmm(friction, pressure, burrRadius_->value()),
                                 kSoundTickMs / 1000.0);
  drillAudio_->setDrill(mouseSpin_.rpm, p.maxRpm, pressure, 3.0);
}

// ---- foot pedal ----

void MainWindow::buildPedalMenu(QMenu* device) {
  pedalMenu_ = device->addMenu(tr("Foot &pedal"));
  pedalMenu_->setObjectName("pedalMenu");
  connect(pedalMenu_, &QMenu::aboutToShow, this, [this] {
    pedalMenu_->clear();
    auto* group = new QActionGroup(pedalMenu_);
    auto add = [&](const QString& text, const QString& spec) {
      QAction* a = pedalMenu_->addAction(text, this, [this, spec] {
        guarded(tr("Choose the foot pedal"), [&] { setPedal(spec); });
      });
      a->setCheckable(true);
      a->setChecked(spec == pedalSpec_);
      a->setData(spec);
      group->addAction(a);
    };
    add(tr("None (the spin button)"), QString());
    try {
      for (const haptics::PedalProfile& p :
           haptics::loadPedalProfiles(haptics::pedalProfileFolder(""))) {
        const QString id =
            QString("hid:%1:%2").arg(p.vid, 4, 16, QChar('0')).arg(p.pid, 4, 16, QChar('0'));
        add(QString::fromStdString(p.name) + " (" + id + ")", id);
      }
    } catch (const std::exception& e) {
      pedalMenu_->addAction(QString::fromLocal8Bit(e.what()))->setEnabled(false);
    }
  });
}

void MainWindow::setPedal(const QString& spec) {
  if (deviceRunning()) throw InputError("pedal: stop the device session first (Device > Stop)");
  std::shared_ptr<haptics::PedalSource> pedal;
  if (!spec.isEmpty() && spec != "none") {
    pedal = haptics::makePedal(spec.toStdString(), "");  // InputError: not connected, ...
    pedal->start();
  }
  if (pedal_) pedal_->stop();
  pedal_ = std::move(pedal);
  pedalSpec_ = pedal_ ? spec : QString();
  statusBar()->showMessage(
      pedal_ ? tr("Foot pedal: %1 drives the spin").arg(QString::fromStdString(pedal_->name()))
             : tr("No foot pedal: the spin button drives the spin"),
      5000);
}

double MainWindow::pedalLevel() const {
  if (!pedal_) return 1.0;
  return std::clamp(pedal_->level(clock_.elapsed() / 1000.0), 0.0, 1.0);
}

}  // namespace tetdrill::gui
