// A small retained-mode plotting layer for paper figures and video frames: a Figure holds
// Axes (free or in a subplot grid); Axes hold artists in data coordinates (lines with
// dashes, bands, markers, error bars, bars, arrows, text, rectangles/polygons, colour
// strips) plus limits, nice ticks, labels, titles and a legend. Figure::Layout() resolves
// limits, ticks and plot boxes (text is measured with the real fonts) so a data→pixel map
// is available without rendering; render::Renderer draws a laid-out Figure through Dear
// ImGui draw lists. This header has no ImGui or OpenGL types. No paper equations.
//
// Coordinates: output pixels, origin at the top-left, y down; all sizes (`*_px`) are in
// output pixels (supersampling scales them internally). Data y grows upwards on screen
// unless the y limits are given inverted (lo > hi), which is allowed on both axes.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "render/color.h"
#include "render/ticks.h"

namespace fasp::render {

namespace internal {
class Painter;
}

enum class Dash { kSolid, kDashed, kDotted, kDashDot };
enum class MarkerShape { kCircle, kSquare, kTriangle, kDiamond, kCross, kPlus };
enum class HAlign { kLeft, kCenter, kRight };
enum class VAlign { kTop, kMiddle, kBottom };
/// Legend placement inside the plot box; kBest picks the corner covering the least data.
enum class Corner { kBest, kUpperRight, kUpperLeft, kLowerLeft, kLowerRight, kUpperCenter, kLowerCenter };
/// Coordinate space of a position: data units; fractions of the plot box ((0,0) lower-left,
/// (1,1) upper-right); or output pixels relative to the plot box's top-left corner.
enum class Space { kData, kAxes, kPixels };

struct PixelPoint {
  float x = 0.0f, y = 0.0f;
};

struct PixelRect {
  float x0 = 0.0f, y0 = 0.0f, x1 = 0.0f, y1 = 0.0f;
  float width() const { return x1 - x0; }
  float height() const { return y1 - y0; }
};

/// Sizes of the figure furniture [output px]. Screen() suits 1280×720 frames, Paper()
/// 1600×1000 journal figures (assumption: chosen by eye so 8-9 pt text results when the
/// figure is printed 17 cm wide).
struct Theme {
  float tick_label_px = 13.0f;
  float axis_label_px = 15.0f;
  float title_px = 16.0f;
  float legend_px = 13.0f;
  float panel_label_px = 16.0f;
  float suptitle_px = 18.0f;
  float text_px = 13.0f;  // default for Text() artists
  float axis_width_px = 1.0f;
  float grid_width_px = 1.0f;
  float tick_length_px = 5.0f;
  float pad_px = 6.0f;
  float line_width_px = 1.75f;  // default LineStyle width

  static Theme Screen();
  static Theme Paper();
  /// Every size multiplied by s (> 0).
  Theme Scaled(float s) const;
};

/// Width 0 means "the theme's line width". Empty label: not in the legend.
struct LineStyle {
  Color color = palette::kBlue;
  float width_px = 0.0f;
  Dash dash = Dash::kSolid;
  std::string label{};
};

struct MarkerStyle {
  MarkerShape shape = MarkerShape::kCircle;
  /// Marker diameter / side [px].
  float size_px = 7.0f;
  Color color = palette::kBlue;
  /// Filled markers use `color` inside and a thin darker edge; open ones a white inside.
  bool filled = true;
  float edge_width_px = 1.2f;
  std::string label{};
};

/// Bands, bars and colour strips.
struct FillStyle {
  Color color = palette::kBlue.WithAlpha(0.25);
  /// Edge lines (bars: outline; bands: both boundary curves). Alpha 0: none.
  Color edge = Color{0, 0, 0, 0};
  float edge_width_px = 1.0f;
  std::string label{};
};

/// Rectangles and polygons (vehicle outlines). Alpha 0 fill or stroke: not drawn.
struct ShapeStyle {
  Color fill = Color{0, 0, 0, 0};
  Color stroke = palette::kAxis;
  float stroke_width_px = 1.0f;
  std::string label{};
};

struct ArrowStyle {
  Color color = palette::kAxis;
  float width_px = 2.0f;
  float head_length_px = 10.0f;
  float head_width_px = 8.0f;
  std::string label{};
};

struct TextStyle {
  /// 0: the theme's text size.
  float size_px = 0.0f;
  Color color = palette::kText;
  HAlign h_align = HAlign::kLeft;
  VAlign v_align = VAlign::kBottom;
  bool bold = false;
  /// Rotated 90° counter-clockwise (reads bottom to top).
  bool vertical = false;
  /// Drawn behind the text (padded by padding_px) when alpha > 0.
  Color background = Color{0, 0, 0, 0};
  float padding_px = 2.0f;
};

struct LegendOptions {
  Corner corner = Corner::kBest;
  int columns = 1;
  bool frame = true;
  /// 0: the theme's legend size.
  float font_px = 0.0f;
};

/// A closed numeric range; lo > hi means an inverted axis.
struct Limits {
  double lo = 0.0, hi = 1.0;
};

class Axes {
 public:
  // ---- limits, ticks, labels -------------------------------------------------------
  /// Explicit x limits (lo != hi, finite; lo > hi inverts). Throws std::invalid_argument.
  Axes& SetXLimits(double lo, double hi);
  Axes& SetYLimits(double lo, double hi);
  /// Fraction of the data span added on each side when limits are automatic (x: 0, y: 0.05).
  Axes& SetMargins(double x_fraction, double y_fraction);
  Axes& SetXLabel(std::string label);
  Axes& SetYLabel(std::string label);
  Axes& SetTitle(std::string title);
  /// Bold tag such as "(a)" at the top-left corner of the axes cell.
  Axes& SetPanelLabel(std::string label);
  Axes& SetGrid(bool x, bool y);
  /// Explicit ticks (labels default to FormatTickValue with automatic decimals).
  Axes& SetXTicks(std::vector<double> values, std::vector<std::string> labels = {});
  Axes& SetYTicks(std::vector<double> values, std::vector<std::string> labels = {});
  Axes& ShowXTickLabels(bool show);
  Axes& ShowYTickLabels(bool show);
  /// Frame: spines, ticks and tick labels (off for a bare canvas such as a road strip).
  Axes& SetFrame(bool show);
  /// One data unit is the same number of pixels along x and y (limits grow to fit).
  Axes& SetEqualAspect(bool equal);
  /// Clip artists to the plot box (default true).
  Axes& SetClip(bool clip);
  Axes& SetFaceColor(Color color);

