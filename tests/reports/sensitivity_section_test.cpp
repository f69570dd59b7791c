// The report's sensitivity section (reports/table3_internal.h) from a sensitivity.json of
// the layout `fasp paper` writes: each point's paired difference from the tables' value with
// its interval and discordant counts, a "differs" mark exactly where the interval excludes
// 0, the ordering per value with "not resolved" where its interval contains 0, the figures
// copied with the report, and an older file without the paired fields.
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "report_fixture.h"
#include "reports/report.h"

namespace fs = std::filesystem;
using namespace fasp::reports::testing;
using Json = nlohmann::ordered_json;

namespace {

std::size_t CountOf(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

Json Point(double value, int runs, int hits, Json vs_chosen) {
  return {{"value", value},
          {"runs", runs},
          {"hits", hits},
          {"hit_rate", static_cast<double>(hits) / runs},
          {"hit_rate_ci95", {0.0, 1.0}},
          {"vs_chosen", vs_chosen}};
}

Json Sensitivity() {
  Json vs150 = {{"pairs", 40},
                {"both", 4},
                {"point_only", 5},
                {"chosen_only", 0},
                {"neither", 31},
                {"difference", 0.125},
                {"ci95", {0.026, 0.261}},
                {"impact_speed_kph", {{"pairs", 4}, {"difference", 6.9}, {"ci95", {4.4, 9.5}}}}};
  Json vs200 = {{"pairs", 40},
                {"both", 1},
                {"point_only", 0},
                {"chosen_only", 3},
                {"neither", 36},
                {"difference", -0.075},
                {"ci95", {-0.199, 0.019}},
                {"impact_speed_kph", nullptr}};
  Json series = Json::array();
  series.push_back(
      {{"label", "lead upper"},
       {"reference", false},
       {"points", {Point(150, 40, 9, vs150), Point(175, 40, 4, nullptr), Point(200, 40, 1, vs200)}}});
  Json ordering = {{"first", "lead upper"},
                   {"second", "lead mean"},
                   {"points",
                    {{{"value", 150},
                      {"pairs", 40},
                      {"both", 9},
                      {"first_only", 0},
                      {"second_only", 29},
                      {"neither", 2},
                      {"difference", -0.725},
                      {"ci95", {-0.83, -0.54}}},
                     {{"value", 175},
                      {"pairs", 40},
                      {"both", 4},
                      {"first_only", 1},
                      {"second_only", 2},
                      {"neither", 33},
                      {"difference", -0.025},
                      {"ci95", {-0.12, 0.07}}}}},
                   {"verdict", "below at 150 m; not resolved at 175 m with 40 runs per point"}};
  Json p = {{"id", "step_position"},
            {"name", "snow → ice position"},
            {"unit", "m"},
            {"key", "friction.transitions[0].at_m"},
            {"chosen", 175.0},
            {"why", "centred"},
            {"runs_per_point", 40},
            {"series", series},
            {"ordering", ordering},
            {"message", "lead upper: paired difference …"},
            {"figure", "sensitivity_step_position.png"}};
  // An older file's parameter: no paired fields, no folders.
  Json old = {{"id", "lag"},
              {"name", "τ_av"},
              {"unit", "s"},
              {"key", "controller.lag_s"},
              {"chosen", 0.15},
              {"why", "plant"},
              {"series",
               {{{"label", "lead upper"},
                 {"points",
                  {{{"value", 0.3},
                    {"runs", 40},
                    {"hits", 4},
                    {"hit_rate", 0.1},
                    {"hit_rate_ci95", {0.04, 0.23}}}}}}}},
              {"message", "old"},
              {"figure", "sensitivity_lag.png"}};
  return {{"base_scenario", "table2_acc_factors.toml"}, {"runs_per_point", 40}, {"parameters", {p, old}}};
}

}  // namespace

TEST_CASE("sensitivity section: paired differences, their marks, the ordering per value, an older file") {
  TempDir tmp("sensitivity_section");
  const fs::path in = tmp.path() / "in";
  WriteFixture(in);
  const fs::path s = in / "sensitivity";
  fs::create_directories(s);
  WriteFile(s / "sensitivity.json", Sensitivity().dump(2));
  WritePng(s / "sensitivity_step_position.png", 60, 40, 1);
  WritePng(s / "sensitivity_lag.png", 60, 40, 2);
  const fs::path out = tmp.path() / "out";
  fasp::reports::BuildReport(in, out, {});
  const std::string html = ReadFile(out / "index.html");
  const auto section = html.substr(html.find("<section id=\"sensitivity\">"));
  const std::string sens = section.substr(0, section.find("</section>"));
  // The paired differences with their intervals, discordant counts and impact speeds.
  CHECK(sens.find("+12.5 pp [+2.6, +26.1]") != std::string::npos);
  CHECK(sens.find("-7.5 pp [-19.9, +1.9]") != std::string::npos);
  CHECK(sens.find("<td>5 / 0</td>") != std::string::npos);
  CHECK(sens.find("+6.9 [+4.4, +9.5] (4)") != std::string::npos);
  CHECK(sens.find("175 m (tables)") != std::string::npos);
  // "differs" where the interval excludes 0 (150 m), nowhere else in the table.
  CHECK(CountOf(sens, ">differs</span>") == 1);
  // The ordering per value: below at 150 m, not resolved at 175 m; the verdict listed.
  CHECK(sens.find("-72.5 pp [-83.0, -54.0]") != std::string::npos);
  CHECK(CountOf(sens, ">not resolved</span>") == 1);
  CHECK(sens.find("below at 150 m; not resolved at 175 m with 40 runs per point") != std::string::npos);
  CHECK(sens.find("snow → ice position · 40 runs per point") != std::string::npos);
  // The figures and the file are copied with the report.
  CHECK(fs::exists(out / "sensitivity" / "sensitivity_step_position.png"));
  CHECK(fs::exists(out / "sensitivity" / "sensitivity_lag.png"));
  CHECK(fs::exists(out / "sensitivity" / "sensitivity.json"));
  // The older parameter renders with dashes where the paired fields are missing.
  CHECK(sens.find("τ_av") != std::string::npos);
}
