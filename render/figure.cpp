// Figure, Axes and layout (see figure.h). Layout measures text with the shared DejaVu
// atlas, so plot boxes are exact without rendering. No paper equations.
#include "render/figure.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "render/fonts_internal.h"

namespace fasp::render {

using internal::FontAtlas;
using internal::FontFace;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

float TextWidth(const std::string& s, float px, bool bold = false) {
  return FontAtlas::Get().Measure(s, px, bold ? FontFace::kBold : FontFace::kRegular).x;
}

std::string Num(double v) {
  return std::to_string(v);
}

void CheckSizes(const char* what, std::size_t a, std::size_t b) {
  if (a != b) {
    throw std::invalid_argument(std::string(what) + ": sizes differ (" + std::to_string(a) + " vs " +
                                std::to_string(b) + ")");
  }
}

void CheckLimits(const char* what, double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo == hi) {
    throw std::invalid_argument(std::string(what) + ": [" + Num(lo) + ", " + Num(hi) +
                                "] must be finite with lo != hi");
  }
}

std::vector<double> Copy(std::span<const double> s) {
  return {s.begin(), s.end()};
}

struct Extent {
  double lo = kInf, hi = -kInf;
  void Add(double v) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  void Add(const std::vector<double>& v) {
    for (double d : v) Add(d);
  }
  bool empty() const { return lo > hi; }
};

}  // namespace

// ---- Theme ---------------------------------------------------------------------------

Theme Theme::Screen() {
  return Theme{};
}

Theme Theme::Paper() {
  Theme t;
  t.tick_label_px = 19.0f;
  t.axis_label_px = 21.0f;
  t.title_px = 22.0f;
  t.legend_px = 18.0f;
  t.panel_label_px = 22.0f;
  t.suptitle_px = 24.0f;
  t.text_px = 18.0f;
  t.axis_width_px = 1.25f;
  t.grid_width_px = 1.0f;
  t.tick_length_px = 6.0f;
  t.pad_px = 8.0f;
  t.line_width_px = 2.25f;
  return t;
}

Theme Theme::Scaled(float s) const {
  if (!(s > 0.0f)) throw std::invalid_argument("Theme::Scaled: s = " + Num(s) + "; must be > 0");
  Theme t = *this;
  for (float* f :
       {&t.tick_label_px, &t.axis_label_px, &t.title_px, &t.legend_px, &t.panel_label_px, &t.suptitle_px,
        &t.text_px, &t.axis_width_px, &t.grid_width_px, &t.tick_length_px, &t.pad_px, &t.line_width_px}) {
    *f *= s;
  }
  return t;
}

// ---- Axes: configuration ----------------------------------------------------------------

Axes::Axes(PixelRect cell, const Theme* theme) : cell_(cell), theme_(theme) {
  y_.margin = 0.05;
  box_ = cell;
}

