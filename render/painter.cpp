// Figure → ImDrawList (see painter_internal.h). No paper equations.
#include <algorithm>
#include <cmath>

#include "render/fonts_internal.h"
#include "render/painter_internal.h"

namespace fasp::render::internal {

namespace {

// Vertices per list before rolling over (16-bit indices: < 65536).
constexpr int kMaxVerticesPerList = 60000;
// Points per polyline call (AA thick lines use up to 4 vertices per point).
constexpr std::size_t kChunkPoints = 4000;

ImU32 Col(Color c) {
  return IM_COL32(c.r, c.g, c.b, c.a);
}

Color Darker(Color c, double f) {
  auto d = [f](std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(v * (1.0 - f))); };
  return Color{d(c.r), d(c.g), d(c.b), c.a};
}

float Shoelace(const std::vector<ImVec2>& p) {
  float a = 0.0f;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ImVec2& u = p[i];
    const ImVec2& v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return a;
}

// Dash pattern in units of the line width (matplotlib's proportions).
std::vector<float> Pattern(Dash d) {
  switch (d) {
    case Dash::kDashed:
      return {3.7f, 1.6f};
    case Dash::kDotted:
      return {1.0f, 1.65f};
    case Dash::kDashDot:
      return {6.4f, 1.6f, 1.0f, 1.6f};
    default:
      return {};
  }
}

// Path simplification in pixel space (as matplotlib does), for one polyline or for several
// that share their indices (the two boundaries of a band). Per curve: from the last
// emitted point, points within `tol` are skipped until one fixes a direction; following
// points that stay within tol/4 of that ray and keep moving forward are merged; a point
// is emitted when any curve needs it. Every dropped point is within ~tol/2 of the drawn
// polyline, so for tol = 0.5 px the result is visually identical, and llvmpipe does not
// rasterise several slivers per pixel column. First and last points are kept.
// Deterministic. Returns the kept indices.
std::vector<std::size_t> SimplifyIndices(const std::vector<const std::vector<ImVec2>*>& curves, float tol) {
  const std::size_t n = curves.front()->size();
  std::vector<std::size_t> keep;
  if (n == 0) return keep;
  keep.push_back(0);
  if (n < 3) {
    for (std::size_t i = 1; i < n; ++i) keep.push_back(i);
    return keep;
  }
  const float tol2 = tol * tol, perp_tol = 0.25f * tol;
  struct State {
    ImVec2 dir{0.0f, 0.0f};
    bool have_dir = false;
    float last_along = 0.0f;
  };
  std::vector<State> st(curves.size());
  std::size_t origin = 0, last = 0;
  auto restart = [&](std::size_t from, std::size_t to) {
    for (std::size_t c = 0; c < curves.size(); ++c) {
      const ImVec2 o = (*curves[c])[from], b = (*curves[c])[to];
      const float qx = b.x - o.x, qy = b.y - o.y, d2 = qx * qx + qy * qy;
      st[c].have_dir = d2 >= tol2;
      if (st[c].have_dir) {
        const float d = std::sqrt(d2);
        st[c].dir = ImVec2(qx / d, qy / d);
        st[c].last_along = d;
      }
    }
  };
  for (std::size_t i = 1; i < n; ++i) {
    bool merge = true;
    for (std::size_t c = 0; c < curves.size() && merge; ++c) {
      const ImVec2 o = (*curves[c])[origin], b = (*curves[c])[i];
      const float rx = b.x - o.x, ry = b.y - o.y;
      const State& s = st[c];
      if (!s.have_dir) continue;  // absorbed; fixes the direction once beyond tol (below)
      const float along = rx * s.dir.x + ry * s.dir.y;
      const float perp = std::fabs(rx * s.dir.y - ry * s.dir.x);
      merge = perp < perp_tol && along >= s.last_along;
    }
    if (merge) {
      // Extend: update each curve's direction (first point beyond tol) and progress.
      for (std::size_t c = 0; c < curves.size(); ++c) {
        const ImVec2 o = (*curves[c])[origin], b = (*curves[c])[i];
        const float rx = b.x - o.x, ry = b.y - o.y;
        State& s = st[c];
        if (!s.have_dir) {
          const float d2 = rx * rx + ry * ry;
          if (d2 >= tol2) {
            const float d = std::sqrt(d2);
            s.dir = ImVec2(rx / d, ry / d);
            s.have_dir = true;
            s.last_along = d;
          }
        } else {
          s.last_along = std::max(s.last_along, rx * s.dir.x + ry * s.dir.y);
        }
      }
      last = i;
      continue;
    }
    keep.push_back(last);
    origin = last;
    restart(origin, i);
    last = i;
  }
  if (keep.back() != last) keep.push_back(last);
  return keep;
}

void Simplify(std::vector<ImVec2>& pts, float tol) {
  if (pts.size() < 3) return;
  const std::vector<std::size_t> keep = SimplifyIndices({&pts}, tol);
  std::vector<ImVec2> out;
  out.reserve(keep.size());
  for (std::size_t k : keep) out.push_back(pts[k]);
  pts.swap(out);
}

}  // namespace

