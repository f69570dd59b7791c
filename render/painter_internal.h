// Turns a laid-out Figure into Dear ImGui draw lists (no ImGuiContext: the lists share an
// ImDrawListSharedData built from the font atlas). Lists roll over before 16-bit indices
// would overflow, because the OpenGL2 backend does not support ImDrawCmd::VtxOffset.
// No paper equations.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <imgui.h>
#include <imgui_internal.h>

#include "render/figure.h"

namespace fasp::render::internal {

/// How the geometry of a draw command is rasterised. llvmpipe's per-pixel cost depends on
/// the GL state: sampling the font atlas and blending each cost about as much as the rest
/// of the fragment work on our frames, so only text samples the atlas and only geometry
/// with partial alpha (anti-aliased edges, translucent fills) blends. Each pass is a
/// pseudo texture ID of the draw commands (ImGui starts a new command when it changes);
/// the Renderer sets the GL state from it. The pixels are those of drawing everything
/// textured (white atlas pixel) and blended: a texel of alpha 1 and a source alpha of 1
/// leave the colour unchanged.
enum class Pass {
  kText,    // textured with the font atlas, blended (glyphs and their background boxes)
  kBlend,   // untextured, blended
  kOpaque,  // untextured, not blended: only for vertices of alpha 255 (no AA fringe)
};
/// The pseudo texture IDs of the untextured passes (kText uses the atlas' TexID, a GL
/// texture name; these two are never GL names).
inline const ImTextureID kBlendPassId = reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(-1));
inline const ImTextureID kOpaquePassId = reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(-2));

/// A growing sequence of ImDrawLists with a shared clip-rect stack.
class DrawTarget {
 public:
  DrawTarget();
  /// Starts a frame of width × height internal pixels.
  void Begin(float width, float height);
  /// The current list, or a fresh one when `vertices` more would not fit, with its pass
  /// set to `pass` (primitives added to it are drawn in that pass).
  ImDrawList* Get(int vertices, Pass pass);
  void PushClip(const ImVec4& rect);
  void PopClip();
  /// Draw data over the lists used this frame (valid until the next Begin).
  ImDrawData* Finish();
  int vertex_count() const;

 private:
  ImDrawList* Start(std::size_t index);
  ImTextureID PassId(Pass pass) const;
  ImDrawListSharedData shared_;
  ImTextureID texture_ = nullptr;  // the font atlas (kText)
  ImTextureID current_ = nullptr;  // the pass of the current list
  std::vector<std::unique_ptr<ImDrawList>> lists_;
  std::vector<ImDrawList*> used_;
  std::vector<ImVec4> clips_;
  ImDrawData data_;

 public:
  void set_texture(ImTextureID t) { texture_ = t; }
};

class Painter {
 public:
  Painter(DrawTarget& target, float scale) : t_(target), s_(scale) {}
  void Paint(const Figure& figure);

 private:
  void PaintAxes(const Axes& a);
  void PaintItem(const Axes& a, const Axes::Item& item);
  void PaintFrame(const Axes& a);
  void PaintLegend(const Axes& a);
  // Drawing primitives in internal pixels.
  void Polyline(std::vector<ImVec2> pts, Color c, float width_px, Dash dash);
  void Segments(const std::vector<ImVec2>& pts, Color c, float width, bool closed);
  void FillConvex(std::vector<ImVec2> pts, Color c);
  void FillRect(ImVec2 a, ImVec2 b, Color c);
  void Marker(ImVec2 p, const MarkerStyle& m);
  void ArrowShape(ImVec2 p0, ImVec2 p1, const ArrowStyle& st);
  /// Text anchored at `anchor` (internal px), style sizes in output px.
  void Text(ImVec2 anchor, const std::string& text, const TextStyle& st, float default_px);
  /// Crisp line span [a, b) in internal px for a line of width w_out centred at p_out.
  void Snap(float p_out, float w_out, float* a, float* b) const;

  DrawTarget& t_;
  float s_;
  const Theme* theme_ = nullptr;
  Color background_;
};

}  // namespace fasp::render::internal