Axes& Axes::SetXLimits(double lo, double hi) {
  CheckLimits("Axes::SetXLimits", lo, hi);
  x_.limits = Limits{lo, hi};
  return *this;
}
Axes& Axes::SetYLimits(double lo, double hi) {
  CheckLimits("Axes::SetYLimits", lo, hi);
  y_.limits = Limits{lo, hi};
  return *this;
}
Axes& Axes::SetMargins(double x_fraction, double y_fraction) {
  if (!(x_fraction >= 0.0 && x_fraction < 1.0) || !(y_fraction >= 0.0 && y_fraction < 1.0)) {
    throw std::invalid_argument("Axes::SetMargins: (" + Num(x_fraction) + ", " + Num(y_fraction) +
                                ") must be in [0, 1)");
  }
  x_.margin = x_fraction;
  y_.margin = y_fraction;
  return *this;
}
Axes& Axes::SetXLabel(std::string label) {
  x_.label = std::move(label);
  return *this;
}
Axes& Axes::SetYLabel(std::string label) {
  y_.label = std::move(label);
  return *this;
}
Axes& Axes::SetTitle(std::string title) {
  title_ = std::move(title);
  return *this;
}
Axes& Axes::SetPanelLabel(std::string label) {
  panel_label_ = std::move(label);
  return *this;
}
Axes& Axes::SetGrid(bool x, bool y) {
  x_.grid = x;
  y_.grid = y;
  return *this;
}
Axes& Axes::SetXTicks(std::vector<double> values, std::vector<std::string> labels) {
  if (!labels.empty()) CheckSizes("Axes::SetXTicks", values.size(), labels.size());
  x_.tick_values = std::move(values);
  x_.tick_labels = std::move(labels);
  return *this;
}
Axes& Axes::SetYTicks(std::vector<double> values, std::vector<std::string> labels) {
  if (!labels.empty()) CheckSizes("Axes::SetYTicks", values.size(), labels.size());
  y_.tick_values = std::move(values);
  y_.tick_labels = std::move(labels);
  return *this;
}
Axes& Axes::ShowXTickLabels(bool show) {
  x_.show_tick_labels = show;
  return *this;
}
Axes& Axes::ShowYTickLabels(bool show) {
  y_.show_tick_labels = show;
  return *this;
}
Axes& Axes::SetFrame(bool show) {
  frame_ = show;
  return *this;
}
Axes& Axes::SetEqualAspect(bool equal) {
  equal_aspect_ = equal;
  return *this;
}
Axes& Axes::SetClip(bool clip) {
  clip_ = clip;
  return *this;
}
Axes& Axes::SetFaceColor(Color color) {
  face_ = color;
  return *this;
}

// ---- Axes: artists ------------------------------------------------------------------------

Axes& Axes::Line(std::span<const double> x, std::span<const double> y, const LineStyle& style) {
  CheckSizes("Axes::Line", x.size(), y.size());
  items_.emplace_back(LineItem{Copy(x), Copy(y), style});
  return *this;
}

Axes& Axes::Band(std::span<const double> x, std::span<const double> lower, std::span<const double> upper,
                 const FillStyle& style) {
  CheckSizes("Axes::Band lower", x.size(), lower.size());
  CheckSizes("Axes::Band upper", x.size(), upper.size());
  items_.emplace_back(BandItem{Copy(x), Copy(lower), Copy(upper), style});
  return *this;
}

Axes& Axes::Scatter(std::span<const double> x, std::span<const double> y, const MarkerStyle& style) {
  CheckSizes("Axes::Scatter", x.size(), y.size());
  items_.emplace_back(ScatterItem{Copy(x), Copy(y), style});
  return *this;
}

Axes& Axes::ErrorBars(std::span<const double> x, std::span<const double> lower, std::span<const double> upper,
                      const LineStyle& style, float cap_px) {
  CheckSizes("Axes::ErrorBars lower", x.size(), lower.size());
  CheckSizes("Axes::ErrorBars upper", x.size(), upper.size());
  items_.emplace_back(ErrorItem{Copy(x), Copy(lower), Copy(upper), style, cap_px});
  return *this;
}

Axes& Axes::Bars(std::span<const double> edges, std::span<const double> heights, const FillStyle& style,
                 double baseline) {
  if (edges.size() != heights.size() + 1) {
    throw std::invalid_argument("Axes::Bars: edges has " + std::to_string(edges.size()) +
                                " values; need heights.size() + 1 = " + std::to_string(heights.size() + 1));
  }
  items_.emplace_back(BarsItem{Copy(edges), Copy(heights), style, baseline});
  return *this;
}

Axes& Axes::ColorStrip(std::span<const double> edges, std::span<const Color> colors, double y0, double y1) {
  if (edges.size() != colors.size() + 1) {
    throw std::invalid_argument("Axes::ColorStrip: edges has " + std::to_string(edges.size()) +
                                " values; need colors.size() + 1 = " + std::to_string(colors.size() + 1));
  }
  items_.emplace_back(StripItem{Copy(edges), {colors.begin(), colors.end()}, y0, y1});
  return *this;
}

Axes& Axes::HLine(double y, const LineStyle& style) {
  items_.emplace_back(RefLineItem{true, y, style});
  return *this;
}
Axes& Axes::VLine(double x, const LineStyle& style) {
  items_.emplace_back(RefLineItem{false, x, style});
  return *this;
}