// ---- DrawTarget -------------------------------------------------------------------------------

DrawTarget::DrawTarget() {
  const FontAtlas& fa = FontAtlas::Get();
  shared_.TexUvWhitePixel = fa.atlas().TexUvWhitePixel;
  shared_.TexUvLines = fa.atlas().TexUvLines;
  shared_.Font = fa.atlas().Fonts[0];
  shared_.FontSize = fa.atlas().Fonts[0]->FontSize;
  shared_.CurveTessellationTol = 1.25f;
  shared_.SetCircleTessellationMaxError(0.30f);
  // Geometric AA for lines and fills; no baked-line texture (it needs bilinear sampling,
  // and the atlas is sampled nearest for speed).
  shared_.InitialFlags = ImDrawListFlags_AntiAliasedLines | ImDrawListFlags_AntiAliasedFill;
}

ImDrawList* DrawTarget::Start(std::size_t index) {
  if (index >= lists_.size()) lists_.push_back(std::make_unique<ImDrawList>(&shared_));
  ImDrawList* dl = lists_[index].get();
  dl->_ResetForNewFrame();
  dl->PushTextureID(current_);
  dl->PushClipRectFullScreen();
  for (const ImVec4& c : clips_) dl->PushClipRect(ImVec2(c.x, c.y), ImVec2(c.z, c.w), false);
  used_.push_back(dl);
  return dl;
}

void DrawTarget::Begin(float width, float height) {
  shared_.ClipRectFullscreen = ImVec4(0.0f, 0.0f, width, height);
  used_.clear();
  clips_.clear();
  data_.Clear();
  data_.DisplayPos = ImVec2(0.0f, 0.0f);
  data_.DisplaySize = ImVec2(width, height);
  data_.FramebufferScale = ImVec2(1.0f, 1.0f);
  current_ = texture_;
  Start(0);
}

ImTextureID DrawTarget::PassId(Pass pass) const {
  switch (pass) {
    case Pass::kText:
      return texture_;
    case Pass::kOpaque:
      return kOpaquePassId;
    default:
      return kBlendPassId;
  }
}

ImDrawList* DrawTarget::Get(int vertices, Pass pass) {
  ImDrawList* dl = used_.back();
  const ImTextureID id = PassId(pass);
  if (dl->VtxBuffer.Size + vertices > kMaxVerticesPerList && dl->VtxBuffer.Size > 0) {
    current_ = id;
    return Start(used_.size());
  }
  if (id != current_) {
    // Replace the top of the list's texture stack (ImGui starts a new draw command, or
    // reuses an empty one / merges with the previous one of the same state).
    dl->PopTextureID();
    dl->PushTextureID(id);
    current_ = id;
  }
  return dl;
}

void DrawTarget::PushClip(const ImVec4& r) {
  clips_.push_back(r);
  used_.back()->PushClipRect(ImVec2(r.x, r.y), ImVec2(r.z, r.w), false);
}

void DrawTarget::PopClip() {
  clips_.pop_back();
  used_.back()->PopClipRect();
}

ImDrawData* DrawTarget::Finish() {
  data_.Valid = true;
  data_.CmdLists = used_.data();
  data_.CmdListsCount = static_cast<int>(used_.size());
  data_.TotalVtxCount = 0;
  data_.TotalIdxCount = 0;
  for (ImDrawList* dl : used_) {
    data_.TotalVtxCount += dl->VtxBuffer.Size;
    data_.TotalIdxCount += dl->IdxBuffer.Size;
  }
  return &data_;
}

int DrawTarget::vertex_count() const {
  int n = 0;
  for (ImDrawList* dl : used_) n += dl->VtxBuffer.Size;
  return n;
}

// ---- primitives -------------------------------------------------------------------------------

void Painter::Snap(float p_out, float w_out, float* a, float* b) const {
  const float start = std::round(p_out - 0.5f * w_out);
  *a = start * s_;
  *b = *a + std::max(1.0f, std::round(w_out * s_));
}

void Painter::FillRect(ImVec2 a, ImVec2 b, Color c) {
  if (c.a == 0) return;
  // A non-rounded AddRectFilled has no AA fringe: an opaque colour needs no blending.
  t_.Get(4, c.a == 255 ? Pass::kOpaque : Pass::kBlend)
      ->AddRectFilled(ImVec2(std::min(a.x, b.x), std::min(a.y, b.y)),
                      ImVec2(std::max(a.x, b.x), std::max(a.y, b.y)), Col(c));
}

void Painter::FillConvex(std::vector<ImVec2> pts, Color c) {
  if (c.a == 0 || pts.size() < 3) return;
  if (Shoelace(pts) < 0.0f) std::reverse(pts.begin(), pts.end());  // ImGui AA fill: clockwise
  t_.Get(static_cast<int>(pts.size()) * 2 + 4, Pass::kBlend)
      ->AddConvexPolyFilled(pts.data(), static_cast<int>(pts.size()), Col(c));
}

