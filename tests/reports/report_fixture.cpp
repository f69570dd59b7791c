// Writes the report-test fixture (see report_fixture.h).
#include "report_fixture.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>
#include <unistd.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace fasp::reports::testing {

namespace fs = std::filesystem;
using nlohmann::json;

void WritePng(const fs::path& file, int width, int height, int variant) {
  fs::create_directories(file.parent_path());
  std::vector<unsigned char> px(static_cast<std::size_t>(width) * height * 3, 255);
  auto set = [&](int x, int y, unsigned char r, unsigned char g, unsigned char b) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    px[i] = r;
    px[i + 1] = g;
    px[i + 2] = b;
  };
  for (int y = 0; y < height; y += height / 6) {
    for (int x = 0; x < width; ++x) set(x, y, 225, 229, 235);
  }
  for (int x = 0; x < width; x += width / 8) {
    for (int y = 0; y < height; ++y) set(x, y, 225, 229, 235);
  }
  // A speed-like curve and a dashed bound, shifted by `variant`.
  for (int x = 0; x < width; ++x) {
    const double t = static_cast<double>(x) / width;
    const int y1 = static_cast<int>(height * (0.2 + 0.6 * t * t + 0.03 * std::sin(12 * t + variant)));
    const int y2 = static_cast<int>(height * (0.15 + 0.55 * t));
    for (int d = -1; d <= 1; ++d) set(x, y1 + d, 31, 95, 168);
    if ((x / 6) % 2 == 0) set(x, y2, 200, 40, 40);
  }
  // A moving block so frame sequences visibly change.
  const int bx = (variant * width / 12) % std::max(1, width - 20);
  for (int y = height - 24; y < height - 8; ++y) {
    for (int x = bx; x < bx + 18; ++x) set(x, y, 240, 160, 30);
  }
  if (!stbi_write_png(file.c_str(), width, height, 3, px.data(), width * 3)) {
    throw std::runtime_error("cannot write " + file.string());
  }
}

