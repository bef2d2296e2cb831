// SPDX-License-Identifier: AGPL-3.0-or-later
// The main window of tetdrill-gui: the 3D drill view in the centre, the CT workflow (slices,
// threshold, mesh) in a second tab, tool and stats docks, file actions, undo and sessions.
// Implemented in main_window.cpp (construction), mouse_drill.cpp, file_actions.cpp,
// device_menu.cpp and automation.cpp. No VTK here: the surface is picked by render::SurfacePicker
// and only vtk_view.cpp (the native window widget) touches VTK in the GUI.
#pragma once
#include <QElapsedTimer>
#include <QMainWindow>
#include <QPointF>

#include <functional>
#include <memory>
#include <optional>
#include <span>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/recording.h"
#include "tetdrill/haptics/simulator.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/drill_workspace.h"
#include "tetdrill/render/stereo.h"

class QAction;
class QCheckBox;
class QDockWidget;
class QDoubleSpinBox;
class QFormLayout;
class QLabel;
class QMenu;
class QSpinBox;
class QTabWidget;
class QTimer;

namespace tetdrill::render {
class SurfacePicker;
}

namespace tetdrill::gui {

class AudioCue;
class BurrRack;
class CtPanel;
class DrillAudio;
class DeviceDrill;
class ReplayPanel;
class StatsPanel;
class StructureWatch;
class StructuresPanel;
class VtkView;
struct StructureOptions;

/// Start-up options given on the command line.
struct WindowOptions {
  double huOffset = 0.0;          ///< added to CT voxels (-1024 for data stored as HU+1024)
  std::optional<double> lowerHu;  ///< CT bone threshold (default: io's SegmentationParams)
  std::optional<double> upperHu;
  double burrRadiusMm = 1.5;
  int dMax = 5;
  /// Erosion threads of every mesh shown (mouse and device drilling; 0: core::autoErosionThreads).
  int erosionThreads = 0;
  std::size_t rootsPerChunk = 0;  ///< BoneScene chunking (0: automatic)
  bool automation = false;        ///< errors go to stderr (no dialogs), no autosave
  /// The drill sound at start: unset, the persisted View ▸ Drill sound setting, but off in
  /// automation (tests, --quit); --sound sets it.
  std::optional<bool> sound;
  QString burrs;  ///< burr catalogue folder ("" searches as the CLI does)
};

/// Main window. Public methods throw tetdrill::Error; the action handlers catch and show it.
class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(const WindowOptions& options, QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Opens cube12, a .vtu/.vtk mesh, a .vtp surface, a session, or a CT (file or DICOM folder).
  /// A CT is shown in the CT tab; with `meshNow` it is also segmented and meshed with the
  /// current settings before returning (automation).
  void openInput(const QString& input, bool meshNow);
  /// Replays a tool path CSV (t,x,y,z[,radius]) as one stroke (core::sweepCapsules).
  void replayDrillPath(const QString& csvFile);
  /// Writes the remaining mesh (.vtu), the surface (.vtp/.stl), a session, the session recording
  /// (.tdrec) or a PNG of the window.
  void exportTo(const QString& file);
  /// Writes the recording of every step since the mesh was shown or reset (.tdrec,
  /// core/recording.h). A mesh that is not a .vtu/.vtk file (a meshed CT) is written beside it as
  /// NAME-mesh.vtu, which the recording names. InputError when the mesh came already drilled.
  void saveRecording(const QString& file);
  /// Opens a recording: its mesh, undrilled, and the replay dock at its start.
  void openRecording(const QString& file);
  /// Moves the replay to a time in seconds or to "end" (automation: --replay-seek).
  void seekReplay(const QString& where);
  /// True while a recording is open in the replay dock.
  [[nodiscard]] bool replaying() const;
  /// Writes the autosave session (AppDataLocation/autosave.tdsession, atomically) now if the mesh
  /// changed since the last save; returns its path, or "" when there was nothing to save. The
  /// 60 s timer calls it (errors then go to the status bar); automation: --autosave-now.
  QString autosaveNow();
  /// Writes a PNG of the whole main window as X shows it (the native VTK view included).
  void saveWindowScreenshot(const QString& file);
  /// Runs a scripted stroke over the surface and returns timings as JSON (--benchmark).
  QString runBenchmark(int steps);
  /// Counters of the current mesh as one JSON line (--report).
  [[nodiscard]] QString statsJson() const;
  /// Renders the 3D view now.
  void renderView();
  /// The mouse drill's shaft axis (burr -> handle, mesh frame) over a surface with outward normal
  /// `normal`: the default handpiece pose, tilted by Shift+wheel / Ctrl+Shift+wheel (README
  /// "6-DoF handpiece and shaft contact").
  [[nodiscard]] core::Vec3 mouseDrillAxis(const core::Vec3& normal) const {
    return handleAxis(normal);
  }
  /// The surface point (mm) and normal under a position of the 3D view (widget pixels), picked
  /// as the mouse drill picks it (the eye's half in side-by-side stereo). False over nothing.
  bool pickInView(QPointF widgetPos, core::Vec3& point, core::Vec3& normal);
  /// Tilts the mouse drill's handpiece by `steps` wheel notches (kTiltStepDeg each, clamped to
  /// +-kMaxTiltDeg): towards/away from the viewer, or sideways.
  void tiltMouseDrill(double steps, bool sideways);
  [[nodiscard]] double mouseDrillTiltDeg(bool sideways) const {
    return sideways ? tiltSideDeg_ : tiltForwardDeg_;
  }
  /// True once a mesh or surface is shown.
  [[nodiscard]] bool hasScene() const;
  /// Shows an error: a dialog (or stderr in automation mode).
  void showError(const QString& what, const std::exception& e);
  /// Sets the camera preset by name (iso, front, ...).
  void setCameraPreset(const QString& name);
  /// View ▸ Microscope (--camera microscope, --zoom): the operating microscope at a zoom step
  /// (4, 6, 10, 16; InputError otherwise), focused on the surface point under the mouse, else
  /// the drill, else where it looked (microscope_menu.cpp).
  void setMicroscope(double zoom);
  /// View ▸ Stereo (--stereo): off, anaglyph, side-by-side, crystal-eyes (InputError when the
  /// display has no stereo visual).
  void setStereo(const QString& mode);
  /// Bring a tab to the front: "3d" (the drill view) or "ct" (CT & segmentation).
  void showTab(const QString& name);
  /// Starts drilling with a device ("virtual", "scripted:PATH.csv", "hid", "hid:VID:PID") through
  /// the haptics Simulator; `seconds` 0: a script's length, else until stopDevice(). Throws
  /// InputError for a bad spec or a missing device.
  void startDevice(const QString& spec, double seconds = 0.0);
  /// Ends the device session (the mesh comes back as one undoable stroke); nothing if none runs.
  void stopDevice();
  /// Automation (--device): startDevice(), waits for the end (a script's, or `seconds`; 5 s for
  /// unbounded devices when 0), stops; rethrows an error of the session.
  void runDeviceSession(const QString& spec, double seconds);
  /// Loads structures at risk from a label map beside the mesh (--structures ...; File > Load
  /// structures…): shown in the view and the Structures dock, measured at every drilling step.
  /// Throws InputError as the CLI's options do.
  void loadStructures(const StructureOptions& options);
  /// Turns the audible structure warning on or off (View menu); with no audio output it stays
  /// off and the status bar says so once.
  void setAudioCue(bool on);
  /// Safe planning (View ▸ Protect structures, --protect): sub-tets within a structure's margin
  /// become undrillable. InputError when no structures are loaded.
  void setProtect(bool on);
  /// View ▸ Exact sub-tet faces (--exact-faces): shows the exact faces of cuts instead of the
  /// true, smooth cut surface (the default, core/smooth_surface.h).
  void setExactFaces(bool on);
  /// Chooses the burr of the rack ("cutting:4"; "" none: a plain radius), as clicking it does:
  /// the radius, and the removal parameters of the mouse and device drills; recorded with the
  /// session from the next step. InputError for a burr not in the catalogue; refused while a
  /// device session runs.
  void setBurr(const QString& id);
  /// The burr chosen ("" none).
  [[nodiscard]] QString currentBurr() const;
  /// View ▸ Drill sound (persisted; --sound): with no audio output it stays off and the status
  /// bar says so once.
  void setDrillSound(bool on);
  [[nodiscard]] DrillAudio* drillAudio() const { return drillAudio_; }
  /// Device ▸ Foot pedal: "" none (the spin button), "hid", "hid:VID:PID" or "scripted:PATH.csv"
  /// (haptics::makePedal). InputError when it is not connected (the pedal stays as it was).
  void setPedal(const QString& spec);
  /// The pedal chosen ("" none) and its level now, 0..1 (1 without a pedal).
  [[nodiscard]] QString pedalSpec() const { return pedalSpec_; }
  [[nodiscard]] double pedalLevel() const;

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  // main_window.cpp
  void buildActions();
  void buildDocks();
  void showMesh(core::HierarchicalMesh mesh, const QString& source,
                std::span<const core::Capsule> erodedCapsules = {});
  void showSurface(const QString& source);
  void updateTitle();
  void updateStats();
  void guarded(const QString& what, const std::function<void()>& action);
  void undoStroke();
  void resetMesh();
  void applyDMax();
  // mouse_drill.cpp
  void onHover(QPointF display, bool left);
  void onLeftPressed(QPointF display);
  void onLeftReleased(QPointF display);
  void drillTick();
  bool pickSurface(QPointF display, core::Vec3& point, core::Vec3& normal);
  void refreshPickList();
  void placeDrill(const core::Vec3& point, const core::Vec3& normal, bool drilling);
  void drillTo(const core::Vec3& center, const core::Vec3& axis);
  [[nodiscard]] core::Vec3 handleAxis(const core::Vec3& normal) const;
  // session_recording.cpp
  void restartRecording(bool undrilled);
  [[nodiscard]] bool meshIsItsRoots() const;
  void beginRecordedStroke();
  void dropUndoneSteps();
  [[nodiscard]] double recordingTimeS() const;
  /// `budgetJ` >= 0: the step eroded with a budget of that energy (a rack burr), else
  /// kinematically.
  void recordStep(const core::Capsule& burr, const core::Vec3& axis, bool spinning,
                  double removedMm3, double timeS, double budgetJ = -1.0);
  void recordDeviceSteps(const std::vector<haptics::CollisionStepInfo>& steps, double startS,
                         double forceLimitN, const core::ErosionBudget& budget);
  void recordStructures(core::Recording& rec) const;
  void applyReplaySteps(std::size_t steps);
  void endReplay();
  // file_actions.cpp
  void addRecent(const QString& file);
  void rebuildRecentMenu();
  void autosave();
  void openDialog();
  void openRecordingDialog();
  void exportDialog(const QString& filter, const QString& suffix);
  // device_menu.cpp
  void buildDeviceMenu();
  [[nodiscard]] bool deviceRunning() const;
  void onDeviceTelemetry(const haptics::LiveTelemetry& live);
  void onDeviceFinished(const QString& error);
  void moveVirtualDevice(QPointF display, bool cutting);
  // microscope_menu.cpp
  void buildMicroscopeMenu(QMenu* viewMenu);
  [[nodiscard]] core::Vec3 microscopeFocus();
  void leaveMicroscope();
  /// A plain wheel in the microscope: `steps` notches step the zoom (whole notches, the rest
  /// kept for the next turn); the focus and the working distance stay.
  void wheelMicroscope(double steps);
  void updateMicroscopeStatus();
  // drill_kit.cpp: burr rack, drill sound, foot pedal
  void buildBurrRack(QFormLayout* form);
  void buildSoundAction(QMenu* view);
  void buildPedalMenu(QMenu* device);
  void onBurrChanged(const QString& id);
  void recordBurrChange();
  void showReplayBurr(std::size_t steps);
  /// The budget of a mouse cut with the chosen burr (false: none chosen, cut kinematically).
  bool mouseBurrBudget(core::ErosionBudget& budget);
  void updateDrillSound();
  // structure_actions.cpp
  void buildStructures();
  void buildStructureActions(QMenu* file, QMenu* view, QAction* before);
  void structuresDialog();
  void observeStructures(const core::Capsule& burr);
  void showStructuresAt(const core::Vec3& centre);
  void drainDeviceBurrSteps();
  [[nodiscard]] QString structuresJson() const;

  WindowOptions options_;
  VtkView* view_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  CtPanel* ctPanel_ = nullptr;
  StatsPanel* stats_ = nullptr;
  QDoubleSpinBox* burrRadius_ = nullptr;
  QCheckBox* spin_ = nullptr;
  QSpinBox* dMax_ = nullptr;
  QAction* navigate_ = nullptr;
  QAction* exactFaces_ = nullptr;
  QAction* undo_ = nullptr;
  QMenu* recentMenu_ = nullptr;
  QLabel* statusMesh_ = nullptr;
  QTimer* drillTimer_ = nullptr;
  QTimer* statsTimer_ = nullptr;
  QTimer* autosaveTimer_ = nullptr;

  render::BoneScene scene_;
  std::unique_ptr<render::DrillWorkspace> workspace_;
  bool surfaceOnly_ = false;
  QString source_;
  bool modified_ = false;
  std::unique_ptr<render::SurfacePicker> picker_;

  // Drilling state of the current stroke.
  bool stroking_ = false;
  QPointF lastDisplay_;
  std::optional<core::Vec3> lastCenter_;
  double spinAngle_ = 0.0;
  double tiltForwardDeg_ = 0.0;  ///< mouse drill: about the view's horizontal axis
  double tiltSideDeg_ = 0.0;     ///< mouse drill: about the view direction
  render::StepTiming lastStep_;
  double lastFrameMs_ = 0.0;
  QElapsedTimer clock_;

  // Device sessions (device_drill.h).
  DeviceDrill* device_ = nullptr;
  QAction* stopDevice_ = nullptr;
  QMenu* hidMenu_ = nullptr;
  bool deviceLeftDown_ = false;
  std::uint64_t renders_ = 0;  ///< frames rendered (the render rate of the loop plot)
  std::uint64_t rendersAtSample_ = 0;
  qint64 msAtSample_ = 0;
  double removedAtDeviceStart_ = 0.0;

  // Structures at risk (structure_actions.cpp).
  std::unique_ptr<StructureWatch> structures_;
  StructuresPanel* structuresPanel_ = nullptr;
  AudioCue* cue_ = nullptr;
  QAction* cueAction_ = nullptr;
  QAction* protectAction_ = nullptr;
  bool protectChangedWhileRecording_ = false;  ///< see saveRecording()
  QLabel* statusStructure_ = nullptr;
  std::unique_ptr<StructureOptions> structureOptions_;  ///< as loaded (for recordings)
  double recordingAtDeviceStartS_ = 0.0;

  // Microscope and stereo (microscope_menu.cpp).
  bool microscopeOn_ = false;
  double microscopeZoom_ = render::kMicroscopeDefaultZoom;
  double zoomWheelNotches_ = 0.0;  ///< a turn of less than one notch, kept for the next
  render::StereoMode stereo_ = render::StereoMode::kOff;
  std::vector<QAction*> microscopeZooms_;
  std::vector<QAction*> stereoModes_;
  QLabel* statusScope_ = nullptr;
  // Burr rack, drill sound and foot pedal (drill_kit.cpp).
  BurrRack* rack_ = nullptr;
  DrillAudio* drillAudio_ = nullptr;
  QAction* soundAction_ = nullptr;
  QTimer* soundTimer_ = nullptr;
  QMenu* pedalMenu_ = nullptr;
  QString pedalSpec_;
  std::shared_ptr<haptics::PedalSource> pedal_;
  haptics::SpinState mouseSpin_{};
  double mouseEnergyLeftJ_ = 0.0;
  qint64 mouseCutMs_ = -1;  ///< clock_ time of the last mouse cut (its energy is per time)

  // Session recording and replay (session_recording.cpp).
  core::Recording recording_;              ///< the steps since the mesh was shown or reset
  bool recordable_ = true;                 ///< false: the mesh came already drilled (a session)
  double recordStartS_ = 0.0;              ///< clock_ time of the recording's t = 0, s
  std::vector<std::size_t> strokeStarts_;  ///< recording_.steps.size() at each undoable stroke
  std::optional<core::Recording> replay_;  ///< the recording open in the replay dock
  std::size_t replayApplied_ = 0;          ///< its steps applied to the mesh
  ReplayPanel* replayPanel_ = nullptr;
  QDockWidget* replayDock_ = nullptr;
};

}  // namespace tetdrill::gui
