// The misclassification figure (docs/misclassification.md): the probability the planner gives
// the run's true class against the distance driven, one line per run, one panel per road;
// correctly classified runs (true class = the stated one) in one colour, the others in
// another. Draws only the data given; writes one PNG atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace fasp::render {

struct ClassTraceLine {
  /// Whether the run's true class is the stated one.
  bool correct = true;
  std::vector<double> position_m;
  std::vector<double> probability;
};

struct ClassTracePanel {
  std::string title;
  std::vector<ClassTraceLine> lines;
  /// Positions marked with a vertical line (the braking point), NaN: none.
  double marker_m = 0.0;
};

/// Throws std::invalid_argument without panels.
void DrawClassTraceFigure(const std::vector<ClassTracePanel>& panels, const std::string& title,
                          const std::filesystem::path& png);

}  // namespace fasp::render