void Painter::Segments(const std::vector<ImVec2>& pts, Color c, float width, bool closed) {
  if (pts.size() < 2 || c.a == 0) return;
  if (closed) {
    t_.Get(static_cast<int>(pts.size()) * 4 + 8, Pass::kBlend)
        ->AddPolyline(pts.data(), static_cast<int>(pts.size()), Col(c), ImDrawFlags_Closed, width);
    return;
  }
  for (std::size_t i = 0; i + 1 < pts.size(); i += kChunkPoints - 1) {
    const std::size_t n = std::min(kChunkPoints, pts.size() - i);
    t_.Get(static_cast<int>(n) * 4 + 8, Pass::kBlend)
        ->AddPolyline(pts.data() + i, static_cast<int>(n), Col(c), 0, width);
  }
}

void Painter::Polyline(std::vector<ImVec2> pts, Color c, float width_px, Dash dash) {
  const float w = width_px * s_;
  Simplify(pts, 0.5f * s_);
  const std::vector<float> pat = Pattern(dash);
  if (pat.empty()) {
    Segments(pts, c, w, false);
    return;
  }
  // Walk the polyline, emitting the "on" parts of the pattern as separate polylines.
  const float unit = std::max(width_px, 1.0f) * s_;
  std::size_t k = 0;
  float left = pat[0] * unit;
  bool on = true;
  std::vector<ImVec2> cur;
  if (!pts.empty()) cur.push_back(pts[0]);
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    ImVec2 a = pts[i];
    const ImVec2 b = pts[i + 1];
    float seg = std::hypot(b.x - a.x, b.y - a.y);
    while (seg > left) {
      const float f = left / seg;
      const ImVec2 m(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y));
      if (on) {
        cur.push_back(m);
        Segments(cur, c, w, false);
        cur.clear();
      } else {
        cur.assign(1, m);
      }
      seg -= left;
      a = m;
      on = !on;
      k = (k + 1) % pat.size();
      left = pat[k] * unit;
    }
    left -= seg;
    if (on) cur.push_back(b);
  }
  if (on && cur.size() >= 2) Segments(cur, c, w, false);
}

void Painter::Marker(ImVec2 p, const MarkerStyle& m) {
  const float r = 0.5f * m.size_px * s_;
  const float ew = m.edge_width_px * s_;
  const Color fill = m.filled ? m.color : palette::kWhite;
  const Color edge = m.filled ? Darker(m.color, 0.25) : m.color;
  ImDrawList* dl = t_.Get(200, Pass::kBlend);  // for the circle and the crosses below
  switch (m.shape) {
    case MarkerShape::kCircle:
      dl->AddCircleFilled(p, r, Col(fill), 0);
      dl->AddCircle(p, r, Col(edge), 0, ew);
      break;
    case MarkerShape::kSquare: {
      const float h = r * 0.886f;  // same area as the circle
      std::vector<ImVec2> q = {
          {p.x - h, p.y - h}, {p.x + h, p.y - h}, {p.x + h, p.y + h}, {p.x - h, p.y + h}};
      FillConvex(q, fill);
      Segments(q, edge, ew, true);
      break;
    }
    case MarkerShape::kTriangle: {
      const float h = r * 1.15f;
      std::vector<ImVec2> q = {
          {p.x, p.y - h}, {p.x + 0.866f * h, p.y + 0.5f * h}, {p.x - 0.866f * h, p.y + 0.5f * h}};
      FillConvex(q, fill);
      Segments(q, edge, ew, true);
      break;
    }
    case MarkerShape::kDiamond: {
      const float h = r * 1.2f;
      std::vector<ImVec2> q = {{p.x, p.y - h}, {p.x + h, p.y}, {p.x, p.y + h}, {p.x - h, p.y}};
      FillConvex(q, fill);
      Segments(q, edge, ew, true);
      break;
    }
    case MarkerShape::kCross:
      dl->AddLine({p.x - r, p.y - r}, {p.x + r, p.y + r}, Col(m.color), std::max(ew, 1.5f * s_));
      dl->AddLine({p.x - r, p.y + r}, {p.x + r, p.y - r}, Col(m.color), std::max(ew, 1.5f * s_));
      break;
    case MarkerShape::kPlus:
      dl->AddLine({p.x - r, p.y}, {p.x + r, p.y}, Col(m.color), std::max(ew, 1.5f * s_));
      dl->AddLine({p.x, p.y - r}, {p.x, p.y + r}, Col(m.color), std::max(ew, 1.5f * s_));
      break;
  }
}

void Painter::ArrowShape(ImVec2 p0, ImVec2 p1, const ArrowStyle& st) {
  const float dx = p1.x - p0.x, dy = p1.y - p0.y;
  const float len = std::hypot(dx, dy);
  if (len < 1e-3f) return;
  const float ux = dx / len, uy = dy / len;
  const float hl = std::min(st.head_length_px * s_, 0.6f * len);
  const float hw = st.head_width_px * s_ * (hl / (st.head_length_px * s_));
  const ImVec2 base(p1.x - ux * hl, p1.y - uy * hl);
  // Shaft stops a little inside the head so the butt end does not poke out.
  const ImVec2 shaft_end(p1.x - ux * hl * 0.8f, p1.y - uy * hl * 0.8f);
  if (len - hl > 0.0f) t_.Get(16, Pass::kBlend)->AddLine(p0, shaft_end, Col(st.color), st.width_px * s_);
  FillConvex({p1, ImVec2(base.x - uy * 0.5f * hw, base.y + ux * 0.5f * hw),
              ImVec2(base.x + uy * 0.5f * hw, base.y - ux * 0.5f * hw)},
             st.color);
}

