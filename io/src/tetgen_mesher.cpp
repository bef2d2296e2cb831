// SPDX-License-Identifier: AGPL-3.0-or-later
// The only file that talks to TetGen: builds the PLC, runs libtet, turns its exit codes into our
// errors (tetgen.h: 1 out of memory, 2 internal error, 3 self-intersection, 4 small feature,
// 5 close facets, 10 input error).
#include <tetgen.h>

#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <sstream>
#include <string>

#include "tet_subset.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/io/cancel.h"

#if defined(__SANITIZE_THREAD__)
// ThreadSanitizer kills children forked from a multithreaded process by default; the TetGen
// child only runs TetGen and writes to its memory files, so let it live.
extern "C" const char* __tsan_default_options() { return "die_after_fork=0"; }
#endif

namespace tetdrill::io {
namespace {

std::string tetgenReason(int code) {
  switch (code) {
    case 1:
      return "TetGen ran out of memory";
    case 2:
      return "TetGen hit an internal error";
    case 3:
      return "TetGen found a self-intersection of the surface";
    case 4:
      return "TetGen found a very small input feature (nearly touching parts)";
    case 5:
      return "TetGen found two very close input facets";
    case 10:
      return "TetGen rejected the input (bad surface)";
    default:
      return "TetGen failed with code " + std::to_string(code);
  }
}

// Result of the TetGen child process, written into a memory file.
struct ChildHeader {
  std::int64_t points = 0;
  std::int64_t tets = 0;
  std::int64_t attributes = 0;
};

// Reads exactly `bytes` from fd at its current offset.
bool readAll(int fd, void* data, std::size_t bytes) {
  auto* p = static_cast<char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::read(fd, p, bytes);
    if (n <= 0) return false;
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

bool writeAll(int fd, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n <= 0) return false;
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

// The first line of TetGen's own report that says what went wrong, if any.
std::string diagnosisFromLog(int fd) {
  ::lseek(fd, 0, SEEK_SET);
  std::string text;
  char buffer[65536];
  ssize_t n = 0;
  while ((n = ::read(fd, buffer, sizeof buffer)) > 0 && text.size() < (1u << 22)) {
    text.append(buffer, static_cast<std::size_t>(n));
  }
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    // Sanitizer reports of the crashing child are not TetGen's diagnosis.
    if (line.rfind("==", 0) == 0 || line.find("Sanitizer") != std::string::npos) continue;
    std::string lower = line;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (const char* key : {"intersect", "error", "small", "too close", "duplicate", "invalid"}) {
      if (lower.find(key) != std::string::npos) {
        while (!line.empty() && (line.back() == '.' || line.back() == ' ')) line.pop_back();
        std::size_t b = 0;
        while (b < line.size() && (line[b] == ' ' || line[b] == '!')) ++b;
        return line.substr(b);
      }
    }
  }
  return {};
}

void runTetGenChild(const core::SurfaceMesh& surface, std::string switches, int dataFd, int logFd) {
  // Child process: TetGen's progress and diagnostics go to logFd; the mesh to dataFd.
  ::dup2(logFd, STDOUT_FILENO);
  ::dup2(logFd, STDERR_FILENO);
  tetgenio in;
  tetgenio out;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(surface.points.size() / 3);
  in.pointlist = new REAL[surface.points.size()];
  std::copy(surface.points.begin(), surface.points.end(), in.pointlist);
  in.numberoffacets = static_cast<int>(surface.triangles.size());
  in.facetlist = new tetgenio::facet[surface.triangles.size()];
  for (std::size_t i = 0; i < surface.triangles.size(); ++i) {
    tetgenio::facet& f = in.facetlist[i];
    tetgenio::init(&f);
    f.numberofpolygons = 1;
    f.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&f.polygonlist[0]);
    f.polygonlist[0].numberofvertices = 3;
    f.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) {
      f.polygonlist[0].vertexlist[k] = static_cast<int>(surface.triangles[i][k]);
    }
  }
  int code = 0;
  try {
    tetrahedralize(switches.data(), &in, &out);
  } catch (int c) {
    code = c;
  } catch (...) {
    code = 2;
  }
  std::fflush(stdout);
  if (code != 0) ::_exit(code);
  ChildHeader h;
  h.points = out.numberofpoints;
  h.tets = out.numberoftetrahedra;
  h.attributes = out.numberoftetrahedronattributes;
  std::vector<std::int32_t> tets(static_cast<std::size_t>(4 * h.tets));
  for (std::int64_t t = 0; t < h.tets; ++t) {
    for (int k = 0; k < 4; ++k) tets[4 * t + k] = out.tetrahedronlist[t * out.numberofcorners + k];
  }
  std::vector<double> attributes(static_cast<std::size_t>(h.tets));
  for (std::int64_t t = 0; t < h.tets && h.attributes > 0; ++t) {
    attributes[t] = out.tetrahedronattributelist[t * h.attributes];
  }
  const bool ok = writeAll(dataFd, &h, sizeof h) &&
                  writeAll(dataFd, out.pointlist, sizeof(double) * 3 * h.points) &&
                  writeAll(dataFd, tets.data(), sizeof(std::int32_t) * tets.size()) &&
                  writeAll(dataFd, attributes.data(), sizeof(double) * attributes.size());
  ::_exit(ok ? 0 : 99);
}

}  // namespace

