// OSMesa context (see gl_context.h).
#include "render/gl_context.h"

#include <cstdlib>
#include <mutex>

#include <GL/gl.h>
#include <GL/osmesa.h>

#include "render/render_error.h"

namespace fasp::render {

GlContext::GlContext() {
  // llvmpipe rasterises on LP_NUM_THREADS helper threads per context (default: one per
  // core). Our frames are rendered by one thread per core already (video_frames.h), so the
  // helpers only add hand-offs: with 0 (rasterise in the calling thread) a frame's raster
  // costs less process CPU and the PNGs are byte-identical (DEVELOPERS.md, "Frame speed";
  // docs/build_and_speed_notes.md). Set once, before the first context, unless the user set it.
  static std::once_flag lp_threads;
  std::call_once(lp_threads, [] { ::setenv("LP_NUM_THREADS", "0", /*overwrite=*/0); });
  context_ = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
  if (context_ == nullptr) {
    throw RenderError("cannot create an OSMesa OpenGL context (is libosmesa6 installed and working?)");
  }
}

GlContext::~GlContext() {
  if (context_ != nullptr) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

int GlContext::max_size() {
  return 16384;
}  // Mesa's SWRAST_MAX_WIDTH/HEIGHT

void GlContext::MakeCurrent(int width, int height) {
  if (width < 1 || height < 1 || width > max_size() || height > max_size()) {
    throw RenderError("GlContext: size " + std::to_string(width) + "x" + std::to_string(height) +
                      " outside 1.." + std::to_string(max_size()));
  }
  if (width != width_ || height != height_) {
    buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
    width_ = width;
    height_ = height;
  }
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE, width,
                         height)) {
    throw RenderError("OSMesaMakeCurrent failed for " + std::to_string(width) + "x" + std::to_string(height));
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 of buffer_ is the top of the image
}

std::string GlContext::Description() const {
  const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return std::string(v ? v : "?") + " / " + (r ? r : "?");
}

}  // namespace fasp::render
