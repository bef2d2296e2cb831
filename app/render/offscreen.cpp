// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/offscreen.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <system_error>

#include "offscreen_backends.h"
#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/error.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/egl_context.h"

namespace tetdrill::render {

bool haveDisplay() {
  const char* d = std::getenv("DISPLAY");
  return d != nullptr && *d != '\0';
}

RgbImage grabWindow(vtkRenderWindow* window) {
  const int* size = window->GetSize();
  // Read the buffer that was just rendered (front when swapped, back otherwise).
  return readPixels(window, size[0], size[1], window->GetDoubleBuffer() ? 0 : 1);
}

namespace {

constexpr bool kHaveOsMesa = TETDRILL_VTK_HAS_OSMESA != 0;

/// The EGL context, or nullptr and why there is none (the EglContext error, one line).
std::unique_ptr<EglContext> tryEgl(std::string& why) {
  try {
    return std::make_unique<EglContext>();
  } catch (const ProcessingError& e) {
    why = e.what();
    return nullptr;
  }
}

RgbImage renderX11OrExplain(vtkRenderer* renderer, int width, int height, const std::string& prefix,
                            StereoMode stereo) {
  if (!haveDisplay()) throw InputError(prefix + "DISPLAY is unset (no X display)");
  return renderWithX11(renderer, width, height, stereo);
}

}  // namespace

RenderBackend parseRenderBackend(std::string_view name) {
  if (name == "auto") return RenderBackend::kAuto;
  if (name == "egl") return RenderBackend::kEgl;
  if (name == "x11") return RenderBackend::kX11;
  if (kHaveOsMesa && name == "osmesa") return RenderBackend::kOsMesa;
  throw InputError("render backend '" + std::string(name) + "' is not one of " +
                   renderBackendNames());
}

std::string renderBackendNames() {
  return kHaveOsMesa ? "auto, egl, x11, osmesa" : "auto, egl, x11";
}

const char* renderBackendName(RenderBackend backend) {
  switch (backend) {
    case RenderBackend::kAuto:
      return "auto";
    case RenderBackend::kEgl:
      return "egl";
    case RenderBackend::kX11:
      return "x11";
    case RenderBackend::kOsMesa:
      return "osmesa";
  }
  return "?";
}

RgbImage renderOffscreen(BoneScene& scene, int width, int height, RenderBackend backend,
                         RenderBackend* used) {
  return renderOffscreen(scene, width, height, StereoMode::kOff, backend, used);
}

RgbImage renderOffscreen(BoneScene& scene, int width, int height, StereoMode stereo,
                         RenderBackend backend, RenderBackend* used) {
  if (stereo == StereoMode::kCrystalEyes)
    throw InputError(
        "stereo: crystal-eyes needs a stereo window on a stereo display (tetdrill-gui); "
        "offscreen pictures take anaglyph or side-by-side");
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw InputError("image size: " + std::to_string(width) + "x" + std::to_string(height) +
                     " is out of range (16..8192 per side)");
  vtkRenderer* renderer = scene.renderer();
  if (backend == RenderBackend::kAuto && kHaveOsMesa) backend = RenderBackend::kOsMesa;
  if (used != nullptr) *used = backend;
  switch (backend) {
    case RenderBackend::kOsMesa:
      return renderWithOsMesa(renderer, width, height, stereo);
    case RenderBackend::kX11:
      return renderX11OrExplain(renderer, width, height, "render backend x11: ", stereo);
    case RenderBackend::kEgl: {
      std::string why;
      const std::unique_ptr<EglContext> ctx = tryEgl(why);
      if (!ctx) throw InputError("render backend egl: cannot initialise " + why);
      return renderWithEgl(*ctx, renderer, width, height, stereo);
    }
    case RenderBackend::kAuto:
      break;
  }
  std::string why;
  if (const std::unique_ptr<EglContext> ctx = tryEgl(why)) {
    if (used != nullptr) *used = RenderBackend::kEgl;
    return renderWithEgl(*ctx, renderer, width, height, stereo);
  }
  if (used != nullptr) *used = RenderBackend::kX11;
  return renderX11OrExplain(renderer, width, height,
                            "no render backend: cannot initialise " + why + ", and ", stereo);
}

void writePng(const RgbImage& image, const std::filesystem::path& file) {
  if (image.width <= 0 || image.height <= 0) throw ProcessingError("png: empty image");
  vtkNew<vtkImageData> data;
  data->SetDimensions(image.width, image.height, 1);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  std::memcpy(data->GetScalarPointer(), image.rgb.data(), image.rgb.size());
  // Encoded in memory, written by us: a file VTK cannot open would print several lines of VTK
  // error text, where one line naming the file is wanted.
  vtkNew<vtkPNGWriter> writer;
  writer->WriteToMemoryOn();
  writer->SetInputData(data);
  writer->Write();
  vtkUnsignedCharArray* png = writer->GetResult();
  if (writer->GetErrorCode() != 0 || png == nullptr || png->GetNumberOfValues() == 0)
    throw ProcessingError(file.string() + ": cannot encode PNG");
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw InputError(file.string() + ": cannot write PNG (it is a folder)");
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : ".";
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError(file.string() + ": cannot write PNG (no such folder)");
  core::StagedFile staged(file);
  {
    std::ofstream out(staged.temp(), std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(file.string() + ": cannot write PNG (folder not writable)");
    out.write(reinterpret_cast<const char*>(png->GetPointer(0)), png->GetNumberOfValues());
    out.close();
    if (!out) throw InputError(file.string() + ": cannot write PNG (write failed; disk full?)");
  }
  if (const std::error_code renameError = staged.tryCommit())
    throw InputError(file.string() + ": cannot write PNG (" + renameError.message() + ")");
}

RgbImage readPng(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(file.string() + ": no such file");
  vtkNew<vtkPNGReader> reader;
  if (!reader->CanReadFile(file.string().c_str()))
    throw InputError(file.string() + ": not a PNG file");
  reader->SetFileName(file.string().c_str());
  reader->Update();
  vtkImageData* d = reader->GetOutput();
  int dims[3];
  d->GetDimensions(dims);
  const int nc = d->GetNumberOfScalarComponents();
  if (dims[0] <= 0 || dims[1] <= 0 || nc < 3 || d->GetScalarType() != VTK_UNSIGNED_CHAR)
    throw InputError(file.string() + ": unsupported PNG (expected 8-bit RGB)");
  RgbImage img;
  img.width = dims[0];
  img.height = dims[1];
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  const auto* src = static_cast<const std::uint8_t*>(d->GetScalarPointer());
  for (std::size_t i = 0; i < static_cast<std::size_t>(img.width) * img.height; ++i)
    for (int c = 0; c < 3; ++c) img.rgb[3 * i + c] = src[nc * i + c];
  return img;
}

}  // namespace tetdrill::render
