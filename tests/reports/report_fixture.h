// A small on-disk Monte Carlo output folder, written the way `fasp paper --out DIR` lays it
// out (provenance, three tables with a few rows of a few runs, figures, one frame
// sequence), for the report tests. Numbers are made up but mutually consistent
// (hit_rate = hits/runs, ci95 = Wilson), with the interval computed here independently of
// reports/wilson.cpp (closed-form roots of the Wilson quadratic).
#pragma once

#include <filesystem>
#include <string>

#include "tests/support/files.h"

namespace fasp::reports::testing {

using fasp::testing::ReadFile;
using fasp::testing::TempDir;
using fasp::testing::WriteFile;

struct FixtureOptions {
  /// Used as table1's title and its rows' scenario name.
  std::string table1_title = "Table I: AEB damp asphalt, risk sweep";
  int runs = 20;
  bool figures = true;
  bool frames = true;
};

/// Writes the fixture into `dir` (created). Returns nothing; every file is listed in the
/// layout of report.h.
void WriteFixture(const std::filesystem::path& dir, const FixtureOptions& options = {});

/// Writes a w×h RGB PNG (a small plot-like picture; `variant` changes it).
void WritePng(const std::filesystem::path& file, int width, int height, int variant);

}  // namespace fasp::reports::testing
