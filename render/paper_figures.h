// The paper's figure set, regenerated from our own runs.
// Every function draws plain scene data (scene/scene.h, built by scene/builders.h from
// sim's logs and gp's field) with the plotting layer (render/figure.h) and
// writes one PNG atomically. Throws on I/O errors.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace fasp::render {

/// Fig. 2: GP regression (Matérn-3/2) with the double-sigmoid prior mean on binned ABS
/// braking friction data (5 m bins), prior bounds ±0.1; the data come from our plant
/// (sim::RunFrictionSurvey → scene::BuildGpRegressionScene), which the caption must say.
void DrawGpRegressionFigure(const scene::GpRegressionScene& scene, const std::filesystem::path& png);

/// Fig. 3: one AEB run: (a) velocity with the safe speed envelope, the terminal target and
/// the MPC predictions every 10 m; (b) friction profile (true, bound used, envelopes);
/// (c) longitudinal acceleration (command and actual). Scene: scene::BuildAebRunScene.
void DrawAebRunFigure(const scene::AebRunScene& scene, const std::filesystem::path& png);

/// Fig. 4: one ACC run: (a) true friction, GP posterior envelopes and camera confidence at
/// five positions along the route; (b) ego and lead at the same five positions with force
/// and velocity arrows. Scene: scene::BuildAccRunScene. Throws std::invalid_argument
/// unless it has five snapshots.
void DrawAccRunFigure(const scene::AccRunScene& scene, const std::filesystem::path& png);

struct CalibrationPoint {
  double risk = 0.0;
  long hits = 0;
  long runs = 0;
  double ci95_low = 0.0, ci95_high = 0.0;
};

/// Hit rate against prescribed risk with 95 % intervals and the identity line (Table I).
void DrawCalibrationFigure(const std::vector<CalibrationPoint>& points, const std::string& title,
                           const std::filesystem::path& png);

/// Histograms of pre-braking speed (all runs) and impact speed (hits) of one batch.
void DrawDistributionsFigure(const std::vector<double>& pre_braking_speed_kph,
                             const std::vector<double>& impact_speed_kph, const std::string& title,
                             const std::filesystem::path& png);

}  // namespace fasp::render
