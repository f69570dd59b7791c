// Closed-loop friction estimation figure: one panel per moment of a run with
// the prior and posterior bands (37)-(38) along the road, the posterior mean, the truth,
// the observations available then (ABS, slip slope, fleet reports) with ±2 noise_std bars,
// and the ego position. Draws only the scene (scene::BuildEstimationScene); writes one PNG
// atomically.
#pragma once

#include <filesystem>

#include "scene/scene.h"

namespace fasp::render {

/// Throws std::invalid_argument without panels.
void DrawEstimationFigure(const scene::EstimationScene& scene, const std::filesystem::path& png);

}  // namespace fasp::render