void Painter::Text(ImVec2 anchor, const std::string& text, const TextStyle& st, float default_px) {
  if (text.empty()) return;
  const float px = (st.size_px > 0.0f ? st.size_px : default_px) * s_;
  const FontChoice fc = FontAtlas::Get().Choose(px, st.bold ? FontFace::kBold : FontFace::kRegular);
  const ImVec2 size = fc.font->CalcTextSizeA(fc.size_px, 1e30f, 0.0f, text.data(), text.data() + text.size());
  float x = anchor.x, y = anchor.y;
  if (st.h_align == HAlign::kCenter) x -= 0.5f * size.x;
  if (st.h_align == HAlign::kRight) x -= size.x;
  if (st.v_align == VAlign::kMiddle) y -= 0.5f * size.y;
  if (st.v_align == VAlign::kBottom) y -= size.y;
  if (st.vertical) {
    // Lay the text out horizontally at the screen origin (ImGui culls glyphs outside the
    // current clip rect, so it must be laid out on screen), then rotate the quads 90° CCW
    // and move them so the anchor lands on `anchor`.
    const ImVec2 pivot(std::round(anchor.x), std::round(anchor.y));
    const float ox = std::round(x - anchor.x), oy = std::round(y - anchor.y);
    const ImVec2 origin(std::round(-ox), std::round(-oy));  // where the anchor sits unrotated
    const ImVec2 at(0.0f, 0.0f);                            // text top-left, unrotated
    ImDrawList* dl = t_.Get(static_cast<int>(text.size()) * 4 + 8, Pass::kText);
    dl->PushClipRectFullScreen();
    const int v0 = dl->VtxBuffer.Size;
    if (st.background.a > 0) {
      const float p = st.padding_px * s_;
      dl->AddRectFilled(ImVec2(at.x - p, at.y - p), ImVec2(at.x + size.x + p, at.y + size.y + p),
                        Col(st.background));
    }
    dl->AddText(fc.font, fc.size_px, at, Col(st.color), text.data(), text.data() + text.size());
    dl->PopClipRect();
    for (int i = v0; i < dl->VtxBuffer.Size; ++i) {
      ImVec2& v = dl->VtxBuffer[i].pos;
      const float rx = v.x - origin.x, ry = v.y - origin.y;
      v = ImVec2(pivot.x + ry, pivot.y - rx);
    }
    return;
  }
  const ImVec2 pos(std::round(x), std::round(y));
  ImDrawList* dl = t_.Get(static_cast<int>(text.size()) * 4 + 8, Pass::kText);
  if (st.background.a > 0) {
    const float p = st.padding_px * s_;
    dl->AddRectFilled(ImVec2(pos.x - p, pos.y - p), ImVec2(pos.x + size.x + p, pos.y + size.y + p),
                      Col(st.background));
  }
  dl->AddText(fc.font, fc.size_px, pos, Col(st.color), text.data(), text.data() + text.size());
}

// ---- figure ---------------------------------------------------------------------------------

void Painter::Paint(const Figure& f) {
  theme_ = &f.theme();
  background_ = f.options().background;
  for (const auto& r : f.rects_)
    FillRect(ImVec2(r.rect.x0 * s_, r.rect.y0 * s_), ImVec2(r.rect.x1 * s_, r.rect.y1 * s_), r.fill);
  for (const auto& a : f.axes_) PaintAxes(*a);
  if (!f.title_.empty()) {
    TextStyle st;
    st.size_px = theme_->suptitle_px;
    st.h_align = HAlign::kCenter;
    st.v_align = VAlign::kTop;
    st.bold = true;
    Text(ImVec2(0.5f * f.width_ * s_, theme_->pad_px * s_), f.title_, st, st.size_px);
  }
  for (const auto& t : f.texts_) Text(ImVec2(t.x * s_, t.y * s_), t.text, t.style, theme_->text_px);
}

