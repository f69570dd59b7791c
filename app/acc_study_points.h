// The ACC lead-model study's rows as the figure's points (fasp acc-study, fasp paper).
#pragma once

#include <vector>

#include "render/acc_study_figure.h"
#include "sim/studies/acc_study.h"

namespace fasp::app {

std::vector<render::AccStudyPoint> AccStudyPoints(const std::vector<sim::AccStudyRow>& rows);

}  // namespace fasp::app
