// Drawing scene data (scene/scene.h) on the plotting layer: a band as Axes::Band, a
// polyline as Axes::Line. Shared by the paper figures and the video frames. No paper
// equations.
#pragma once

#include "render/figure.h"
#include "scene/scene.h"

namespace fasp::render::internal {

inline Axes& Draw(Axes& axes, const scene::Band& band, const FillStyle& style) {
  return axes.Band(band.x, band.lower, band.upper, style);
}

inline Axes& Draw(Axes& axes, const scene::Polyline& line, const LineStyle& style) {
  return axes.Line(line.x, line.y, style);
}

}  // namespace fasp::render::internal