namespace {

/// Wilson interval as the roots of (p̂ − p)² = z² p (1 − p) / n, solved for p.
std::pair<double, double> WilsonRoots(int hits, int n) {
  const double z = 1.959963984540054, ph = static_cast<double>(hits) / n;
  const double a = n + z * z, b = 2.0 * n * ph + z * z;
  const double root = z * std::sqrt(z * z + 4.0 * n * ph * (1.0 - ph));
  return {(b - root) / (2.0 * a), (b + root) / (2.0 * a)};
}

struct RowSpec {
  std::string label, dir;
  json values;
  std::string mode, controller;
  int hits;
  double risk;
  double pre_speed_kph, impact_kph, bound, gap_m, rel_impact_kph;
  json params_override;
};

json Summary(const RowSpec& r, const std::string& name, int runs, const json& base_params) {
  const auto [lo, hi] = WilsonRoots(r.hits, runs);
  const bool aeb = r.mode == "aeb";
  json s;
  s["name"] = name;
  s["label"] = r.label;
  s["scenario_hash"] = "0123456789abcdef";
  s["mode"] = r.mode;
  s["controller"] = r.controller;
  s["solver"] = "ipopt";
  s["seed"] = 1;
  s["runs"] = runs;
  s["hits"] = r.hits;
  s["hit_rate"] = static_cast<double>(r.hits) / runs;
  s["hit_rate_ci95"] = {lo, hi};
  s["risk"] = r.risk;
  s["pre_braking_speed_kph_mean"] = aeb ? json(r.pre_speed_kph) : json(nullptr);
  s["impact_speed_kph_mean"] = (aeb && r.hits > 0) ? json(r.impact_kph) : json(nullptr);
  s["friction_bound"] = r.bound;
  s["pre_braking_gap_m_mean"] = aeb ? json(nullptr) : json(r.gap_m);
  s["relative_impact_speed_kph_mean"] = (!aeb && r.hits > 0) ? json(r.rel_impact_kph) : json(nullptr);
  s["rms_jerk_mps3_mean"] = 0.9 + 0.01 * r.hits;
  s["p95_jerk_mps3_mean"] = 2.7 + 0.02 * r.hits;
  s["solver_failures"] = r.controller == "mpc" ? 1 : 0;
  s["fallback_steps"] = r.controller == "mpc" ? 3 : 0;
  s["fallback_reasons"] = {{"proven_infeasible", r.controller == "mpc" ? 2 : 0},
                           {"solver_infeasible", r.controller == "mpc" ? 1 : 0},
                           {"iteration_limit", 0},
                           {"non_finite", 0},
                           {"other", 0}};
  s["runs_failed"] = 0;
  json p = base_params;
  for (const auto& [k, v] : r.values.items()) p[k] = v;
  for (const auto& [k, v] : r.params_override.items()) p[k] = v;
  s["parameters"] = p;
  return s;
}

json Timing(const RowSpec& r, int runs) {
  const bool mpc = r.controller == "mpc";
  json t;
  t["wall_time_s"] = 0.8 * runs / 10.0;
  t["runs_per_s"] = 12.5;
  t["runs_resumed"] = 0;
  t["solves"] = mpc ? 40 * runs : 0;
  t["solve_time_ms_median"] = mpc ? json(21.5) : json(nullptr);
  t["solve_time_ms_p95"] = mpc ? json(28.25) : json(nullptr);
  t["solve_time_ms_max"] = mpc ? json(61.0) : json(nullptr);
  t["jobs"] = 2;
  t["cores"] = 2;
  return t;
}

void WriteTable(const fs::path& dir, const std::string& name, const std::string& title,
                const std::vector<std::string>& keys, const std::vector<RowSpec>& rows, int runs,
                const json& base_params, const std::string& toml) {
  fs::create_directories(dir);
  WriteFile(dir / "scenario.toml", toml);
  json table;
  table["name"] = name;
  table["title"] = title;
  table["scenario_file"] = "scenario.toml";
  table["sweep_keys"] = keys;
  table["rows"] = json::array();
  std::string csv = "label,runs,hits,hit_rate\n";
  for (const RowSpec& r : rows) {
    const json s = Summary(r, title, runs, base_params);
    const json t = Timing(r, runs);
    WriteFile(dir / r.dir / "summary.json", s.dump(2) + "\n");
    WriteFile(dir / r.dir / "timing.json", t.dump(2) + "\n");
    std::string runs_csv = "run_index,seed,hit\n";
    for (int k = 0; k < runs; ++k) {
      runs_csv += std::to_string(k) + "," + std::to_string(1000 + k) + "," + (k < r.hits ? "1" : "0") + "\n";
    }
    WriteFile(dir / r.dir / "runs.csv", runs_csv);
    json row = {{"label", r.label}, {"dir", r.dir}, {"values", r.values}, {"summary", s}, {"timing", t}};
    table["rows"].push_back(row);
    csv += "\"" + r.label + "\"," + std::to_string(runs) + "," + std::to_string(r.hits) + "\n";
  }
  WriteFile(dir / "table.json", table.dump(2) + "\n");
  WriteFile(dir / "table.csv", csv);
}

}  // namespace

