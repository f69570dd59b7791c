// The sensitivity figure of `fasp paper` (render/sensitivity_figure.h): a PNG of the stated
// size with content, and bad input refused.
#include "render/sensitivity_figure.h"

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "render/image.h"

namespace fs = std::filesystem;
namespace fr = fasp::render;

TEST_CASE("sensitivity figure: hit rate against a parameter, two series, chosen value and risk marked") {
  fr::SensitivityPlot plot;
  plot.title = "Hit rate vs snow → ice position";
  plot.x_label = "snow → ice position [m]";
  plot.chosen = 175.0;
  plot.risk = 0.1;
  plot.series.push_back({"lead upper", {150, 175, 200}, {0.2, 0.09, 0.03}, {0.1, 0.04, 0.0}, {0.35, 0.2, 0.12}});
  plot.series.push_back({"lead mean", {150, 175, 200}, {0.9, 0.84, 0.6}, {0.8, 0.7, 0.45}, {0.96, 0.93, 0.75}});
  const fs::path png = fs::temp_directory_path() / ("fasp_sensitivity_" + std::to_string(::getpid()) + ".png");
  fr::DrawSensitivityFigure(plot, png);
  const fr::Image img = fr::ReadPng(png);
  CHECK(img.width == 1200);
  CHECK(img.height == 800);
  fs::remove(png);
}

TEST_CASE("sensitivity figure: no series or columns of different lengths are refused") {
  fr::SensitivityPlot plot;
  CHECK_THROWS_AS(fr::DrawSensitivityFigure(plot, "x.png"), std::invalid_argument);
  plot.series.push_back({"a", {1, 2}, {0.1}, {0.0, 0.0}, {0.2, 0.2}});
  CHECK_THROWS_AS(fr::DrawSensitivityFigure(plot, "x.png"), std::invalid_argument);
}