  // ---- artists (drawn in the order added) ---------------------------------------------
  /// Polyline through (x[i], y[i]); non-finite points break the line. Sizes must match.
  Axes& Line(std::span<const double> x, std::span<const double> y, const LineStyle& style = {});
  /// Filled region between lower(x) and upper(x).
  Axes& Band(std::span<const double> x, std::span<const double> lower, std::span<const double> upper,
             const FillStyle& style = {});
  Axes& Scatter(std::span<const double> x, std::span<const double> y, const MarkerStyle& style = {});
  /// Vertical error bars from lower[i] to upper[i] at x[i], with caps of cap_px half-width.
  Axes& ErrorBars(std::span<const double> x, std::span<const double> lower, std::span<const double> upper,
                  const LineStyle& style = {}, float cap_px = 4.0f);
  /// Histogram bars: edges has heights.size() + 1 increasing values; bars from baseline.
  Axes& Bars(std::span<const double> edges, std::span<const double> heights, const FillStyle& style = {},
             double baseline = 0.0);
  /// Rectangles [edges[i], edges[i+1]] × [y0, y1] coloured colors[i] (road strip, colour bar).
  Axes& ColorStrip(std::span<const double> edges, std::span<const Color> colors, double y0, double y1);
  Axes& HLine(double y, const LineStyle& style = {});
  Axes& VLine(double x, const LineStyle& style = {});
  /// Arrow between two data points (head at the second).
  Axes& Arrow(double x0, double y0, double x1, double y1, const ArrowStyle& style = {});
  /// Arrow from a data point along a pixel vector (dx right, dy up) — force/speed arrows
  /// whose length is a drawing scale, not a data distance. Zero length: nothing drawn.
  Axes& ArrowPx(double x, double y, float dx_px, float dy_px, const ArrowStyle& style = {});
  Axes& Text(double x, double y, std::string text, const TextStyle& style = {}, Space space = Space::kData);
  Axes& Rect(double x0, double y0, double x1, double y1, const ShapeStyle& style = {});
  /// Convex polygon (either winding); at least 3 points.
  Axes& Polygon(std::span<const double> x, std::span<const double> y, const ShapeStyle& style = {});
  /// Shows a legend of every labelled artist.
  Axes& Legend(const LegendOptions& options = {});

  // ---- geometry, valid after Figure::Layout() ---------------------------------------
  PixelRect plot_box() const { return box_; }
  Limits x_limits() const { return x_lim_; }
  Limits y_limits() const { return y_lim_; }
  const TickSet& x_ticks() const { return x_ticks_; }
  const TickSet& y_ticks() const { return y_ticks_; }
  /// Data → output pixels (continuous; the box edges are the limit values).
  PixelPoint ToPixel(double x, double y) const;
  /// Where the legend was placed (empty if no legend or no labelled artists).
  std::optional<PixelRect> legend_box() const { return legend_box_; }

 private:
  friend class Figure;
  friend class internal::Painter;

  struct LineItem {
    std::vector<double> x, y;
    LineStyle style;
  };
  struct BandItem {
    std::vector<double> x, lo, hi;
    FillStyle style;
  };
  struct ScatterItem {
    std::vector<double> x, y;
    MarkerStyle style;
  };
  struct ErrorItem {
    std::vector<double> x, lo, hi;
    LineStyle style;
    float cap_px;
  };
  struct BarsItem {
    std::vector<double> edges, heights;
    FillStyle style;
    double baseline;
  };
  struct StripItem {
    std::vector<double> edges;
    std::vector<Color> colors;
    double y0, y1;
  };
  struct RefLineItem {
    bool horizontal;
    double value;
    LineStyle style;
  };
  struct ArrowItem {
    double x0, y0, x1, y1;
    bool pixel_vector;
    ArrowStyle style;
  };
  struct TextItem {
    double x, y;
    std::string text;
    TextStyle style;
    Space space;
  };
  struct ShapeItem {
    std::vector<double> x, y;
    ShapeStyle style;
  };
  using Item = std::variant<LineItem, BandItem, ScatterItem, ErrorItem, BarsItem, StripItem, RefLineItem,
                            ArrowItem, TextItem, ShapeItem>;