Axes& Axes::Arrow(double x0, double y0, double x1, double y1, const ArrowStyle& style) {
  items_.emplace_back(ArrowItem{x0, y0, x1, y1, false, style});
  return *this;
}

Axes& Axes::ArrowPx(double x, double y, float dx_px, float dy_px, const ArrowStyle& style) {
  items_.emplace_back(ArrowItem{x, y, dx_px, dy_px, true, style});
  return *this;
}

Axes& Axes::Text(double x, double y, std::string text, const TextStyle& style, Space space) {
  items_.emplace_back(TextItem{x, y, std::move(text), style, space});
  return *this;
}

Axes& Axes::Rect(double x0, double y0, double x1, double y1, const ShapeStyle& style) {
  items_.emplace_back(ShapeItem{{x0, x1, x1, x0}, {y0, y0, y1, y1}, style});
  return *this;
}

Axes& Axes::Polygon(std::span<const double> x, std::span<const double> y, const ShapeStyle& style) {
  CheckSizes("Axes::Polygon", x.size(), y.size());
  if (x.size() < 3) {
    throw std::invalid_argument("Axes::Polygon: " + std::to_string(x.size()) + " points; need at least 3");
  }
  items_.emplace_back(ShapeItem{Copy(x), Copy(y), style});
  return *this;
}

Axes& Axes::Legend(const LegendOptions& options) {
  if (options.columns < 1) {
    throw std::invalid_argument("LegendOptions.columns = " + std::to_string(options.columns) +
                                "; must be >= 1");
  }
  legend_ = options;
  return *this;
}

// ---- Axes: layout ----------------------------------------------------------------------------

PixelPoint Axes::ToPixel(double x, double y) const {
  const double fx = (x - x_lim_.lo) / (x_lim_.hi - x_lim_.lo);
  const double fy = (y - y_lim_.lo) / (y_lim_.hi - y_lim_.lo);
  return PixelPoint{static_cast<float>(box_.x0 + fx * box_.width()),
                    static_cast<float>(box_.y1 - fy * box_.height())};
}

void Axes::ResolveLimits(bool x_axis, Limits* out) const {
  const AxisSpec& spec = x_axis ? x_ : y_;
  if (spec.limits) {
    *out = *spec.limits;
    return;
  }
  Extent e;
  for (const Item& item : items_) {
    std::visit(
        [&](const auto& it) {
          using T = std::decay_t<decltype(it)>;
          if constexpr (std::is_same_v<T, LineItem> || std::is_same_v<T, ScatterItem> ||
                        std::is_same_v<T, ShapeItem>) {
            e.Add(x_axis ? it.x : it.y);
          } else if constexpr (std::is_same_v<T, BandItem> || std::is_same_v<T, ErrorItem>) {
            if (x_axis) {
              e.Add(it.x);
            } else {
              e.Add(it.lo);
              e.Add(it.hi);
            }
          } else if constexpr (std::is_same_v<T, BarsItem>) {
            if (x_axis) {
              e.Add(it.edges);
            } else {
              e.Add(it.heights);
              e.Add(it.baseline);
            }
          } else if constexpr (std::is_same_v<T, StripItem>) {
            if (x_axis) {
              e.Add(it.edges);
            } else {
              e.Add(it.y0);
              e.Add(it.y1);
            }
          } else if constexpr (std::is_same_v<T, RefLineItem>) {
            if (it.horizontal != x_axis) e.Add(it.value);
          } else if constexpr (std::is_same_v<T, ArrowItem>) {
            e.Add(x_axis ? it.x0 : it.y0);
            if (!it.pixel_vector) e.Add(x_axis ? it.x1 : it.y1);
          }
        },
        item);
  }
  if (e.empty()) {
    *out = Limits{0.0, 1.0};
    return;
  }
  double lo = e.lo, hi = e.hi;
  if (hi - lo <= 1e-12 * std::max(std::fabs(lo), std::fabs(hi)) || hi == lo) {
    const double half = lo == 0.0 ? 1.0 : 0.1 * std::fabs(lo);
    lo -= half;
    hi += half;
  }
  const double m = spec.margin * (hi - lo);
  *out = Limits{lo - m, hi + m};
}

