// The sensitivity figure of `fasp paper` (render/sensitivity_figure.h): a PNG of the stated
// size with content, the paired differences in their own panel, and bad input refused.
#include "render/sensitivity_figure.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "render/color.h"
#include "render/image.h"
#include "render/renderer.h"

namespace fs = std::filesystem;
namespace fr = fasp::render;

namespace {

fr::SensitivityPlot Plot() {
  fr::SensitivityPlot plot;
  plot.title = "Hit rate vs snow → ice position";
  plot.x_label = "snow → ice position [m]";
  plot.chosen = 175.0;
  plot.risk = 0.1;
  plot.series.push_back({"lead upper",
                         {150, 175, 200},
                         {0.2, 0.09, 0.03},
                         {0.1, 0.04, 0.0},
                         {0.35, 0.2, 0.12},
                         {0.11, 0.0, -0.06},
                         {0.02, 0.0, -0.15},
                         {0.22, 0.0, 0.01}});
  plot.series.push_back({"lead mean",
                         {150, 175, 200},
                         {0.9, 0.84, 0.6},
                         {0.8, 0.7, 0.45},
                         {0.96, 0.93, 0.75},
                         {0.06, 0.0, -0.24},
                         {-0.03, 0.0, -0.36},
                         {0.16, 0.0, -0.12}});
  return plot;
}

}  // namespace

TEST_CASE("sensitivity figure: hit rate against a parameter, two series, chosen value and risk marked") {
  const fr::SensitivityPlot plot = Plot();
  const fs::path png =
      fs::temp_directory_path() / ("fasp_sensitivity_" + std::to_string(::getpid()) + ".png");
  fr::DrawSensitivityFigure(plot, png);
  const fr::Image img = fr::ReadPng(png);
  CHECK(img.width == 1200);
  CHECK(img.height == 1200);
  fs::remove(png);
}

TEST_CASE(
    "sensitivity figure: the paired differences are drawn in the lower panel, whose range covers them") {
  fr::SensitivityPlot plot = Plot();
  fr::Figure f = fr::SensitivityFigure(plot);
  fr::Renderer renderer;
  const fr::Image img = renderer.Render(f);
  fr::Axes& b = f.axes(1);
  CHECK(b.y_limits().lo <= -0.36);
  CHECK(b.y_limits().hi >= 0.22);
  CHECK(f.axes(0).plot_box().y1 < b.plot_box().y0);
  // The second series' marker at 200 m (−0.24), shifted right by 0.4 % of the 50 m span.
  const fr::PixelPoint p = b.ToPixel(200.0 + 0.004 * 50.0, -0.24);
  const std::uint8_t* px = img.Pixel(static_cast<int>(p.x), static_cast<int>(p.y));
  CHECK(std::abs(px[0] - fr::palette::kRed.r) < 40);
  CHECK(std::abs(px[1] - fr::palette::kRed.g) < 40);
  CHECK(std::abs(px[2] - fr::palette::kRed.b) < 40);
  // A series without differences (a reference) is not drawn in (b): the pixel is the background.
  plot.series[1].difference.clear();
  plot.series[1].difference_low.clear();
  plot.series[1].difference_high.clear();
  fr::Figure g = fr::SensitivityFigure(plot);
  const fr::Image img2 = renderer.Render(g);
  const std::uint8_t* bg = img2.Pixel(static_cast<int>(p.x), static_cast<int>(p.y));
  CHECK_FALSE((std::abs(bg[0] - fr::palette::kRed.r) < 40 && std::abs(bg[1] - fr::palette::kRed.g) < 40 &&
               std::abs(bg[2] - fr::palette::kRed.b) < 40));
}

TEST_CASE("sensitivity figure: no series or columns of different lengths are refused") {
  fr::SensitivityPlot plot;
  CHECK_THROWS_AS(fr::DrawSensitivityFigure(plot, "x.png"), std::invalid_argument);
  plot.series.push_back({"a", {1, 2}, {0.1}, {0.0, 0.0}, {0.2, 0.2}, {}, {}, {}});
  CHECK_THROWS_AS(fr::DrawSensitivityFigure(plot, "x.png"), std::invalid_argument);
  plot.series[0] = {"a", {1, 2}, {0.1, 0.2}, {0.0, 0.0}, {0.2, 0.3}, {0.0}, {0.0}, {0.0}};
  CHECK_THROWS_AS(fr::SensitivityFigure(plot), std::invalid_argument);
}