void Painter::PaintAxes(const Axes& a) {
  const Theme& th = *theme_;
  const PixelRect b = a.box_;
  // Skip a face equal to the figure background: it would only cost llvmpipe fill time.
  if (a.face_.a > 0 && !(a.face_ == background_))
    FillRect(ImVec2(b.x0 * s_, b.y0 * s_), ImVec2(b.x1 * s_, b.y1 * s_), a.face_);
  // Grid under the data.
  if (a.frame_) {
    float lo, hi;
    if (a.x_.grid) {
      for (double v : a.x_ticks_.values) {
        Snap(a.ToPixel(v, 0).x, th.grid_width_px, &lo, &hi);
        FillRect(ImVec2(lo, b.y0 * s_), ImVec2(hi, b.y1 * s_), palette::kGrid);
      }
    }
    if (a.y_.grid) {
      for (double v : a.y_ticks_.values) {
        Snap(a.ToPixel(0, v).y, th.grid_width_px, &lo, &hi);
        FillRect(ImVec2(b.x0 * s_, lo), ImVec2(b.x1 * s_, hi), palette::kGrid);
      }
    }
  }
  if (a.clip_) t_.PushClip(ImVec4(b.x0 * s_, b.y0 * s_, b.x1 * s_, b.y1 * s_));
  for (const Axes::Item& item : a.items_) PaintItem(a, item);
  if (a.clip_) t_.PopClip();
  PaintFrame(a);
  PaintLegend(a);
}