TickSet Axes::MakeTicks(const AxisSpec& spec, const Limits& lim, float length_px, bool x_axis) const {
  const double lo = std::min(lim.lo, lim.hi), hi = std::max(lim.lo, lim.hi);
  const float px = theme_->tick_label_px;
  if (spec.tick_values) {
    TickSet t;
    std::vector<double> v;
    std::vector<std::string> l;
    for (std::size_t i = 0; i < spec.tick_values->size(); ++i) {
      const double d = (*spec.tick_values)[i];
      if (d >= lo - 1e-9 * (hi - lo) && d <= hi + 1e-9 * (hi - lo)) {
        v.push_back(d);
        if (!spec.tick_labels.empty()) l.push_back(spec.tick_labels[i]);
      }
    }
    if (spec.tick_labels.empty()) {
      double min_gap = kInf;
      for (std::size_t i = 1; i < v.size(); ++i) min_gap = std::min(min_gap, std::fabs(v[i] - v[i - 1]));
      const int dec = std::isfinite(min_gap) && min_gap > 0
                          ? std::max(0, -static_cast<int>(std::floor(std::log10(min_gap) + 1e-9)))
                          : 0;
      for (double d : v) l.push_back(FormatTickValue(d, dec));
    }
    t.values = std::move(v);
    t.labels = std::move(l);
    t.step = t.values.size() > 1 ? t.values[1] - t.values[0] : 0.0;
    return t;
  }
  // Aim for about one tick per 100 px (x) / 45 px (y) at the screen theme's font size, at
  // least 3 ticks where labels fit, and never colliding labels.
  const float unit = (x_axis ? 100.0f : 45.0f) * px / 13.0f;
  auto fits = [&](const TickSet& ts) {
    if (ts.values.size() <= 2) return true;
    if (!x_axis) return static_cast<float>(ts.values.size()) * 1.8f * px <= length_px;
    float w = 0.0f;
    for (const auto& s : ts.labels) w = std::max(w, TextWidth(s, px));
    return static_cast<float>(ts.values.size()) * (w + 1.2f * px) <= length_px;
  };
  int target = std::clamp(static_cast<int>(std::lround(length_px / unit)) + 1, 3, 11);
  TickSet t = NiceTicks(lo, hi, target);
  while (!fits(t) && target > 2) t = NiceTicks(lo, hi, --target);
  while (t.values.size() < 3 && target < 12) {
    TickSet denser = NiceTicks(lo, hi, ++target);
    if (!fits(denser)) break;
    if (denser.values.size() > t.values.size()) t = std::move(denser);
  }
  return t;
}

void Axes::ComputeInsets(float in[4]) const {
  const Theme& t = *theme_;
  const float pad = t.pad_px;
  const bool xl = frame_ && x_.show_tick_labels && !x_ticks_.values.empty();
  const bool yl = frame_ && y_.show_tick_labels && !y_ticks_.values.empty();
  float ytick_w = 0.0f;
  if (yl) {
    for (const auto& s : y_ticks_.labels) ytick_w = std::max(ytick_w, TextWidth(s, t.tick_label_px));
  }
  // Left.
  in[0] = pad + (y_.label.empty() ? 0.0f : t.axis_label_px + pad) +
          (frame_ ? t.tick_length_px + (yl ? ytick_w + 0.5f * pad : 0.0f) : 0.0f);
  // Top: the tallest of title, panel label and the y multiplier; else half a tick label.
  float top_row = 0.0f;
  if (!title_.empty()) top_row = std::max(top_row, t.title_px + pad);
  if (!panel_label_.empty()) top_row = std::max(top_row, t.panel_label_px + pad);
  if (yl && y_ticks_.exponent != 0) top_row = std::max(top_row, t.tick_label_px + pad);
  in[1] = pad + std::max(top_row, yl ? 0.5f * t.tick_label_px : 0.0f);
  // Right: half of the last x tick label may overhang.
  float overhang = 0.0f;
  if (xl) overhang = 0.5f * TextWidth(x_ticks_.labels.back(), t.tick_label_px);
  in[2] = pad + overhang;
  // Bottom.
  const bool x_row = !x_.label.empty() || (xl && x_ticks_.exponent != 0);
  in[3] = pad + (frame_ ? t.tick_length_px + (xl ? t.tick_label_px + 0.5f * pad : 0.0f) : 0.0f) +
          (x_row ? t.axis_label_px + 0.5f * pad : 0.0f);
}

