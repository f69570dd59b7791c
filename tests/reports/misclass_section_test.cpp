// "When the road-surface class is wrong" report section: absent without the study (other
// reports unchanged), the rows and the counts of rows that hold, a note for a corrupt file.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "reports/misclass_section_internal.h"

namespace {

namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("fasp-missec-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fasp::reports::ReportInputs InputsAt(const fs::path& dir) {
  fasp::reports::ReportInputs in;
  in.source_dir = dir;
  return in;
}

std::string RenderMisclass(const fs::path& dir) {
  const fasp::reports::ReportInputs in = InputsAt(dir);
  std::ostringstream o;
  fasp::reports::internal::RenderMisclassSection(o, in);
  return o.str();
}

std::string Row(const char* model, bool holds, int hits) {
  std::ostringstream o;
  o << "{\"alternatives\":\"20 % 0.1–0.3\",\"spatially_uniform\":true,\"risk\":0.1,\"prior_model\":\""
    << model << "\",\"estimation\":false,\"initial_speed_mps\":16.6667,\"runs\":1000,\"hits\":" << hits
    << ",\"hit_rate\":" << hits / 1000.0
    << ",\"ci95_low\":0.07,\"ci95_high\":0.3,\"holds_risk_3sigma\":" << (holds ? "true" : "false")
    << ",\"misclassified_runs\":212,\"misclassified_hits\":93,\"pre_braking_speed_mps\":10.7,"
       "\"pre_braking_speed_correct_mps\":10.75,\"pre_braking_speed_misclassified_mps\":null,\"fallback_"
       "steps\":0}";
  return o.str();
}

}  // namespace

TEST_CASE("misclassification section: nothing without the study, rows and counts with it") {
  const fs::path d = Fresh("ok");
  CHECK(RenderMisclass(d).empty());
  CHECK(fasp::reports::internal::MisclassFiles(InputsAt(d)).empty());
  fs::create_directories(d / "misclass");
  std::ofstream(d / "misclass" / "misclass.json")
      << "[" << Row("stated", false, 266) << "," << Row("mixture", true, 93) << "]";
  const std::string html = RenderMisclass(d);
  CHECK_THAT(html, Catch::Contains("<section id=\"misclassification\">"));
  CHECK_THAT(html, Catch::Contains("26.60 %"));
  CHECK_THAT(html, Catch::Contains("9.30 %"));
  CHECK_THAT(html, Catch::Contains("38.7 / –"));
  CHECK_THAT(html, Catch::Contains("1 of 1 mixture rows hold"));
  CHECK_THAT(html, Catch::Contains("0 of 1 stated rows hold"));
  CHECK(fasp::reports::internal::MisclassFiles(InputsAt(d)).size() == 1);
  std::ofstream(d / "misclass" / "misclass.json") << "{not json";
  CHECK_THAT(RenderMisclass(d), Catch::Contains("cannot be read"));
  fs::remove_all(d);
}