  struct AxisSpec {
    std::optional<Limits> limits;
    std::string label{};
    bool grid = true;
    std::optional<std::vector<double>> tick_values;
    std::vector<std::string> tick_labels;
    bool show_tick_labels = true;
    double margin = 0.0;
  };

  Axes(PixelRect cell, const Theme* theme);
  void ResolveLimits(bool x_axis, Limits* out) const;
  TickSet MakeTicks(const AxisSpec& spec, const Limits& lim, float length_px, bool x_axis) const;
  void ComputeInsets(float insets[4]) const;  // left, top, right, bottom
  void FinishLayout(PixelRect box);
  void PlaceLegend();

  PixelRect cell_;
  const Theme* theme_;
  AxisSpec x_, y_;
  std::string title_, panel_label_;
  bool frame_ = true, equal_aspect_ = false, clip_ = true;
  Color face_ = palette::kWhite;
  std::vector<Item> items_;
  std::optional<LegendOptions> legend_;

  // Layout results.
  PixelRect box_;
  Limits x_lim_, y_lim_;
  TickSet x_ticks_, y_ticks_;
  std::optional<PixelRect> legend_box_;
};

struct FigureOptions {
  /// 1 or 2: render at this multiple and box-filter down (smoother lines and text).
  int supersample = 1;
  Theme theme = Theme::Screen();
  Color background = palette::kWhite;
};

/// A subplot grid inside `area` (default: the whole figure minus outer_margin_px).
struct GridSpec {
  std::optional<PixelRect> area{};
  float outer_margin_px = 6.0f;
  /// Gaps between cells [px] (the cells then reserve their own label space).
  float wspace_px = 18.0f;
  float hspace_px = 10.0f;
  /// Relative widths/heights (empty: equal). Sizes must match cols/rows, values > 0.
  std::vector<float> width_ratios{}, height_ratios{};
  /// Align plot boxes across each row and column (shared-axis look).
  bool align = true;
};

class Figure {
 public:
  /// width, height in 1..8192 px. Throws std::invalid_argument naming the bad value.
  Figure(int width_px, int height_px, FigureOptions options = {});
  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;
  Figure(Figure&&) = default;
  Figure& operator=(Figure&&) = default;

  /// Free axes in `cell` (output px); the plot box is inset to leave room for labels.
  Axes& AddAxes(PixelRect cell);
  /// rows × cols axes, row-major. Throws std::invalid_argument for bad sizes/ratios.
  std::vector<Axes*> Subplots(int rows, int cols, const GridSpec& grid = {});
  /// Figure title, centred at the top (reserves space above the axes made afterwards).
  void SetTitle(std::string title);
  /// Text at output pixel (x, y), drawn above all axes.
  void Text(float x_px, float y_px, std::string text, const TextStyle& style = {});
  /// Filled rectangle in output pixels, drawn below all axes (header bars, panels).
  void Rect(PixelRect rect, Color fill);

  /// Resolves limits, ticks and plot boxes. Idempotent; Renderer calls it.
  void Layout();

  int width_px() const { return width_; }
  int height_px() const { return height_; }
  const FigureOptions& options() const { return options_; }
  const Theme& theme() const { return *theme_; }
  std::size_t axes_count() const { return axes_.size(); }
  Axes& axes(std::size_t i) { return *axes_.at(i); }
  /// Space reserved at the top by SetTitle [px] (0 without title).
  float title_height_px() const;

 private:
  friend class internal::Painter;
  struct Grid {
    std::vector<Axes*> cells;
    int rows = 0, cols = 0;
    bool align = true;
  };
  struct FigText {
    float x, y;
    std::string text;
    TextStyle style;
  };
  struct FigRect {
    PixelRect rect;
    Color fill;
  };

  int width_, height_;
  FigureOptions options_;
  std::unique_ptr<Theme> theme_;  // stable address for the axes
  std::vector<std::unique_ptr<Axes>> axes_;
  std::vector<Grid> grids_;
  std::string title_;
  std::vector<FigText> texts_;
  std::vector<FigRect> rects_;
};

/// A vertical or horizontal colour bar for `map` on [lo, hi] in `axes` (which it
/// configures: limits, ticks on the long side, label). steps >= 2 colour cells.
void DrawColorbar(Axes& axes, const Colormap& map, double lo, double hi, std::string label,
                  bool vertical = true, int steps = 64);

/// Width and height [px] of one line of text at size_px (regular or bold DejaVu Sans).
PixelPoint MeasureText(const std::string& text, float size_px, bool bold = false);

}  // namespace fasp::render