void Axes::FinishLayout(PixelRect box) {
  box_ = box;
  if (equal_aspect_ && box.width() > 0 && box.height() > 0) {
    const double xs = std::fabs(x_lim_.hi - x_lim_.lo) / box.width();
    const double ys = std::fabs(y_lim_.hi - y_lim_.lo) / box.height();
    const double s = std::max(xs, ys);  // data units per pixel, common to both axes
    auto grow = [](Limits& l, double span) {
      const double c = 0.5 * (l.lo + l.hi);
      const double sign = l.hi >= l.lo ? 1.0 : -1.0;
      l.lo = c - sign * 0.5 * span;
      l.hi = c + sign * 0.5 * span;
    };
    grow(x_lim_, s * box.width());
    grow(y_lim_, s * box.height());
  }
  x_ticks_ = MakeTicks(x_, x_lim_, box.width(), true);
  y_ticks_ = MakeTicks(y_, y_lim_, box.height(), false);
  PlaceLegend();
}

// The legend box: entry rows of [swatch, text], padded; placed in the corner that
// covers the fewest sampled data pixels (kBest) or the requested one.
void Axes::PlaceLegend() {
  legend_box_.reset();
  if (!legend_) return;
  const Theme& t = *theme_;
  const float px = legend_->font_px > 0 ? legend_->font_px : t.legend_px;
  std::vector<float> widths;
  auto label_of = [](const Item& item) -> const std::string* {
    return std::visit(
        [](const auto& it) -> const std::string* {
          using T = std::decay_t<decltype(it)>;
          if constexpr (std::is_same_v<T, StripItem> || std::is_same_v<T, TextItem>) {
            return nullptr;
          } else {
            return it.style.label.empty() ? nullptr : &it.style.label;
          }
        },
        item);
  };
  for (const Item& item : items_) {
    if (const std::string* l = label_of(item)) widths.push_back(TextWidth(*l, px));
  }
  if (widths.empty()) return;
  const int cols = std::min<int>(legend_->columns, static_cast<int>(widths.size()));
  const int rows = (static_cast<int>(widths.size()) + cols - 1) / cols;
  const float swatch = 2.0f * px, gap = 0.5f * px, row_h = 1.45f * px, pad = 0.6f * px;
  std::vector<float> col_w(cols, 0.0f);
  for (std::size_t i = 0; i < widths.size(); ++i) {
    col_w[i % cols] = std::max(col_w[i % cols], swatch + gap + widths[i]);
  }
  float w = 2.0f * pad;
  for (float c : col_w) w += c;
  w += static_cast<float>(cols - 1) * 1.2f * px;
  const float h = 2.0f * pad + static_cast<float>(rows) * row_h - (row_h - px) * 0.5f;
  const float m = t.pad_px;
  auto at = [&](Corner c) {
    float x0 = box_.x1 - m - w, y0 = box_.y0 + m;
    switch (c) {
      case Corner::kUpperLeft:
        x0 = box_.x0 + m;
        break;
      case Corner::kLowerLeft:
        x0 = box_.x0 + m;
        y0 = box_.y1 - m - h;
        break;
      case Corner::kLowerRight:
        y0 = box_.y1 - m - h;
        break;
      case Corner::kUpperCenter:
        x0 = 0.5f * (box_.x0 + box_.x1 - w);
        break;
      case Corner::kLowerCenter:
        x0 = 0.5f * (box_.x0 + box_.x1 - w);
        y0 = box_.y1 - m - h;
        break;
      default:
        break;
    }
    return PixelRect{x0, y0, x0 + w, y0 + h};
  };
  if (legend_->corner != Corner::kBest) {
    legend_box_ = at(legend_->corner);
    return;
  }
  // Sample the data in pixels (vertices plus points every ~4 px along segments).
  std::vector<PixelPoint> pts;
  auto add_poly = [&](const std::vector<double>& xs, const std::vector<double>& ys) {
    PixelPoint prev{};
    bool have = false;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) {
        have = false;
        continue;
      }
      const PixelPoint p = ToPixel(xs[i], ys[i]);
      if (have) {
        const float d = std::hypot(p.x - prev.x, p.y - prev.y);
        const int n = std::min(200, static_cast<int>(d / 4.0f));
        for (int k = 1; k < n; ++k) {
          const float f = static_cast<float>(k) / static_cast<float>(n);
          pts.push_back({prev.x + f * (p.x - prev.x), prev.y + f * (p.y - prev.y)});
        }
      }
      pts.push_back(p);
      prev = p;
      have = true;
    }
  };
  for (const Item& item : items_) {
    std::visit(
        [&](const auto& it) {
          using T = std::decay_t<decltype(it)>;
          if constexpr (std::is_same_v<T, LineItem> || std::is_same_v<T, ShapeItem>) {
            add_poly(it.x, it.y);
          } else if constexpr (std::is_same_v<T, ScatterItem>) {
            for (std::size_t i = 0; i < it.x.size(); ++i) pts.push_back(ToPixel(it.x[i], it.y[i]));
          } else if constexpr (std::is_same_v<T, BandItem>) {
            add_poly(it.x, it.lo);
            add_poly(it.x, it.hi);
            std::vector<double> mid(it.x.size());
            for (std::size_t i = 0; i < mid.size(); ++i) mid[i] = 0.5 * (it.lo[i] + it.hi[i]);
            add_poly(it.x, mid);
          } else if constexpr (std::is_same_v<T, ErrorItem>) {
            for (std::size_t i = 0; i < it.x.size(); ++i) {
              add_poly({it.x[i], it.x[i]}, {it.lo[i], it.hi[i]});
            }
          } else if constexpr (std::is_same_v<T, BarsItem>) {
            for (std::size_t i = 0; i < it.heights.size(); ++i) {
              const double xm = 0.5 * (it.edges[i] + it.edges[i + 1]);
              add_poly({xm, xm}, {it.baseline, it.heights[i]});
            }
          }
        },
        item);
  }
  const Corner order[] = {Corner::kUpperRight, Corner::kUpperLeft,   Corner::kLowerRight,
                          Corner::kLowerLeft,  Corner::kUpperCenter, Corner::kLowerCenter};
  std::size_t best_count = std::numeric_limits<std::size_t>::max();
  for (Corner c : order) {
    const PixelRect r = at(c);
    std::size_t n = 0;
    for (const PixelPoint& p : pts) {
      if (p.x >= r.x0 - 2 && p.x <= r.x1 + 2 && p.y >= r.y0 - 2 && p.y <= r.y1 + 2) ++n;
    }
    if (n < best_count) {
      best_count = n;
      legend_box_ = r;
    }
  }
}