void Painter::PaintItem(const Axes& a, const Axes::Item& item) {
  const Theme& th = *theme_;
  auto px = [&](double x, double y) {
    const PixelPoint p = a.ToPixel(x, y);
    return ImVec2(p.x * s_, p.y * s_);
  };
  auto width = [&](float w) { return w > 0.0f ? w : th.line_width_px; };
  std::visit(
      [&](const auto& it) {
        using T = std::decay_t<decltype(it)>;
        if constexpr (std::is_same_v<T, Axes::LineItem>) {
          std::vector<ImVec2> run;
          run.reserve(it.x.size());
          for (std::size_t i = 0; i <= it.x.size(); ++i) {
            const bool ok = i < it.x.size() && std::isfinite(it.x[i]) && std::isfinite(it.y[i]);
            if (ok) {
              run.push_back(px(it.x[i], it.y[i]));
            } else {
              Polyline(run, it.style.color, width(it.style.width_px), it.style.dash);
              run.clear();
            }
          }
        } else if constexpr (std::is_same_v<T, Axes::BandItem>) {
          const ImU32 col = Col(it.style.color);
          const ImVec2 uv = FontAtlas::Get().atlas().TexUvWhitePixel;
          const std::size_t n = it.x.size();
          auto finite = [&](std::size_t k) {
            return std::isfinite(it.x[k]) && std::isfinite(it.lo[k]) && std::isfinite(it.hi[k]);
          };
          std::size_t i = 0;
          while (i < n) {
            if (!finite(i)) {
              ++i;
              continue;
            }
            // A finite run [i, j) (at most 8000 points), one non-AA triangle strip: no seams.
            std::size_t j = i;
            while (j < n && j - i < 8000 && finite(j)) ++j;
            if (j - i >= 2 && it.style.color.a > 0) {
              std::vector<ImVec2> lo_px, hi_px;
              lo_px.reserve(j - i);
              hi_px.reserve(j - i);
              for (std::size_t k = i; k < j; ++k) {
                lo_px.push_back(px(it.x[k], it.lo[k]));
                hi_px.push_back(px(it.x[k], it.hi[k]));
              }
              const std::vector<std::size_t> keep = SimplifyIndices({&lo_px, &hi_px}, 0.5f * s_);
              const int m = static_cast<int>(keep.size());
              // Non-AA triangles: an opaque colour needs no blending.
              ImDrawList* dl = t_.Get(2 * m, it.style.color.a == 255 ? Pass::kOpaque : Pass::kBlend);
              dl->PrimReserve(6 * (m - 1), 2 * m);
              const auto base = static_cast<ImDrawIdx>(dl->_VtxCurrentIdx);
              for (std::size_t k : keep) {
                dl->PrimWriteVtx(lo_px[k], uv, col);
                dl->PrimWriteVtx(hi_px[k], uv, col);
              }
              for (int k = 0; k + 1 < m; ++k) {
                const auto q = static_cast<ImDrawIdx>(base + 2 * k);
                dl->PrimWriteIdx(q);
                dl->PrimWriteIdx(static_cast<ImDrawIdx>(q + 1));
                dl->PrimWriteIdx(static_cast<ImDrawIdx>(q + 3));
                dl->PrimWriteIdx(q);
                dl->PrimWriteIdx(static_cast<ImDrawIdx>(q + 3));
                dl->PrimWriteIdx(static_cast<ImDrawIdx>(q + 2));
              }
            }
            if (it.style.edge.a > 0 && j - i >= 2) {
              std::vector<ImVec2> lo, hi;
              for (std::size_t k = i; k < j; ++k) {
                lo.push_back(px(it.x[k], it.lo[k]));
                hi.push_back(px(it.x[k], it.hi[k]));
              }
              Segments(lo, it.style.edge, it.style.edge_width_px * s_, false);
              Segments(hi, it.style.edge, it.style.edge_width_px * s_, false);
            }
            // Continue a size-limited run from its last point so the strips join.
            i = (j < n && finite(j) && j - i >= 2) ? j - 1 : j;
          }
        } else if constexpr (std::is_same_v<T, Axes::ScatterItem>) {
          for (std::size_t i = 0; i < it.x.size(); ++i) {
            if (std::isfinite(it.x[i]) && std::isfinite(it.y[i])) Marker(px(it.x[i], it.y[i]), it.style);
          }
        } else if constexpr (std::is_same_v<T, Axes::ErrorItem>) {
          const float w = width(it.style.width_px) * s_;
          for (std::size_t i = 0; i < it.x.size(); ++i) {
            if (!std::isfinite(it.x[i]) || !std::isfinite(it.lo[i]) || !std::isfinite(it.hi[i])) continue;
            const ImVec2 p = px(it.x[i], it.lo[i]), q = px(it.x[i], it.hi[i]);
            const float c = it.cap_px * s_;
            ImDrawList* dl = t_.Get(40, Pass::kBlend);
            dl->AddLine(p, q, Col(it.style.color), w);
            dl->AddLine(ImVec2(p.x - c, p.y), ImVec2(p.x + c, p.y), Col(it.style.color), w);
            dl->AddLine(ImVec2(q.x - c, q.y), ImVec2(q.x + c, q.y), Col(it.style.color), w);
          }
        } else if constexpr (std::is_same_v<T, Axes::BarsItem>) {
          for (std::size_t i = 0; i < it.heights.size(); ++i) {
            if (!std::isfinite(it.heights[i])) continue;
            const ImVec2 p = px(it.edges[i], it.baseline), q = px(it.edges[i + 1], it.heights[i]);
            FillRect(p, q, it.style.color);
            if (it.style.edge.a > 0) {
              Segments({ImVec2(p.x, p.y), ImVec2(p.x, q.y), ImVec2(q.x, q.y), ImVec2(q.x, p.y)},
                       it.style.edge, it.style.edge_width_px * s_, false);
            }
          }
        } else if constexpr (std::is_same_v<T, Axes::StripItem>) {
          for (std::size_t i = 0; i < it.colors.size(); ++i) {
            FillRect(px(it.edges[i], it.y0), px(it.edges[i + 1], it.y1), it.colors[i]);
          }
        } else if constexpr (std::is_same_v<T, Axes::RefLineItem>) {
          const PixelRect b = a.box_;
          std::vector<ImVec2> pts;
          if (it.horizontal) {
            const float y = px(0, it.value).y;
            pts = {ImVec2(b.x0 * s_, y), ImVec2(b.x1 * s_, y)};
          } else {
            const float x = px(it.value, 0).x;
            pts = {ImVec2(x, b.y0 * s_), ImVec2(x, b.y1 * s_)};
          }
          Polyline(pts, it.style.color, width(it.style.width_px), it.style.dash);
        } else if constexpr (std::is_same_v<T, Axes::ArrowItem>) {
          const ImVec2 p0 = px(it.x0, it.y0);
          const ImVec2 p1 = it.pixel_vector ? ImVec2(p0.x + static_cast<float>(it.x1) * s_,
                                                     p0.y - static_cast<float>(it.y1) * s_)
                                            : px(it.x1, it.y1);
          ArrowShape(p0, p1, it.style);
        } else if constexpr (std::is_same_v<T, Axes::TextItem>) {
          ImVec2 p;
          const PixelRect b = a.box_;
          if (it.space == Space::kData) {
            p = px(it.x, it.y);
          } else if (it.space == Space::kAxes) {
            p = ImVec2((b.x0 + static_cast<float>(it.x) * b.width()) * s_,
                       (b.y1 - static_cast<float>(it.y) * b.height()) * s_);
          } else {
            p = ImVec2((b.x0 + static_cast<float>(it.x)) * s_, (b.y0 + static_cast<float>(it.y)) * s_);
          }
          Text(p, it.text, it.style, th.text_px);
        } else if constexpr (std::is_same_v<T, Axes::ShapeItem>) {
          std::vector<ImVec2> pts;
          for (std::size_t i = 0; i < it.x.size(); ++i) pts.push_back(px(it.x[i], it.y[i]));
          const bool rect = pts.size() == 4 && pts[0].y == pts[1].y && pts[1].x == pts[2].x &&
                            pts[2].y == pts[3].y && pts[3].x == pts[0].x;
          if (rect) {
            FillRect(pts[0], pts[2], it.style.fill);
          } else {
            FillConvex(pts, it.style.fill);
          }
          if (it.style.stroke.a > 0 && it.style.stroke_width_px > 0) {
            Segments(pts, it.style.stroke, it.style.stroke_width_px * s_, true);
          }
        }
      },
      item);
}

