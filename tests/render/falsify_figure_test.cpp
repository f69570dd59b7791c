// The worst-road search figure of `fasp falsify` (render/falsify_figure.h): a PNG of the stated
// size with both series drawn in their colours, and bad input refused.
#include "render/falsify_figure.h"

#include <cstdlib>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "render/color.h"
#include "render/image.h"

namespace fs = std::filesystem;
namespace fr = fasp::render;

namespace {

// Pixels within a small distance of the colour (markers and lines are drawn opaque or nearly).
int CountNear(const fr::Image& img, fr::Color c) {
  const int r = c.r, g = c.g, b = c.b;
  int n = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = img.Pixel(x, y);
      n += std::abs(p[0] - r) + std::abs(p[1] - g) + std::abs(p[2] - b) < 30 ? 1 : 0;
    }
  }
  return n;
}

}  // namespace

TEST_CASE("falsify figure: two searches, best so far and every candidate, on a log axis") {
  fr::SearchTraceSeries ce{"cross-entropy", {}, {}}, random{"random search", {}, {}};
  for (int i = 1; i <= 40; ++i) {
    ce.runs.push_back(100.0 * i);
    ce.objective.push_back(i % 7 == 0 ? 1.0 / 101.0 : 0.05 * i);
    random.runs.push_back(100.0 * i);
    random.objective.push_back(i % 5 == 0 ? std::numeric_limits<double>::quiet_NaN() : 0.3 + 0.02 * (i % 9));
  }
  const fs::path png = fs::temp_directory_path() / ("fasp_falsify_" + std::to_string(::getpid()) + ".png");
  fr::DrawFalsifySearchFigure({ce, random}, "search", png);
  const fr::Image img = fr::ReadPng(png);
  CHECK(img.width == 1600);
  CHECK(img.height == 1200);
  CHECK(CountNear(img, fr::palette::kBlue) > 500);
  CHECK(CountNear(img, fr::palette::kRed) > 500);
  fs::remove(png);
}

TEST_CASE("falsify figure: no series or a series of different lengths is refused") {
  CHECK_THROWS_AS(fr::DrawFalsifySearchFigure({}, "t", "x.png"), std::invalid_argument);
  fr::SearchTraceSeries s{"a", {100.0, 200.0}, {1.0}};
  CHECK_THROWS_AS(fr::DrawFalsifySearchFigure({s}, "t", "x.png"), std::invalid_argument);
}