// ---- Figure --------------------------------------------------------------------------------

Figure::Figure(int width_px, int height_px, FigureOptions options)
    : width_(width_px), height_(height_px), options_(std::move(options)) {
  if (width_px < 1 || width_px > 8192) {
    throw std::invalid_argument("Figure: width_px = " + std::to_string(width_px) + "; allowed 1..8192");
  }
  if (height_px < 1 || height_px > 8192) {
    throw std::invalid_argument("Figure: height_px = " + std::to_string(height_px) + "; allowed 1..8192");
  }
  if (options_.supersample != 1 && options_.supersample != 2) {
    throw std::invalid_argument("FigureOptions.supersample = " + std::to_string(options_.supersample) +
                                "; allowed 1 or 2");
  }
  theme_ = std::make_unique<Theme>(options_.theme);
}

Axes& Figure::AddAxes(PixelRect cell) {
  if (!(cell.x1 > cell.x0) || !(cell.y1 > cell.y0)) {
    throw std::invalid_argument("Figure::AddAxes: cell (" + Num(cell.x0) + ", " + Num(cell.y0) + ")-(" +
                                Num(cell.x1) + ", " + Num(cell.y1) + ") is empty");
  }
  axes_.push_back(std::unique_ptr<Axes>(new Axes(cell, theme_.get())));
  return *axes_.back();
}

