// Off-screen figure rendering (see renderer.h).
#include "render/renderer.h"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <thread>
#include <vector>

#include <GL/gl.h>
#include <imgui.h>

#include "render/allocator_internal.h"
#include "render/fonts_internal.h"
#include "render/gl_context.h"
#include "render/painter_internal.h"
#include "render/render_error.h"

namespace fasp::render {

namespace {
using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
double ProcessCpu() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
// Draws the lists as ImGui's OpenGL2 backend (ImGui_ImplOpenGL2_RenderDrawData) does — same
// blend function, projection, scissor rectangles and vertex arrays — except that the GL
// state of each command follows its pass (painter_internal.h): the atlas is sampled only
// for text, and opaque geometry is not blended. The context is ours, so no state is saved.
void Submit(const ImDrawData& data, int fb_height, GLuint font_texture) {
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_LIGHTING);
  glDisable(GL_COLOR_MATERIAL);
  glEnable(GL_SCISSOR_TEST);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_TEXTURE_COORD_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  glBindTexture(GL_TEXTURE_2D, font_texture);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(data.DisplayPos.x, data.DisplayPos.x + data.DisplaySize.x, data.DisplayPos.y + data.DisplaySize.y,
          data.DisplayPos.y, -1.0f, +1.0f);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  enum class State { kUnset, kText, kBlend, kOpaque };
  State state = State::kUnset;
  const ImVec2 clip_off = data.DisplayPos, clip_scale = data.FramebufferScale;
  for (int n = 0; n < data.CmdListsCount; ++n) {
    const ImDrawList* list = data.CmdLists[n];
    const ImDrawVert* vtx = list->VtxBuffer.Data;
    glVertexPointer(2, GL_FLOAT, sizeof(ImDrawVert),
                    reinterpret_cast<const char*>(vtx) + offsetof(ImDrawVert, pos));
    glTexCoordPointer(2, GL_FLOAT, sizeof(ImDrawVert),
                      reinterpret_cast<const char*>(vtx) + offsetof(ImDrawVert, uv));
    glColorPointer(4, GL_UNSIGNED_BYTE, sizeof(ImDrawVert),
                   reinterpret_cast<const char*>(vtx) + offsetof(ImDrawVert, col));
    for (const ImDrawCmd& cmd : list->CmdBuffer) {
      if (cmd.ElemCount == 0) continue;
      if (cmd.UserCallback != nullptr) throw RenderError("draw list callbacks are not supported");
      const ImVec2 clip_min((cmd.ClipRect.x - clip_off.x) * clip_scale.x,
                            (cmd.ClipRect.y - clip_off.y) * clip_scale.y);
      const ImVec2 clip_max((cmd.ClipRect.z - clip_off.x) * clip_scale.x,
                            (cmd.ClipRect.w - clip_off.y) * clip_scale.y);
      if (clip_max.x <= clip_min.x || clip_max.y <= clip_min.y) continue;
      glScissor(static_cast<int>(clip_min.x), static_cast<int>(fb_height - clip_max.y),
                static_cast<int>(clip_max.x - clip_min.x), static_cast<int>(clip_max.y - clip_min.y));
      const ImTextureID id = cmd.GetTexID();
      const State want = id == internal::kOpaquePassId  ? State::kOpaque
                         : id == internal::kBlendPassId ? State::kBlend
                                                        : State::kText;
      if (want == State::kText &&
          id != reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(font_texture))) {
        throw RenderError("draw command with an unknown texture");
      }
      if (want != state) {
        if (want == State::kText)
          glEnable(GL_TEXTURE_2D);
        else
          glDisable(GL_TEXTURE_2D);
        if (want == State::kOpaque)
          glDisable(GL_BLEND);
        else
          glEnable(GL_BLEND);
        // Text and opaque fills have one colour per primitive, where flat shading gives
        // the interpolated colour exactly and skips interpolating it.
        glShadeModel(want == State::kBlend ? GL_SMOOTH : GL_FLAT);
        state = want;
      }
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(cmd.ElemCount),
                     sizeof(ImDrawIdx) == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT,
                     list->IdxBuffer.Data + cmd.IdxOffset);
    }
  }
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
}
}  // namespace

struct Renderer::Impl {
  GlContext gl;
  GLuint font_texture = 0;
  internal::DrawTarget target;
  RenderTimings timings;
  std::thread::id owner = std::this_thread::get_id();
  std::string description;
};

Renderer::Renderer() : impl_((internal::KeepLargeAllocationsInHeap(), std::make_unique<Impl>())) {
  const internal::FontAtlas& fonts = internal::FontAtlas::Get();
  impl_->gl.MakeCurrent(16, 16);
  impl_->description = impl_->gl.Description();
  impl_->font_texture = internal::kFontTextureName;
  glBindTexture(GL_TEXTURE_2D, impl_->font_texture);
  // Nearest sampling: glyphs are drawn at their baked size on whole pixels, so it equals
  // bilinear there, and llvmpipe fills it several times faster (lines use geometric anti-aliasing, see
  // DrawTarget, since ImGui's baked-line texture needs bilinear sampling).
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  // Alpha-only texture: with GL_MODULATE the backend keeps the vertex colour and
  // multiplies alpha, which is what ImGui's RGBA32 white-glyph atlas would give.
  glTexImage2D(GL_TEXTURE_2D, 0, GL_ALPHA, fonts.tex_width(), fonts.tex_height(), 0, GL_ALPHA,
               GL_UNSIGNED_BYTE, fonts.alpha_pixels());
  if (glGetError() != GL_NO_ERROR) throw RenderError("cannot upload the font atlas texture");
  impl_->target.set_texture(fonts.atlas().TexID);
}