void Painter::PaintFrame(const Axes& a) {
  if (!a.frame_) return;
  const Theme& th = *theme_;
  const PixelRect b = a.box_;
  const float aw = th.axis_width_px, tl = th.tick_length_px * s_;
  float lo, hi;
  // Spines: centred on the box edges, whole pixels.
  Snap(b.x0, aw, &lo, &hi);
  const float left0 = lo;
  FillRect(ImVec2(lo, b.y0 * s_), ImVec2(hi, (b.y1 + aw) * s_), palette::kAxis);
  Snap(b.x1, aw, &lo, &hi);
  FillRect(ImVec2(lo, b.y0 * s_), ImVec2(hi, (b.y1 + aw) * s_), palette::kAxis);
  Snap(b.y0, aw, &lo, &hi);
  FillRect(ImVec2(left0, lo), ImVec2((b.x1 + aw) * s_, hi), palette::kAxis);
  Snap(b.y1, aw, &lo, &hi);
  const float bottom1 = hi;
  FillRect(ImVec2(left0, lo), ImVec2((b.x1 + aw) * s_, hi), palette::kAxis);
  // Ticks (outward) and labels.
  TextStyle ts;
  ts.size_px = th.tick_label_px;
  const float gap = 0.5f * th.pad_px * s_;
  for (std::size_t i = 0; i < a.x_ticks_.values.size(); ++i) {
    const float x = a.ToPixel(a.x_ticks_.values[i], 0).x;
    Snap(x, aw, &lo, &hi);
    FillRect(ImVec2(lo, bottom1), ImVec2(hi, bottom1 + tl), palette::kAxis);
    if (a.x_.show_tick_labels) {
      ts.h_align = HAlign::kCenter;
      ts.v_align = VAlign::kTop;
      Text(ImVec2(0.5f * (lo + hi), bottom1 + tl + gap), a.x_ticks_.labels[i], ts, th.tick_label_px);
    }
  }
  for (std::size_t i = 0; i < a.y_ticks_.values.size(); ++i) {
    const float y = a.ToPixel(0, a.y_ticks_.values[i]).y;
    Snap(y, aw, &lo, &hi);
    FillRect(ImVec2(left0 - tl, lo), ImVec2(left0, hi), palette::kAxis);
    if (a.y_.show_tick_labels) {
      ts.h_align = HAlign::kRight;
      ts.v_align = VAlign::kMiddle;
      Text(ImVec2(left0 - tl - gap, 0.5f * (lo + hi)), a.y_ticks_.labels[i], ts, th.tick_label_px);
    }
  }
  const bool xl = a.x_.show_tick_labels && !a.x_ticks_.values.empty();
  const bool yl = a.y_.show_tick_labels && !a.y_ticks_.values.empty();
  const float pad = th.pad_px * s_;
  const float xrow = bottom1 + tl + (xl ? th.tick_label_px * s_ + gap : 0.0f) + gap;
  TextStyle ls;
  ls.size_px = th.axis_label_px;
  if (!a.x_.label.empty()) {
    ls.h_align = HAlign::kCenter;
    ls.v_align = VAlign::kTop;
    Text(ImVec2(0.5f * (b.x0 + b.x1) * s_, xrow), a.x_.label, ls, th.axis_label_px);
  }
  if (xl && a.x_ticks_.exponent != 0) {
    ts.h_align = HAlign::kRight;
    ts.v_align = VAlign::kTop;
    Text(ImVec2(b.x1 * s_, xrow), MultiplierLabel(a.x_ticks_.exponent), ts, th.tick_label_px);
  }
  if (!a.y_.label.empty()) {
    ls.h_align = HAlign::kCenter;
    ls.v_align = VAlign::kMiddle;
    ls.vertical = true;
    Text(ImVec2((a.cell_.x0 + th.pad_px + 0.5f * th.axis_label_px) * s_, 0.5f * (b.y0 + b.y1) * s_),
         a.y_.label, ls, th.axis_label_px);
  }
  if (yl && a.y_ticks_.exponent != 0) {
    ts.h_align = HAlign::kLeft;
    ts.v_align = VAlign::kBottom;
    Text(ImVec2(b.x0 * s_, b.y0 * s_ - gap), MultiplierLabel(a.y_ticks_.exponent), ts, th.tick_label_px);
  }
  if (!a.title_.empty()) {
    TextStyle st;
    st.size_px = th.title_px;
    st.h_align = HAlign::kCenter;
    st.v_align = VAlign::kBottom;
    Text(ImVec2(0.5f * (b.x0 + b.x1) * s_, b.y0 * s_ - pad), a.title_, st, th.title_px);
  }
  if (!a.panel_label_.empty()) {
    TextStyle st;
    st.size_px = th.panel_label_px;
    st.bold = true;
    st.h_align = HAlign::kLeft;
    st.v_align = VAlign::kBottom;
    Text(ImVec2((a.cell_.x0 + th.pad_px) * s_, b.y0 * s_ - pad), a.panel_label_, st, th.panel_label_px);
  }
}

