// Paper figures and video frames from real (short) closed-loop runs: each PNG decodes to
// its size and carries content; frames are byte-identical for any job count. Set
// FASP_RENDER_TEST_OUT=DIR to keep the images for inspection.
#include "render/paper_figures.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "gp/friction_field.h"
#include "render/image.h"
#include "render/video_frames.h"
#include "scene/builders.h"
#include "sim/run/closed_loop.h"
#include "sim/scenario/scenario.h"
#include "sim/studies/friction_survey.h"

namespace fs = std::filesystem;
using namespace fasp;

namespace {

fs::path OutDir(const std::string& name) {
  fs::path dir;
  if (const char* keep = std::getenv("FASP_RENDER_TEST_OUT"); keep != nullptr && *keep != '\0') {
    dir = fs::path(keep) / name;
  } else {
    dir = fs::temp_directory_path() / ("fasp_figures_test_" + std::to_string(static_cast<long>(::getpid()))) /
          name;
  }
  fs::create_directories(dir);
  return dir;
}

void CleanUp() {
  if (const char* keep = std::getenv("FASP_RENDER_TEST_OUT"); keep != nullptr && *keep != '\0') return;
  std::error_code ec;
  fs::remove_all(
      fs::temp_directory_path() / ("fasp_figures_test_" + std::to_string(static_cast<long>(::getpid()))), ec);
}

// Decodes and checks size and that a reasonable share of pixels is ink.
void CheckPng(const fs::path& png, int width, int height) {
  INFO(png.string());
  const render::Image img = render::ReadPng(png);
  CHECK(img.width == width);
  CHECK(img.height == height);
  std::size_t ink = 0;
  for (std::size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    if (img.rgb[i] < 235 || img.rgb[i + 1] < 235 || img.rgb[i + 2] < 235) ++ink;
  }
  const double frac = static_cast<double>(ink) / (static_cast<double>(width) * height);
  CHECK(frac > 0.03);
  CHECK(frac < 0.9);
}

std::vector<std::uint8_t> Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

sim::RunLog RunScenario(const std::string& file, sim::Scenario* out) {
  sim::ScenarioSet set = sim::LoadScenarioFile(fs::path(FASP_SOURCE_DIR) / "assets" / "scenarios" / file);
  sim::Scenario s = set.base;
  s.solver = "fast";
  gp::FrictionField field(s.friction);
  sim::ClosedLoop loop(s, field);
  sim::RunOptions ro;
  sim::RunLog log = loop.Run(7, 0, ro);
  *out = s;
  return log;
}

}  // namespace

TEST_CASE("the paper figures render from closed-loop runs and a friction survey") {
  const fs::path dir = OutDir("figures");
  {
    sim::SurveyOptions so;
    render::DrawGpRegressionFigure(scene::BuildGpRegressionScene(sim::RunFrictionSurvey(so)),
                                   dir / "fig2_gp_regression.png");
    CheckPng(dir / "fig2_gp_regression.png", 1600, 900);
  }
  sim::Scenario aeb;
  const sim::RunLog aeb_log = RunScenario("aeb_damp_asphalt.toml", &aeb);
  REQUIRE(!aeb_log.samples.empty());
  render::DrawAebRunFigure(scene::BuildAebRunScene(aeb_log, aeb), dir / "fig3_aeb_run.png");
  CheckPng(dir / "fig3_aeb_run.png", 1600, 1150);

  sim::Scenario acc;
  const sim::RunLog acc_log = RunScenario("acc_snow_ice.toml", &acc);
  REQUIRE(acc_log.samples.size() >= 5);
  render::DrawAccRunFigure(scene::BuildAccRunScene(acc_log, acc), dir / "fig4_acc_run.png");
  CheckPng(dir / "fig4_acc_run.png", 1600, 1250);

  std::vector<render::CalibrationPoint> pts;
  for (double r : {0.01, 0.05, 0.10, 0.20}) {
    render::CalibrationPoint p;
    p.risk = r;
    p.runs = 200;
    p.hits = static_cast<long>(r * 180);
    p.ci95_low = std::max(0.0, p.hits / 200.0 - 0.03);
    p.ci95_high = p.hits / 200.0 + 0.03;
    pts.push_back(p);
  }
  render::DrawCalibrationFigure(pts, "calibration (test data)", dir / "mc_calibration.png");
  CheckPng(dir / "mc_calibration.png", 1200, 1000);
  std::vector<double> pre, impact;
  for (int i = 0; i < 300; ++i) pre.push_back(55.0 + 10.0 * std::sin(i * 1.7));
  for (int i = 0; i < 30; ++i) impact.push_back(8.0 + 3.0 * std::cos(i * 2.3));
  render::DrawDistributionsFigure(pre, impact, "distributions (test data)", dir / "mc_distributions.png");
  CheckPng(dir / "mc_distributions.png", 1600, 700);
  CHECK_THROWS_AS(render::DrawCalibrationFigure({}, "", dir / "x.png"), std::invalid_argument);

  // Frames: byte-identical for 1 and 3 jobs (2 fps keeps the test short).
  render::FrameOptions fo;
  fo.fps = 2.0;
  fo.jobs = 1;
  const fs::path f1 = OutDir("frames_j1"), f3 = OutDir("frames_j3");
  const int n1 = render::WriteRunFrames(scene::RunFrameSource(acc_log, acc), f1, fo);
  fo.jobs = 3;
  const int n3 = render::WriteRunFrames(scene::RunFrameSource(acc_log, acc), f3, fo);
  CHECK(n1 == n3);
  CHECK(n1 == static_cast<int>(std::floor(acc_log.samples.back().time_s * 2.0 + 1e-9)) + 1);
  for (int i = 0; i < n1; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", i);
    REQUIRE(fs::exists(f1 / name));
    CHECK(Bytes(f1 / name) == Bytes(f3 / name));
  }
  CheckPng(f1 / "frame_00000.png", 1280, 720);
  fo.fps = 0.0;
  CHECK_THROWS_AS(render::WriteRunFrames(scene::RunFrameSource(acc_log, acc), f1, fo), std::invalid_argument);
  CleanUp();
}