float Figure::title_height_px() const {
  return title_.empty() ? 0.0f : theme_->suptitle_px + 1.5f * theme_->pad_px;
}

std::vector<Axes*> Figure::Subplots(int rows, int cols, const GridSpec& grid) {
  if (rows < 1 || rows > 32) {
    throw std::invalid_argument("Figure::Subplots: rows = " + std::to_string(rows) + "; allowed 1..32");
  }
  if (cols < 1 || cols > 32) {
    throw std::invalid_argument("Figure::Subplots: cols = " + std::to_string(cols) + "; allowed 1..32");
  }
  auto ratios = [](const std::vector<float>& r, int n, const char* name) {
    if (r.empty()) return std::vector<float>(n, 1.0f);
    if (static_cast<int>(r.size()) != n) {
      throw std::invalid_argument(std::string("GridSpec.") + name + " has " + std::to_string(r.size()) +
                                  " values; need " + std::to_string(n));
    }
    for (float v : r) {
      if (!(v > 0.0f))
        throw std::invalid_argument(std::string("GridSpec.") + name + " value " + Num(v) + " must be > 0");
    }
    return r;
  };
  const std::vector<float> wr = ratios(grid.width_ratios, cols, "width_ratios");
  const std::vector<float> hr = ratios(grid.height_ratios, rows, "height_ratios");
  const float m = grid.outer_margin_px;
  const PixelRect area = grid.area.value_or(
      PixelRect{m, m + title_height_px(), static_cast<float>(width_) - m, static_cast<float>(height_) - m});
  const float avail_w = area.width() - static_cast<float>(cols - 1) * grid.wspace_px;
  const float avail_h = area.height() - static_cast<float>(rows - 1) * grid.hspace_px;
  if (!(avail_w > 0) || !(avail_h > 0)) {
    throw std::invalid_argument("Figure::Subplots: area too small for the gaps");
  }
  float wsum = 0, hsum = 0;
  for (float v : wr) wsum += v;
  for (float v : hr) hsum += v;
  Grid g;
  g.rows = rows;
  g.cols = cols;
  g.align = grid.align;
  float y = area.y0;
  for (int r = 0; r < rows; ++r) {
    const float h = avail_h * hr[r] / hsum;
    float x = area.x0;
    for (int c = 0; c < cols; ++c) {
      const float w = avail_w * wr[c] / wsum;
      g.cells.push_back(&AddAxes(PixelRect{x, y, x + w, y + h}));
      x += w + grid.wspace_px;
    }
    y += h + grid.hspace_px;
  }
  grids_.push_back(g);
  return g.cells;
}

void Figure::SetTitle(std::string title) {
  title_ = std::move(title);
}

void Figure::Text(float x_px, float y_px, std::string text, const TextStyle& style) {
  texts_.push_back(FigText{x_px, y_px, std::move(text), style});
}

void Figure::Rect(PixelRect rect, Color fill) {
  rects_.push_back(FigRect{rect, fill});
}