void Painter::PaintLegend(const Axes& a) {
  if (!a.legend_box_ || !a.legend_) return;
  const Theme& th = *theme_;
  const float px = a.legend_->font_px > 0 ? a.legend_->font_px : th.legend_px;
  const PixelRect r = a.legend_box_.value();
  if (a.legend_->frame) {
    FillRect(ImVec2(r.x0 * s_, r.y0 * s_), ImVec2(r.x1 * s_, r.y1 * s_), palette::kWhite.WithAlpha(0.92));
    float lo, hi;
    const Color fc = palette::kLegendFrame;
    Snap(r.x0, 1.0f, &lo, &hi);
    FillRect(ImVec2(lo, r.y0 * s_), ImVec2(hi, r.y1 * s_), fc);
    Snap(r.x1, 1.0f, &lo, &hi);
    FillRect(ImVec2(lo, r.y0 * s_), ImVec2(hi, r.y1 * s_), fc);
    Snap(r.y0, 1.0f, &lo, &hi);
    FillRect(ImVec2(r.x0 * s_, lo), ImVec2(r.x1 * s_ + 1.0f * s_, hi), fc);
    Snap(r.y1, 1.0f, &lo, &hi);
    FillRect(ImVec2(r.x0 * s_, lo), ImVec2(r.x1 * s_ + 1.0f * s_, hi), fc);
  }
  const float swatch = 2.0f * px, gap = 0.5f * px, row_h = 1.45f * px, pad = 0.6f * px;
  const int cols = a.legend_->columns;
  // Column widths as in Axes::PlaceLegend.
  struct Entry {
    const Axes::Item* item;
    const std::string* label;
  };
  std::vector<Entry> entries;
  for (const Axes::Item& item : a.items_) {
    std::visit(
        [&](const auto& it) {
          using T = std::decay_t<decltype(it)>;
          if constexpr (!std::is_same_v<T, Axes::StripItem> && !std::is_same_v<T, Axes::TextItem>) {
            if (!it.style.label.empty()) entries.push_back({&item, &it.style.label});
          }
        },
        item);
  }
  const int ncols = std::min<int>(cols, static_cast<int>(entries.size()));
  std::vector<float> col_w(ncols, 0.0f);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    col_w[i % ncols] = std::max(col_w[i % ncols], swatch + gap + MeasureText(*entries[i].label, px).x);
  }
  TextStyle ts;
  ts.size_px = px;
  ts.v_align = VAlign::kMiddle;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int c = static_cast<int>(i) % ncols, row = static_cast<int>(i) / ncols;
    float x = r.x0 + pad;
    for (int k = 0; k < c; ++k) x += col_w[k] + 1.2f * px;
    const float yc = r.y0 + pad + 0.5f * px + static_cast<float>(row) * row_h;
    const ImVec2 l0(x * s_, yc * s_), l1((x + swatch) * s_, yc * s_), mid((x + 0.5f * swatch) * s_, yc * s_);
    std::visit(
        [&](const auto& it) {
          using T = std::decay_t<decltype(it)>;
          const float w = [&] {
            if constexpr (requires { it.style.width_px; }) {
              return it.style.width_px > 0 ? it.style.width_px : th.line_width_px;
            } else {
              return th.line_width_px;
            }
          }();
          if constexpr (std::is_same_v<T, Axes::LineItem> || std::is_same_v<T, Axes::RefLineItem>) {
            Polyline({l0, l1}, it.style.color, w, it.style.dash);
          } else if constexpr (std::is_same_v<T, Axes::ErrorItem>) {
            ImDrawList* dl = t_.Get(30, Pass::kBlend);
            const float h = 0.45f * px * s_;
            dl->AddLine(ImVec2(mid.x, mid.y - h), ImVec2(mid.x, mid.y + h), Col(it.style.color), w * s_);
            dl->AddLine(ImVec2(mid.x - 0.3f * h, mid.y - h), ImVec2(mid.x + 0.3f * h, mid.y - h),
                        Col(it.style.color), w * s_);
            dl->AddLine(ImVec2(mid.x - 0.3f * h, mid.y + h), ImVec2(mid.x + 0.3f * h, mid.y + h),
                        Col(it.style.color), w * s_);
          } else if constexpr (std::is_same_v<T, Axes::BandItem> || std::is_same_v<T, Axes::BarsItem>) {
            const float h = 0.38f * px * s_;
            FillRect(ImVec2(l0.x, l0.y - h), ImVec2(l1.x, l1.y + h), it.style.color);
            if (it.style.edge.a > 0) {
              Segments({ImVec2(l0.x, l0.y - h), ImVec2(l1.x, l1.y - h), ImVec2(l1.x, l1.y + h),
                        ImVec2(l0.x, l0.y + h)},
                       it.style.edge, it.style.edge_width_px * s_, true);
            }
          } else if constexpr (std::is_same_v<T, Axes::ScatterItem>) {
            Marker(mid, it.style);
          } else if constexpr (std::is_same_v<T, Axes::ArrowItem>) {
            ArrowShape(l0, l1, it.style);
          } else if constexpr (std::is_same_v<T, Axes::ShapeItem>) {
            const float h = 0.38f * px * s_;
            std::vector<ImVec2> q = {ImVec2(l0.x, l0.y - h), ImVec2(l1.x, l1.y - h), ImVec2(l1.x, l1.y + h),
                                     ImVec2(l0.x, l0.y + h)};
            FillRect(q[0], q[2], it.style.fill);
            if (it.style.stroke.a > 0) Segments(q, it.style.stroke, it.style.stroke_width_px * s_, true);
          }
        },
        *entries[i].item);
    Text(ImVec2((x + swatch + gap) * s_, yc * s_), *entries[i].label, ts, px);
  }
}

}  // namespace fasp::render::internal
