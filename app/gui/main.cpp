// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill-gui: the desktop application. With arguments it also runs unattended (tests, demos,
// the README's run command): open INPUT, replay a drill path, export, screenshot, quit.
#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QFileInfo>
#include <QStyleFactory>
#include <QTimer>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "tetdrill/core/error.h"
#include "tetdrill/gui/main_window.h"
#include "tetdrill/gui/structure_watch.h"
#include "tetdrill/versions.h"

namespace {

using tetdrill::gui::MainWindow;

/// Exit codes as the CLI's: 2 bad input, 3 processing failure, 4 internal error.
int exitCodeFor(const std::exception& e) {
  if (dynamic_cast<const tetdrill::InputError*>(&e) != nullptr) return 2;
  if (dynamic_cast<const tetdrill::Error*>(&e) != nullptr) return 3;
  return 4;
}

void applyDarkPalette(QApplication& app) {
  app.setStyle(QStyleFactory::create("Fusion"));
  QPalette p;
  p.setColor(QPalette::Window, QColor(37, 40, 46));
  p.setColor(QPalette::WindowText, QColor(222, 226, 232));
  p.setColor(QPalette::Base, QColor(25, 27, 31));
  p.setColor(QPalette::AlternateBase, QColor(44, 47, 54));
  p.setColor(QPalette::Text, QColor(222, 226, 232));
  p.setColor(QPalette::Button, QColor(50, 54, 62));
  p.setColor(QPalette::ButtonText, QColor(222, 226, 232));
  p.setColor(QPalette::Highlight, QColor(64, 140, 200));
  p.setColor(QPalette::HighlightedText, Qt::white);
  p.setColor(QPalette::ToolTipBase, QColor(50, 54, 62));
  p.setColor(QPalette::ToolTipText, QColor(222, 226, 232));
  p.setColor(QPalette::Disabled, QPalette::Text, QColor(120, 124, 130));
  p.setColor(QPalette::Disabled, QPalette::ButtonText, QColor(120, 124, 130));
  app.setPalette(p);
}

}  // namespace