void Figure::Layout() {
  const std::size_t n = axes_.size();
  std::vector<std::array<float, 4>> insets(n);
  for (std::size_t i = 0; i < n; ++i) {
    Axes& a = *axes_[i];
    a.ResolveLimits(true, &a.x_lim_);
    a.ResolveLimits(false, &a.y_lim_);
    // Two passes: ticks for the cell size, insets, ticks for the resulting box, insets.
    PixelRect box = a.cell_;
    for (int pass = 0; pass < 2; ++pass) {
      a.x_ticks_ = a.MakeTicks(a.x_, a.x_lim_, box.width(), true);
      a.y_ticks_ = a.MakeTicks(a.y_, a.y_lim_, box.height(), false);
      a.ComputeInsets(insets[i].data());
      box = PixelRect{a.cell_.x0 + insets[i][0], a.cell_.y0 + insets[i][1], a.cell_.x1 - insets[i][2],
                      a.cell_.y1 - insets[i][3]};
      if (box.width() < 4.0f || box.height() < 4.0f) break;
    }
  }
  // Align plot boxes across grid rows and columns.
  auto index_of = [&](const Axes* p) {
    for (std::size_t i = 0; i < n; ++i) {
      if (axes_[i].get() == p) return i;
    }
    return n;
  };
  for (const Grid& g : grids_) {
    if (!g.align) continue;
    for (int c = 0; c < g.cols; ++c) {
      float l = 0, r = 0;
      for (int row = 0; row < g.rows; ++row) {
        const std::size_t i = index_of(g.cells[row * g.cols + c]);
        l = std::max(l, insets[i][0]);
        r = std::max(r, insets[i][2]);
      }
      for (int row = 0; row < g.rows; ++row) {
        const std::size_t i = index_of(g.cells[row * g.cols + c]);
        insets[i][0] = l;
        insets[i][2] = r;
      }
    }
    for (int row = 0; row < g.rows; ++row) {
      float t = 0, b = 0;
      for (int c = 0; c < g.cols; ++c) {
        const std::size_t i = index_of(g.cells[row * g.cols + c]);
        t = std::max(t, insets[i][1]);
        b = std::max(b, insets[i][3]);
      }
      for (int c = 0; c < g.cols; ++c) {
        const std::size_t i = index_of(g.cells[row * g.cols + c]);
        insets[i][1] = t;
        insets[i][3] = b;
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    Axes& a = *axes_[i];
    // Whole pixels for crisp spines.
    PixelRect box{std::round(a.cell_.x0 + insets[i][0]), std::round(a.cell_.y0 + insets[i][1]),
                  std::round(a.cell_.x1 - insets[i][2]), std::round(a.cell_.y1 - insets[i][3])};
    if (box.x1 <= box.x0) box.x1 = box.x0 + 1;
    if (box.y1 <= box.y0) box.y1 = box.y0 + 1;
    a.FinishLayout(box);
  }
}

// ---- helpers ----------------------------------------------------------------------------------

void DrawColorbar(Axes& axes, const Colormap& map, double lo, double hi, std::string label, bool vertical,
                  int steps) {
  CheckLimits("DrawColorbar", lo, hi);
  if (steps < 2)
    throw std::invalid_argument("DrawColorbar: steps = " + std::to_string(steps) + "; must be >= 2");
  std::vector<double> edges(steps + 1);
  std::vector<Color> colors(steps);
  for (int i = 0; i <= steps; ++i) edges[i] = lo + (hi - lo) * i / steps;
  for (int i = 0; i < steps; ++i) colors[i] = map.At((i + 0.5) / steps);
  axes.SetGrid(false, false).SetMargins(0.0, 0.0);
  if (vertical) {
    // A vertical bar is a horizontal strip in swapped roles: draw rectangles directly.
    axes.SetXLimits(0.0, 1.0).SetYLimits(lo, hi).ShowXTickLabels(false).SetXTicks({});
    for (int i = 0; i < steps; ++i) {
      ShapeStyle s;
      s.fill = colors[i];
      s.stroke = Color{0, 0, 0, 0};
      axes.Rect(0.0, edges[i], 1.0, edges[i + 1], s);
    }
    axes.SetYLabel(std::move(label));
  } else {
    axes.SetXLimits(lo, hi).SetYLimits(0.0, 1.0).ShowYTickLabels(false).SetYTicks({});
    axes.ColorStrip(edges, colors, 0.0, 1.0);
    axes.SetXLabel(std::move(label));
  }
}

PixelPoint MeasureText(const std::string& text, float size_px, bool bold) {
  const ImVec2 v = FontAtlas::Get().Measure(text, size_px, bold ? FontFace::kBold : FontFace::kRegular);
  return PixelPoint{v.x, v.y};
}

}  // namespace fasp::render