core::TetMesh tetrahedralizeSurface(const core::SurfaceMesh& surface, const TetGenParams& params,
                                    const char* what, const std::atomic<bool>* cancel) {
  if (surface.triangles.size() < 4) {
    throw InputError(std::string(what) + ": a closed surface needs at least 4 triangles");
  }
  // p: PLC, z: zero-based, A: region attributes. Not quiet: the log carries TetGen's diagnosis.
  std::ostringstream sw;
  sw << "pzA";
  if (params.preserveSurface) sw << "Y";
  if (params.quality > 0) {
    sw << "q" << params.quality;
    if (params.minDihedralDeg > 0) sw << "/" << params.minDihedralDeg;
  }
  if (params.maxTetVolume > 0) sw << "a" << params.maxTetVolume;
  if (params.optimizationLevel > 0) sw << "O" << params.optimizationLevel;
  if (params.maxDihedralDeg > 0) sw << "o/" << params.maxDihedralDeg;
  const std::string switches = sw.str();

  // TetGen 1.5.0 frees its memory twice when it fails (terminatetetgen, then ~tetgenmesh), which
  // crashes the process; it also cannot be interrupted. It therefore runs in a child process:
  // a crash or an error becomes an exception here, and cancel kills the child.
  const int dataFd = ::memfd_create("tetdrill-tetgen-data", MFD_CLOEXEC);
  const int logFd = ::memfd_create("tetdrill-tetgen-log", MFD_CLOEXEC);
  if (dataFd < 0 || logFd < 0) {
    if (dataFd >= 0) ::close(dataFd);
    if (logFd >= 0) ::close(logFd);
    throw ProcessingError(std::string(what) + ": cannot create TetGen buffers");
  }
  struct FdGuard {
    int a, b;
    ~FdGuard() {
      ::close(a);
      ::close(b);
    }
  } guard{dataFd, logFd};
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw ProcessingError(std::string(what) + ": cannot start TetGen (fork failed)");
  if (pid == 0) runTetGenChild(surface, switches, dataFd, logFd);

  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) throw ProcessingError(std::string(what) + ": lost TetGen process");
    if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      throw Cancelled("meshing cancelled");
    }
    ::usleep(2000);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    // TetGen reports every problem it detects by throwing its exit code, and 1.5.0 then crashes
    // while unwinding (see above), so the child rarely gets to exit with that code: a crash is
    // TetGen rejecting this surface, and the message says what TetGen printed, if anything.
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 0;
    const std::string reason = diagnosisFromLog(logFd);
    std::string msg = std::string(what) + ": ";
    if (code >= 3 && code <= 10) {
      msg += tetgenReason(code);
    } else {
      msg +=
          "TetGen rejected the surface (typically a self-intersection or parts that nearly "
          "touch)";
    }
    if (!reason.empty()) msg += " (TetGen: " + reason + ")";
    msg += " [switches -" + switches + "]";
    if (code == 99) throw ProcessingError(msg);  // the child could not hand its result back
    throw InputError(msg);
  }
  ::lseek(dataFd, 0, SEEK_SET);
  ChildHeader h;
  if (!readAll(dataFd, &h, sizeof h) || h.points < 0 || h.tets < 0) {
    throw ProcessingError(std::string(what) + ": TetGen returned no result");
  }
  if (h.tets == 0) {
    throw InputError(std::string(what) + ": TetGen produced no tetrahedra (surface not closed?)");
  }
  core::TetMesh mesh;
  mesh.points.resize(static_cast<std::size_t>(3 * h.points));
  std::vector<std::int32_t> tets(static_cast<std::size_t>(4 * h.tets));
  std::vector<double> attributes(static_cast<std::size_t>(h.tets));
  if (!readAll(dataFd, mesh.points.data(), sizeof(double) * mesh.points.size()) ||
      !readAll(dataFd, tets.data(), sizeof(std::int32_t) * tets.size()) ||
      !readAll(dataFd, attributes.data(), sizeof(double) * attributes.size())) {
    throw ProcessingError(std::string(what) + ": TetGen result truncated");
  }
  mesh.tets.resize(static_cast<std::size_t>(h.tets));
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    for (int k = 0; k < 4; ++k) {
      const std::int32_t v = tets[4 * t + k];
      if (v < 0 || v >= h.points) throw ProcessingError(std::string(what) + ": bad TetGen output");
      mesh.tets[t][k] = static_cast<std::uint32_t>(v);
    }
  }
  if (h.attributes > 0) {
    mesh.material.resize(mesh.tets.size());
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
      mesh.material[t] = static_cast<std::int32_t>(attributes[t]);
    }
  }
  // TetGen may leave input points unused (e.g. duplicates): drop them.
  mesh = keptTets(mesh, std::vector<std::uint8_t>(mesh.numTets(), 1));
  core::validateAndOrient(mesh, what);
  return mesh;
}

}  // namespace tetdrill::io
