// "Calibration across roads" report section: counts, verdict badges, the paper
// scheme beside ours, and honest notes for a missing or corrupt calibration.json.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "reports/calibration_section_internal.h"
#include "results/run_record.h"
#include "tests/support/files.h"

namespace {

namespace fs = std::filesystem;

std::string Row(const std::string& road, double risk, int hits, bool holds, const char* model,
                int runs = 1000) {
  std::ostringstream o;
  o << "{\"road\":\"" << road << "\",\"name\":\"n\",\"label\":\"risk " << risk * 100
    << " %\",\"mode\":\"aeb\","
    << "\"spatially_uniform\":false,\"braking_model\":\"" << model << "\",\"risk\":" << risk
    << ",\"runs\":" << runs << ",\"hits\":" << hits << ",\"hit_rate\":" << hits / static_cast<double>(runs)
    << ",\"hit_rate_ci95\":[0.01,0.2],\"upper_tolerance\":0.13,\"holds\":" << (holds ? "true" : "false")
    << ",\"too_conservative\":false,\"friction_events\":90,\"hits_friction\":" << hits - 7
    << ",\"hits_controller\":7,\"pre_braking\":60.1,\"solver_failures\":0,\"fallback_steps\":0}";
  return o.str();
}

// calibration/calibration.json with these rows.
void WriteRows(const fs::path& dir, const std::vector<std::string>& rows) {
  std::ofstream f(dir / "calibration" / "calibration.json");
  f << "{\"rows\":[";
  for (std::size_t i = 0; i < rows.size(); ++i) f << (i ? "," : "") << rows[i];
  f << "]}";
}

std::string Render(const fs::path& dir) {
  fasp::reports::ReportInputs in;
  in.source_dir = dir;
  std::ostringstream o;
  fasp::reports::internal::RenderCalibrationSection(o, in);
  return o.str();
}

}  // namespace

TEST_CASE("calibration section counts rows that hold and shows the paper scheme beside ours") {
  const fasp::testing::TempDir d("ok");
  fs::create_directories(d / "calibration");
  fs::create_directories(d / "calibration_paper");
  std::ofstream(d / "calibration" / "calibration.json")
      << "{\"rows\":[" << Row("road_a", 0.1, 95, true, "abs") << "," << Row("road_b", 0.1, 120, true, "abs")
      << "]}";
  std::ofstream(d / "calibration_paper" / "calibration.json")
      << "{\"rows\":[" << Row("road_a", 0.1, 180, false, "paper") << ","
      << Row("road_b", 0.1, 110, true, "paper") << "]}";
  const std::string html = Render(d);
  CHECK(html.find("<section id=\"calibration\">") != std::string::npos);
  CHECK(html.find("2 of 2 rows hold") != std::string::npos);
  CHECK(html.find("215 hits: 201 friction, 14 controller") != std::string::npos);
  CHECK(html.find("on the same roads: 1 of 2 hold") != std::string::npos);
  CHECK(html.find("18.0 %") != std::string::npos);  // the paper scheme's road_a
  CHECK(html.find("badge exceeded") != std::string::npos);
  // Pooled: 215 hits in 2,000 runs at 10 % is 10.75 %, below 10 % + 3·√(0.09/2000) = 12.01 %.
  // (no runs.csv here: independence assumed, and said so)
  CHECK(
      html.find(
          "<td>aeb</td><td>10 %</td><td>2</td><td>2000</td><td>215</td><td>– <span class=\"muted\">(runs.csv "
          "not found: independence assumed)</span></td><td>10.75 % <span class=\"badge met\">holds") !=
      std::string::npos);
  CHECK(html.find("12.01 %") != std::string::npos);
  fasp::reports::ReportInputs in;
  in.source_dir = d;
  const auto files = fasp::reports::internal::CalibrationFiles(in);
  CHECK(files.size() == 2);
}

TEST_CASE("calibration section flags a pool above α + 3σ even when every row holds") {
  const fasp::testing::TempDir d("pool");
  fs::create_directories(d / "calibration");
  // Five roads at 1 % with 15 hits in 1,000 runs each: 1.5 % is inside a row's tolerance
  // (1 % + 3·√(0.0099/1000) = 1.94 %), but the pool (75 / 5,000 = 1.5 %) is above its
  // 1 % + 3·√(0.0099/5000) = 1.42 %.
  std::vector<std::string> rows;
  for (int i = 0; i < 5; ++i) rows.push_back(Row("road_" + std::to_string(i), 0.01, 15, true, "abs"));
  WriteRows(d, rows);
  const std::string html = Render(d);
  CHECK(html.find("<td>5000</td><td>75</td><td>– <span class=\"muted\">(runs.csv not found: independence "
                  "assumed)</span></td><td>1.50 % <span class=\"badge exceeded\">above risk") !=
        std::string::npos);
  CHECK(html.find("1.42 %") != std::string::npos);
}

TEST_CASE("calibration section measures the design effect of the shared seeds from runs.csv") {
  // Five roads of 100 runs at 10 %, and the same 10 run indices hit on every road (the
  // roads fully correlated): S_k = 5 for 10 indices, 0 for 90, so n·Var(S_k) / (N p(1−p))
  // = R·n/(n−1) = 5.05; the tolerance widens to 10 % + 3·√(5.05·0.09/500) = 19.05 %
  // (12.01 % for independent roads), and the pooled 10 % holds.
  const fasp::testing::TempDir d("deff");
  fs::create_directories(d / "calibration");
  std::vector<std::string> rows;
  for (int i = 0; i < 5; ++i) {
    const std::string road = "road_" + std::to_string(i);
    rows.push_back(Row(road, 0.1, 10, true, "abs", 100));
    fs::create_directories(d / "calibration" / road / "risk-10");
    std::ofstream(d / "calibration" / road / "table.json")
        << "{\"rows\":[{\"label\":\"risk 10 %\",\"dir\":\"risk-10\"}]}";
    std::vector<fasp::results::RunRecord> runs(100);
    for (int k = 0; k < 100; ++k) {
      runs[k].run_index = k;
      runs[k].metrics.hit = k % 10 == 3;
    }
    std::ofstream(d / "calibration" / road / "risk-10" / "runs.csv") << fasp::results::RunsCsv(runs);
  }
  WriteRows(d, rows);
  const std::string html = Render(d);
  CHECK(html.find("<td>500</td><td>50</td><td>5.05</td><td>10.00 % <span class=\"badge met\">holds") !=
        std::string::npos);
  CHECK(html.find("19.05 %") != std::string::npos);
}

TEST_CASE("calibration section says so when the suite is missing or its file is corrupt") {
  const fasp::testing::TempDir d("bad");
  CHECK(Render(d).find("No calibration suite in this run") != std::string::npos);
  fs::create_directories(d / "calibration");
  std::ofstream(d / "calibration" / "calibration.json") << "{\"rows\": [ {\"road\": 3}";
  CHECK(Render(d).find("is corrupt and was skipped") != std::string::npos);
}
