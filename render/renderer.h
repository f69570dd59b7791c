// Renders a Figure off-screen: Figure::Layout, the Painter fills Dear ImGui draw lists,
// the same GL calls as ImGui's OpenGL2 backend (per draw command, in the GL state of its pass)
// draws them into an OSMesa context whose colour buffer is then converted to RGB (2×
// supersampling box-filtered down). One Renderer per thread; it must be used on the
// thread that created it. Output is deterministic (llvmpipe rasterises the same way for
// any thread count; see tests/render). No paper equations.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "render/figure.h"
#include "render/image.h"

namespace fasp::render {

/// Wall-clock split of the last Render() call [s] and its size.
struct RenderTimings {
  double layout_s = 0.0;    // Figure::Layout (text measuring, ticks)
  double draw_s = 0.0;      // building the ImGui draw lists
  double raster_s = 0.0;    // GL submission and glFinish (llvmpipe rasterisation)
  double readback_s = 0.0;  // RGBA buffer → RGB image (and 2× downsampling)
  /// The same phases in process CPU time [s] (all threads, llvmpipe's included): a
  /// load-independent figure on a shared machine.
  double layout_cpu_s = 0.0, draw_cpu_s = 0.0, raster_cpu_s = 0.0, readback_cpu_s = 0.0;
  int vertices = 0;
  int draw_lists = 0;
};

class Renderer {
 public:
  /// Creates the OSMesa context and uploads the font atlas. Throws RenderError.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Lays out and renders the figure to an RGB image of its size. Throws std::logic_error
  /// if called from another thread than the constructor's, RenderError on GL failure.
  Image Render(Figure& figure);
  /// Render + WritePng (atomic).
  void RenderToFile(Figure& figure, const std::filesystem::path& path, const PngOptions& png = {});

  const RenderTimings& last_timings() const;
  /// GL version and renderer strings, e.g. for provenance in reports.
  std::string gl_description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fasp::render