void WriteFixture(const fs::path& dir, const FixtureOptions& o) {
  fs::create_directories(dir);
  const int n = o.runs;
  const json aeb_params = {{"scenario.mode", "aeb"},
                           {"controller.risk", 0.1},
                           {"controller.horizon_m", 10.0},
                           {"controller.intervals", 20},
                           {"friction.lower", 0.6},
                           {"friction.upper", 1.0},
                           {"friction.spatially_uniform", true},
                           {"aeb.braking_start_m", 50.0},
                           {"aeb.stop_at_m", 80.0},
                           {"controller.solver", "ipopt"}};
  const json acc_params = {{"scenario.mode", "acc"},    {"controller.risk", 0.1},
                           {"controller.kind", "mpc"},  {"camera.confidence_at_view", 1.0},
                           {"acc.occlusion", false},    {"acc.lead_friction", "upper"},
                           {"acc.initial_gap_m", 50.0}, {"friction.lower", 0.3},
                           {"friction.upper", 0.5},     {"controller.actuator_buffer", false}};
  WriteTable(
      dir / "table1", "table1", o.table1_title, {"controller.risk"},
      {{"risk 1 %", "risk-1", {{"controller.risk", 0.01}}, "aeb", "mpc", 0, 0.01, 57.9, 0, 0.56, 0, 0, {}},
       {"risk 10 %",
        "risk-10",
        {{"controller.risk", 0.10}},
        "aeb",
        "mpc",
        1,
        0.10,
        60.8,
        12.9,
        0.67,
        0,
        0,
        {}},
       {"risk 50 %",
        "risk-50",
        {{"controller.risk", 0.50}},
        "aeb",
        "mpc",
        3,
        0.50,
        64.1,
        15.2,
        0.80,
        0,
        0,
        {}}},
      n, aeb_params,
      "[scenario]\nname = \"" + o.table1_title + "\"\nmode = \"aeb\"\n\n[controller]\nrisk = 0.10\n");
  WriteTable(dir / "table2", "table2", "Table II: ACC snow to ice, three factors",
             {"camera.confidence_at_view", "acc.occlusion", "acc.lead_friction"},
             {{"camera 100 % · not occluded · lead upper",
               "camera-100-not-occluded-lead-upper",
               {{"camera.confidence_at_view", 1.0}, {"acc.occlusion", false}, {"acc.lead_friction", "upper"}},
               "acc",
               "mpc",
               2,
               0.10,
               0,
               0,
               0.27,
               33.9,
               7.8,
               {}},
              {"camera 100 % · not occluded · lead mean",
               "camera-100-not-occluded-lead-mean",
               {{"camera.confidence_at_view", 1.0}, {"acc.occlusion", false}, {"acc.lead_friction", "mean"}},
               "acc",
               "mpc",
               17,
               0.10,
               0,
               0,
               0.27,
               28.4,
               15.6,
               {}}},
             n, acc_params, "[scenario]\nname = \"Table II\"\nmode = \"acc\"\n");
  WriteTable(dir / "table4", "table4", "Table IV: CC-MPC vs. RSS baseline", {"controller.kind"},
             {{"CC-MPC",
               "cc-mpc",
               {{"controller.kind", "mpc"}},
               "acc",
               "mpc",
               1,
               0.10,
               0,
               0,
               0.27,
               34.6,
               7.1,
               {{"controller.actuator_buffer", true}}},
              {"baseline",
               "baseline",
               {{"controller.kind", "rss_baseline"}},
               "acc",
               "rss_baseline",
               0,
               0.10,
               0,
               0,
               0.27,
               36.3,
               0,
               {{"controller.actuator_buffer", true}}}},
             n, acc_params, "[scenario]\nname = \"Table IV\"\nmode = \"acc\"\n");
  if (o.figures) {
    WritePng(dir / "figures" / "fig3_aeb_run.png", 480, 270, 1);
    WritePng(dir / "figures" / "fig4_acc_run.png", 480, 270, 4);
    const json figs = json::array(
        {{{"file", "fig3_aeb_run.png"},
          {"title", "AEB run that misses the target speed"},
          {"caption", "Speed, friction and acceleration along the road; MPC predictions every 10 m."},
          {"source", {{"table", "table1"}, {"row", "risk 10 %"}, {"seed", 1}, {"run_index", 0}}}},
         {{"file", "fig4_acc_run.png"},
          {"title", "ACC run on snow to ice"},
          {"caption", "Friction envelopes, GP posterior and the ego/lead states at five positions."},
          {"source",
           {{"table", "table2"},
            {"row", "camera 100 % · not occluded · lead upper"},
            {"seed", 1},
            {"run_index", 3}}}}});
    WriteFile(dir / "figures" / "figures.json", figs.dump(2) + "\n");
  }
  if (o.frames) {
    const int count = 6;
    for (int k = 0; k < count; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", k);
      WritePng(dir / "frames" / "aeb_hit" / name, 320, 180, k);
    }
    const json meta = {
        {"title", "AEB hit, risk 10 %"},
        {"caption", "Bird's-eye view of the braking run."},
        {"fps", 30},
        {"count", count},
        {"width", 320},
        {"height", 180},
        {"source", {{"table", "table1"}, {"row", "risk 10 %"}, {"seed", 1}, {"run_index", 0}}}};
    WriteFile(dir / "frames" / "aeb_hit" / "frames.json", meta.dump(2) + "\n");
  }
  const json prov = {{"fasp_version", "0.1.0"},
                     {"git_commit", "abcdef123456"},
                     {"date_utc", "2026-12-13T14:00:00Z"},
                     {"machine", {{"cores", 2}, {"hostname", "ci-runner"}}},
                     {"seed", 1},
                     {"runs_per_row", n},
                     {"solver", "ipopt"},
                     {"command", "fasp paper --runs " + std::to_string(n) + " --out DIR"},
                     {"stages", json::array({{{"name", "table1"}, {"wall_time_s", 12.5}},
                                             {{"name", "table2"}, {"wall_time_s", 20.0}},
                                             {{"name", "table4"}, {"wall_time_s", 9.5}},
                                             {{"name", "figures"}, {"wall_time_s", 3.0}},
                                             {{"name", "frames"}, {"wall_time_s", 5.0}}})},
                     {"wall_time_s", 50.0}};
  WriteFile(dir / "provenance.json", prov.dump(2) + "\n");
}

}  // namespace fasp::reports::testing