Renderer::~Renderer() {
  if (impl_ && impl_->font_texture != 0 && impl_->owner == std::this_thread::get_id()) {
    try {
      impl_->gl.MakeCurrent(impl_->gl.width() > 0 ? impl_->gl.width() : 16,
                            impl_->gl.height() > 0 ? impl_->gl.height() : 16);
      glDeleteTextures(1, &impl_->font_texture);
    } catch (...) {
    }
  }
}

const RenderTimings& Renderer::last_timings() const {
  return impl_->timings;
}
std::string Renderer::gl_description() const {
  return impl_->description;
}

Image Renderer::Render(Figure& figure) {
  if (std::this_thread::get_id() != impl_->owner) {
    throw std::logic_error(
        "Renderer::Render called from a thread other than its creator's; "
        "create one Renderer per rendering thread");
  }
  RenderTimings& tm = impl_->timings;
  tm = RenderTimings{};
  auto t0 = Clock::now();
  double c0 = ProcessCpu();
  figure.Layout();
  tm.layout_s = Since(t0);
  tm.layout_cpu_s = ProcessCpu() - c0;

  const int s = figure.options().supersample;
  const int w = figure.width_px() * s, h = figure.height_px() * s;
  t0 = Clock::now();
  c0 = ProcessCpu();
  impl_->target.Begin(static_cast<float>(w), static_cast<float>(h));
  internal::Painter painter(impl_->target, static_cast<float>(s));
  painter.Paint(figure);
  ImDrawData* data = impl_->target.Finish();
  tm.draw_s = Since(t0);
  tm.draw_cpu_s = ProcessCpu() - c0;
  tm.vertices = data->TotalVtxCount;
  tm.draw_lists = data->CmdListsCount;

  t0 = Clock::now();
  c0 = ProcessCpu();
  impl_->gl.MakeCurrent(w, h);
  glViewport(0, 0, w, h);
  glDisable(GL_SCISSOR_TEST);
  const Color bg = figure.options().background;
  glClearColor(bg.r / 255.0f, bg.g / 255.0f, bg.b / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  Submit(*data, h, impl_->font_texture);
  glFinish();
  if (const GLenum err = glGetError(); err != GL_NO_ERROR) {
    throw RenderError("OpenGL error 0x" + std::to_string(err) + " while rendering");
  }
  tm.raster_s = Since(t0);
  tm.raster_cpu_s = ProcessCpu() - c0;

  t0 = Clock::now();
  c0 = ProcessCpu();
  Image img;
  img.width = figure.width_px();
  img.height = figure.height_px();
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  // After glFinish the OSMesa colour buffer holds the image (top row first): convert
  // RGBA → RGB directly, box-filtering 2×2 blocks when supersampling. (Not
  // glReadPixels, whose RGBA→RGB conversion in Mesa is several times slower; the bytes are
  // identical, see tests/render.)
  const std::uint8_t* src = impl_->gl.rgba();
  if (s == 1) {
    const std::size_t n = static_cast<std::size_t>(w) * h;
    std::uint8_t* out = img.rgb.data();
    // Four pixels at a time: two 8-byte loads of RGBA, one 8-byte and one 4-byte store of
    // RGB (little-endian shifts drop each alpha byte); the rest pixel by pixel.
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
                  "the RGBA → RGB shifts assume little-endian words");
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
      std::uint64_t a, b;
      std::memcpy(&a, src + 4 * i, 8);
      std::memcpy(&b, src + 4 * i + 8, 8);
      const std::uint64_t lo = (a & 0xFFFFFFull) | ((a >> 8) & 0xFFFFFF000000ull) | (b << 48);
      const std::uint32_t hi =
          static_cast<std::uint32_t>(((b >> 16) & 0xFFull) | ((b >> 24) & 0xFFFFFF00ull));
      std::memcpy(out + 3 * i, &lo, 8);
      std::memcpy(out + 3 * i + 8, &hi, 4);
    }
    for (; i < n; ++i) std::memcpy(out + 3 * i, src + 4 * i, 3);
  } else {
    const std::size_t row = static_cast<std::size_t>(w) * 4;
    for (int y = 0; y < img.height; ++y) {
      const std::uint8_t* r0 = src + row * (2 * y);
      const std::uint8_t* r1 = r0 + row;
      std::uint8_t* out = img.rgb.data() + static_cast<std::size_t>(img.width) * 3 * y;
      for (int x = 0; x < img.width; ++x) {
        for (int c = 0; c < 3; ++c) {
          const int sum = r0[8 * x + c] + r0[8 * x + 4 + c] + r1[8 * x + c] + r1[8 * x + 4 + c];
          out[3 * x + c] = static_cast<std::uint8_t>((sum + 2) / 4);
        }
      }
    }
  }
  tm.readback_s = Since(t0);
  tm.readback_cpu_s = ProcessCpu() - c0;
  return img;
}

void Renderer::RenderToFile(Figure& figure, const std::filesystem::path& path, const PngOptions& png) {
  WritePng(path, Render(figure), png);
}

}  // namespace fasp::render
