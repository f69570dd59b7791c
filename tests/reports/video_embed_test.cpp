// The report embeds a frame sequence's H.264 video: a <video> beside the
// frame viewer when frames.json names one, copied with the report, and a named error when
// the file it names is missing.
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "report_fixture.h"
#include "reports/report.h"

namespace fs = std::filesystem;
using namespace fasp::reports;
using namespace fasp::reports::testing;
using nlohmann::json;

TEST_CASE("a frame sequence with a video gets a <video> beside its viewer, copied with the report") {
  TempDir tmp("video");
  WriteFixture(tmp.path() / "in");
  const fs::path seq = tmp.path() / "in" / "frames" / "aeb_hit";
  json meta = json::parse(ReadFile(seq / "frames.json"));
  meta["video"] = "video.mp4";
  WriteFile(seq / "frames.json", meta.dump(2) + "\n");
  WriteFile(seq / "video.mp4", "not really an mp4, the report only links it");
  BuildReport(tmp.path() / "in", tmp.path() / "out", ReportOptions{});
  const std::string html = ReadFile(tmp.path() / "out" / "index.html");
  const auto viewer = html.find("<figure class=\"viewer\"");
  const auto video = html.find(
      "<video class=\"fv-video\" controls preload=\"metadata\" width=\"320\" height=\"180\" "
      "src=\"frames/aeb_hit/video.mp4\">");
  REQUIRE(viewer != std::string::npos);
  REQUIRE(video != std::string::npos);
  CHECK(video > viewer);
  CHECK(video < html.find("</figure>", viewer));  // inside the same figure as the viewer
  CHECK(fs::is_regular_file(tmp.path() / "out" / "frames" / "aeb_hit" / "video.mp4"));

  // Without a video entry there is no <video> element.
  TempDir plain("novideo");
  WriteFixture(plain.path());
  BuildReport(plain.path(), plain.path(), ReportOptions{});
  CHECK(ReadFile(plain.path() / "index.html").find("<video") == std::string::npos);

  // A named but missing video is an error naming the file.
  fs::remove(seq / "video.mp4");
  CHECK_THROWS_WITH(BuildReport(tmp.path() / "in", tmp.path() / "out2", ReportOptions{}),
                    Catch::Contains("video.mp4"));
  meta["video"] = "../escape.mp4";
  WriteFile(seq / "frames.json", meta.dump(2) + "\n");
  CHECK_THROWS_WITH(BuildReport(tmp.path() / "in", tmp.path() / "out3", ReportOptions{}),
                    Catch::Contains("not a relative path inside the folder"));
}