int main(int argc, char** argv) {
  // VTK draws into a native X11 window (../shared/PLATFORM.md trap 2): Qt must use xcb.
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "xcb");
  for (int i = 1; i < argc; ++i) {
    if (std::string_view(argv[i]) == "--version") {
      std::cout << "tetdrill-gui " << tetdrill::kVersion << "\n  VTK " << tetdrill::kVtkVersion
                << "\n  Qt " << tetdrill::kQtVersion << "\n  ITK " << tetdrill::kItkVersion
                << "\n  TetGen " << tetdrill::kTetGenVersion << "\n  hidapi "
                << tetdrill::kHidapiVersion << "\n";
      return 0;
    }
  }
  // The 3D view needs an X11 connection (xcb); without one Qt would abort with a long message.
  if (qgetenv("QT_QPA_PLATFORM") == "xcb" && qEnvironmentVariableIsEmpty("DISPLAY")) {
    std::cerr << "tetdrill-gui: error: no X display (DISPLAY is not set): run it on an X11 or "
                 "XWayland desktop, or under xvfb-run\n";
    return 2;
  }
  QApplication app(argc, argv);
  QApplication::setApplicationName("tetdrill-gui");
  QApplication::setOrganizationName("TetDrill");
  QApplication::setApplicationVersion(tetdrill::kVersion);
  applyDarkPalette(app);

  QCommandLineParser parser;
  parser.setApplicationDescription(
      "TetDrill: surgical bone drilling on tetrahedral meshes (desktop application).");
  parser.addHelpOption();
  parser.addPositionalArgument("input",
                               "cube12, a .vtu/.vtk mesh, a .vtp surface, a session, or "
                               "a CT (.nii/.nrrd/.mhd file or DICOM folder)",
                               "[INPUT]");
  const QCommandLineOption drill(
      "drill", "Replay a tool path CSV (t,x,y,z[,radius][,dx,dy,dz | qw,qx,qy,qz]).", "PATH.csv");
  const QCommandLineOption screenshot("screenshot", "Write a PNG of the main window.", "OUT.png");
  const QCommandLineOption exportOpt("export",
                                     "Write the drilled mesh (.vtu), surface (.vtp/.stl) or "
                                     "session (.tdsession); may be repeated.",
                                     "FILE");
  const QCommandLineOption quit("quit",
                                "Quit when the steps above are done (exit code 0, or 2/3 "
                                "on an error, which is printed instead of shown).");
  const QCommandLineOption huOffset("hu-offset", "Add to every CT voxel (-1024 for HU+1024 data).",
                                    "HU", "0");
  const QCommandLineOption lower("lower-hu", "Bone threshold, lower end (HU).", "HU");
  const QCommandLineOption upper("upper-hu", "Bone threshold, upper end (HU).", "HU");
  const QCommandLineOption radius("burr-radius", "Burr radius (mm).", "MM", "1.5");
  const QCommandLineOption dmax("dmax", "Deepest subdivision level d_max.", "N", "5");
  const QCommandLineOption threads(
      "threads",
      "Erosion threads, auto or 1..64 (auto: 2 with at least 4 hardware threads, else 1).", "N",
      "auto");
  const QCommandLineOption camera(
      "camera", "Camera preset: iso|front|back|left|right|top|bottom|microscope.", "NAME");
  const QCommandLineOption zoom("zoom",
                                "Microscope zoom step (4, 6, 10 or 16; implies --camera "
                                "microscope).",
                                "N");
  const QCommandLineOption stereo("stereo", "Stereo: off|anaglyph|side-by-side|crystal-eyes.",
                                  "MODE");
  const QCommandLineOption tab("tab", "Tab in front before the screenshot: 3d or ct.", "3d|ct");
  const QCommandLineOption size("size", "Main window size.", "WxH", "1280x800");
  const QCommandLineOption bench(
      "benchmark", "Drill N scripted steps across the view, print timings as JSON.", "N");
  const QCommandLineOption chunk(
      "chunk-roots", "Root tets per render chunk (0: automatic; for benchmarks).", "N", "0");
  const QCommandLineOption report("report", "Print the mesh counters as JSON at the end.");
  const QCommandLineOption device(
      "device",
      "Drill with a device through the haptics simulator after opening: virtual, "
      "scripted:PATH.csv (t,x,y,z[,dx,dy,dz][,buttons]), hid or hid:VID:PID.",
      "SPEC");
  const QCommandLineOption deviceSeconds(
      "device-seconds", "Length of the --device session (default: the script's; 5 s otherwise).",
      "S", "0");
  const QCommandLineOption replaySeek(
      "replay-seek",
      "With a recording (.tdrec) as INPUT: replay it to this time (s) or to 'end' before the "
      "steps that follow (--export, --screenshot, --report).",
      "S|end");
  const QCommandLineOption autosaveNow(
      "autosave-now",
      "Autosave once after the drilling steps, as the 60 s timer does (for scripted runs, which "
      "have no timer).");
  parser.addOptions({drill,      screenshot,  exportOpt, quit,   huOffset, lower,
                     upper,      radius,      dmax,      camera, zoom,     stereo,
                     size,       bench,       report,    chunk,  device,   deviceSeconds,
                     replaySeek, autosaveNow, threads});
  // Structures at risk beside the mesh: the option names of `tetdrill mesh/drill/simulate`.
  const QCommandLineOption structures(
      "structures",
      "Label map of structures at risk beside the CT (.seg.nrrd, .nrrd, .nii[.gz], "
      ".mha), LPS mm.",
      "LABELS");
  const QCommandLineOption labelTable(
      "label-table", "Names/colours by label (JSON, ITK-SNAP, Slicer colour table, TSV).", "T");
  const QCommandLineOption structure(
      "structure", "LABEL[=NAME]: only these structures (repeatable).", "LABEL[=NAME]");
  const QCommandLineOption boneLabels("bone-labels", "Labels that are bone, e.g. 32,33.", "L");
  const QCommandLineOption margin("margin", "Safety margin of every structure, mm.", "MM", "1.0");
  const QCommandLineOption audioCue("audio-cue", "Turn the audible structure warning on.");
  const QCommandLineOption sound("sound",
                                 "Play the drill sound (off by default with --quit/--screenshot).");
  const QCommandLineOption burr("burr", "Burr of the rack, TYPE:MM (cutting:1..6, diamond:1..6).",
                                "TYPE:MM");
  const QCommandLineOption burrs("burrs", "Burr catalogue folder (default: data/burrs).", "DIR");
  const QCommandLineOption pedal(
      "pedal", "Foot pedal for the spin: hid, hid:VID:PID or scripted:PATH.csv.", "SPEC");
  const QCommandLineOption exactFaces("exact-faces",
                                      "Show the exact sub-tet faces of cuts (default: smooth).");
  const QCommandLineOption protect(
      "protect", "Safe planning: sub-tets within a structure's margin cannot be drilled.");
  parser.addOptions(
      {structures, labelTable, structure, boneLabels, margin, audioCue, protect, exactFaces, tab});
  parser.addOptions({sound, burr, burrs, pedal});
  parser.addVersionOption();
  parser.process(app);

  tetdrill::gui::WindowOptions options;
  bool ok = true;
  auto number = [&](const QCommandLineOption& o, double& out) {
    bool good = false;
    const double v = parser.value(o).toDouble(&good);
    if (!good) {
      std::cerr << "tetdrill-gui: error: --" << o.names().first().toStdString() << ": '"
                << parser.value(o).toStdString() << "' is not a number\n";
      ok = false;
    }
    out = v;
  };
  number(huOffset, options.huOffset);
  number(radius, options.burrRadiusMm);
  double d = 5.0;
  number(dmax, d);
  options.dMax = static_cast<int>(d);
  if (parser.value(threads) != "auto") {
    double t = 0.0;
    number(threads, t);
    if (ok && !(t >= 1 && t <= 64 && t == std::floor(t))) {
      std::cerr << "tetdrill-gui: error: --threads: must be auto or an integer in 1..64\n";
      ok = false;
    }
    options.erosionThreads = static_cast<int>(t);
  }
  double chunkRoots = 0.0;
  number(chunk, chunkRoots);
  options.rootsPerChunk = static_cast<std::size_t>(std::max(0.0, chunkRoots));
  double deviceS = 0.0;
  number(deviceSeconds, deviceS);
  if (ok && !(deviceS >= 0.0 && deviceS <= 24 * 3600)) {
    std::cerr << "tetdrill-gui: error: --device-seconds: must be 0..86400\n";
    ok = false;
  }
  if (parser.isSet(lower)) {
    double v = 0.0;
    number(lower, v);
    options.lowerHu = v;
  }
  if (parser.isSet(upper)) {
    double v = 0.0;
    number(upper, v);
    options.upperHu = v;
  }
  int width = 1280, height = 800;
  {
    const QStringList wh = parser.value(size).split('x');
    bool a = false, b = false;
    if (wh.size() == 2) {
      width = wh[0].toInt(&a);
      height = wh[1].toInt(&b);
    }
    if (!a || !b || width < 320 || height < 240) {
      std::cerr << "tetdrill-gui: error: --size: '" << parser.value(size).toStdString()
                << "' is not WIDTHxHEIGHT (at least 320x240)\n";
      ok = false;
    }
  }
  if (!ok) return 2;
  const bool automation = parser.isSet(quit);
  options.automation = automation;
  if (parser.isSet(sound)) {
    options.sound = true;
  } else if (automation || parser.isSet(screenshot)) {
    options.sound = false;
  }
  options.burrs = parser.value(burrs);

  MainWindow window(options);
  window.resize(width, height);
  window.show();

  const QStringList inputs = parser.positionalArguments();
  int exitCode = 0;
  // Run the scripted steps once the window is on screen (the VTK view needs its X window).
  QTimer::singleShot(0, &window, [&] {
    try {
      if (!inputs.isEmpty()) window.openInput(inputs.first(), true);
      if (parser.isSet(structures) || parser.isSet(labelTable) || parser.isSet(structure) ||
          parser.isSet(boneLabels) || parser.isSet(margin)) {
        tetdrill::gui::StructureOptions so;
        so.labelMap = parser.value(structures);
        so.labelTable = parser.value(labelTable);
        so.structure = parser.values(structure);
        so.boneLabels = parser.value(boneLabels);
        so.margin = parser.value(margin);
        if (so.labelMap.isEmpty() && so.labelTable.isEmpty() && so.structure.isEmpty() &&
            so.boneLabels.isEmpty()) {
          throw tetdrill::InputError("--margin needs --structures LABELS");
        }
        window.loadStructures(so);
      }
      if (parser.isSet(exactFaces)) window.setExactFaces(true);
      if (parser.isSet(burr)) window.setBurr(parser.value(burr));
      if (parser.isSet(pedal)) window.setPedal(parser.value(pedal));
      if (parser.isSet(audioCue)) window.setAudioCue(true);
      if (parser.isSet(protect)) window.setProtect(true);
      if (parser.isSet(camera)) {
        window.setCameraPreset(parser.value(camera));
      }
      if (parser.isSet(zoom)) {
        window.setMicroscope(
            tetdrill::render::parseMicroscopeZoom(parser.value(zoom).toStdString(), "--zoom"));
      }
      if (parser.isSet(stereo)) window.setStereo(parser.value(stereo));
      if (parser.isSet(replaySeek)) window.seekReplay(parser.value(replaySeek));
      if (parser.isSet(drill)) window.replayDrillPath(parser.value(drill));
      if (parser.isSet(device)) window.runDeviceSession(parser.value(device), deviceS);
      if (parser.isSet(bench)) {
        bool good = false;
        const int n = parser.value(bench).toInt(&good);
        if (!good || n <= 0) throw tetdrill::InputError("--benchmark: expected a step count > 0");
        std::cout << window.runBenchmark(n).toStdString() << std::endl;
      }
      if (parser.isSet(autosaveNow)) window.autosaveNow();
      for (const QString& f : parser.values(exportOpt)) window.exportTo(f);
      if (parser.isSet(tab)) window.showTab(parser.value(tab));
      if (parser.isSet(screenshot)) window.saveWindowScreenshot(parser.value(screenshot));
      if (parser.isSet(report)) std::cout << window.statsJson().toStdString() << std::endl;
    } catch (const std::exception& e) {
      exitCode = exitCodeFor(e);
      window.showError(QObject::tr("Start-up"), e);
    }
    if (automation) QApplication::exit(exitCode);
  });
  const int rc = app.exec();
  return automation ? exitCode : rc;
}
