// [road] opendrive: friction envelopes from the <material> records of an OpenDRIVE lane. The
// shipped test track's steps fall at the positions computed by hand from its laneSections and
// sOffsets; a lane without records keeps [friction]; every error names file, element and line.
#include "sim/scenario/opendrive.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "sim/scenario/scenario.h"
#include "tests/support/files.h"

namespace fs = std::filesystem;

using fasp::testing::ReadFile;
using fasp::testing::TempDir;
using fasp::testing::WriteFile;

namespace {

const std::string kSrc = FASP_SOURCE_DIR;

/// The 1-based line of the n-th (0-based) occurrence of `what` in text.
int LineOf(const std::string& text, const std::string& what, int n = 0) {
  size_t at = text.find(what);
  for (int i = 0; i < n; ++i) at = text.find(what, at + 1);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

std::string Scenario(const std::string& road) {
  return R"([scenario]
name = "xodr"
mode = "aeb"
initial_speed_kph = 60

[friction]
lower = 0.6
upper = 1.0

[road]
opendrive = "track.xodr"
)" + road;
}

fasp::sim::ReadOptions Options() {
  fasp::sim::ReadOptions o;
  o.surface_classes = kSrc + "/assets/roads/surface_classes.toml";
  return o;
}

std::string OpendriveErrorOf(const fs::path& scenario) {
  try {
    fasp::sim::LoadScenarioFile(scenario, Options());
  } catch (const fasp::sim::ScenarioError& e) {
    return e.what();
  }
  return "";
}

// One road, one laneSection: a lane -1 whose <material> line is `material`, and lane 1 without.
std::string OneRoad(const std::string& material, const std::string& road_attrs = "length=\"100\" id=\"7\"",
                    const std::string& link = "") {
  return "<?xml version=\"1.0\"?>\n<OpenDRIVE>\n  <road " + road_attrs + ">\n" + link +
         "    <lanes>\n      <laneSection s=\"0\">\n        <left><lane id=\"1\" type=\"driving\"/></left>\n"
         "        <center><lane id=\"0\"/></center>\n        <right>\n          <lane id=\"-1\" "
         "type=\"driving\">\n"
         "            " +
         material +
         "\n          </lane>\n        </right>\n      </laneSection>\n    </lanes>\n"
         "  </road>\n</OpenDRIVE>\n";
}

}  // namespace

TEST_CASE("the test track's material changes become envelope steps at the hand-computed positions") {
  const auto set = fasp::sim::LoadScenarioFile(kSrc + "/assets/roads/opendrive_test_track.toml", Options());
  REQUIRE(set.combinations.size() == 2);
  // Road "1": laneSections at s = 0, 40, 80 (length 120); lane -1: dry 0.95 at 0, damp 0.8 at
  // 40 + 0, ice 0.2 at 40 + 25 = 65, damp 0.8 at 80 + 0. Road "2" from 120: wet 0.55 at
  // 120 + 0, snow 0.4 at 120 + 100 = 220. The road: 120 + 200 = 320 m.
  struct Step {
    double at, lower, upper;
  };
  const Step by_friction[] = {
      {40, 0.7, 0.9}, {65, 0.1, 0.3}, {80, 0.7, 0.9}, {120, 0.45, 0.65}, {220, 0.3, 0.5}};
  const Step by_surface[] = {
      {40, 0.6, 1.0}, {65, 0.1, 0.3}, {80, 0.6, 1.0}, {120, 0.4, 0.7}, {220, 0.3, 0.5}};
  for (int c = 0; c < 2; ++c) {
    const fasp::sim::Scenario& s = set.combinations[c];
    const fasp::gp::FrictionEnvelope& e = s.friction.envelope;
    CHECK(s.sim.road_length_m == 320.0);
    CHECK(s.opendrive_roads == std::vector<std::string>{"1", "2"});
    CHECK(e.lower == Approx(c == 0 ? 0.85 : 0.8));
    CHECK(e.upper == Approx(c == 0 ? 1.05 : 1.1));
    REQUIRE(e.steps.size() == 5);
    for (size_t i = 0; i < 5; ++i) {
      const Step& want = c == 0 ? by_friction[i] : by_surface[i];
      CHECK(e.steps[i].at_m == want.at);
      CHECK(e.steps[i].width_m == 1.0);
      CHECK(e.steps[i].lower == Approx(want.lower).epsilon(1e-12));
      CHECK(e.steps[i].upper == Approx(want.upper).epsilon(1e-12));
    }
    // On the ice patch, 5 sigmoid scales past its start and before its end.
    CHECK(e.Lower(72.0) == Approx(0.1).margin(0.01));
    CHECK(e.Mid(72.0) == Approx(0.2).margin(0.01));
  }
  // The ice patch is half-way into the stretch the car brakes on: [50, 80] m.
  CHECK(set.combinations[0].aeb.braking_start_m < 65.0);
}

TEST_CASE("follow_successors = 0 drives one road, and a lane without materials keeps [friction]") {
  const TempDir d("keep");
  fs::copy_file(kSrc + "/assets/roads/test_track.xodr", d / "track.xodr");
  WriteFile(d / "one.toml", Scenario("road_id = \"1\"\n"));
  const auto one = fasp::sim::LoadScenarioFile(d / "one.toml", Options()).base;
  CHECK(one.sim.road_length_m == 120.0);
  CHECK(one.friction.envelope.steps.size() == 3);  // 40, 65, 80
  // Lane 1 of both roads has no <material>: the file's [friction], transitions and all.
  WriteFile(d / "lane1.toml",
            Scenario("road_id = \"1\"\nlane_id = 1\nfollow_successors = 1\n") +
                "\n[[friction.transitions]]\nat_m = 150\nwidth_m = 5\nlower = 0.1\nupper = 0.3\n");
  const auto keep = fasp::sim::LoadScenarioFile(d / "lane1.toml", Options()).base;
  CHECK(keep.sim.road_length_m == 320.0);
  CHECK(keep.friction.envelope.lower == 0.6);
  CHECK(keep.friction.envelope.upper == 1.0);
  REQUIRE(keep.friction.envelope.steps.size() == 1);
  CHECK(keep.friction.envelope.steps[0].at_m == 150.0);
  // The road length counts from the ego's start.
  WriteFile(d / "start.toml", Scenario("road_id = \"1\"\nfollow_successors = 1\n") +
                                  "\n[aeb]\nbraking_start_m = 60\nstop_at_m = 90\n");
  std::string text = ReadFile(d / "start.toml");
  text.replace(text.find("initial_speed_kph = 60"), 22, "initial_speed_kph = 60\ninitial_position_m = 20");
  WriteFile(d / "start.toml", text);
  CHECK(fasp::sim::LoadScenarioFile(d / "start.toml", Options()).base.sim.road_length_m == 300.0);
}

TEST_CASE("a laneSection without records takes [friction]'s level between records") {
  const TempDir d("gap");
  const std::string xodr = R"(<OpenDRIVE>
  <road length="90" id="a">
    <lanes>
      <laneSection s="0"><right><lane id="-1"><material sOffset="10" friction="0.3"/></lane></right></laneSection>
      <laneSection s="30"><right><lane id="-1"/></right></laneSection>
      <laneSection s="60"><right><lane id="-1"><material sOffset="0" friction="0.3"/></lane></right></laneSection>
    </lanes>
  </road>
</OpenDRIVE>
)";
  WriteFile(d / "track.xodr", xodr);
  WriteFile(d / "s.toml", Scenario("road_id = \"a\"\ntransition_width_m = 0\n"));
  const auto s = fasp::sim::LoadScenarioFile(d / "s.toml", Options()).base;
  const auto& e = s.friction.envelope;
  // [friction] 0.6–1.0 before the first record (0–10 m) and on the section without one
  // (30–60 m); the record's 0.2–0.4 on 10–30 m and from 60 m.
  CHECK(e.lower == 0.6);
  REQUIRE(e.steps.size() == 3);
  CHECK(e.steps[0].at_m == 10.0);
  CHECK(e.steps[0].lower == Approx(0.2));
  CHECK(e.steps[1].at_m == 30.0);
  CHECK(e.steps[1].lower == 0.6);
  CHECK(e.steps[2].at_m == 60.0);
  CHECK(e.steps[2].upper == Approx(0.4));
  CHECK(e.steps[2].width_m == 0.0);
  CHECK(e.Lower(29.999) == Approx(0.2));
  CHECK(e.Lower(30.0) == 0.6);
}

TEST_CASE("OpenDRIVE errors name the file, the element and its line") {
  const TempDir d("bad");
  const std::string f = (d / "track.xodr").string();
  auto error_for = [&](const std::string& xodr, const std::string& road) {
    WriteFile(d / "track.xodr", xodr);
    WriteFile(d / "s.toml", Scenario(road));
    return OpendriveErrorOf(d / "s.toml");
  };
  const std::string good = OneRoad("<material sOffset=\"0\" friction=\"0.5\" surface=\"wet\"/>");
  // A road id the file does not have: at <OpenDRIVE>, with the ids it has.
  CHECK(error_for(good, "road_id = \"8\"\n") == f + ":2: <OpenDRIVE>: no <road id=\"8\"> (roads: \"7\")");
  // A lane that does not exist: at its laneSection.
  CHECK(error_for(good, "road_id = \"7\"\nlane_id = -2\n") ==
        f + ":" + std::to_string(LineOf(good, "<laneSection")) +
            ": <laneSection>: road \"7\" has no lane -2 in its laneSection at s = 0 (lanes: -1, 0, 1)");
  // A negative friction: at the material.
  const std::string negative = OneRoad("<material sOffset=\"0\" friction=\"-0.2\"/>");
  CHECK(error_for(negative, "road_id = \"7\"\n") ==
        f + ":" + std::to_string(LineOf(negative, "<material")) +
            ": <material>: attribute friction = -0.2 is negative");
  const std::string nan = OneRoad("<material sOffset=\"0\" friction=\"high\"/>");
  CHECK(error_for(nan, "road_id = \"7\"\n") ==
        f + ":" + std::to_string(LineOf(nan, "<material")) +
            ": <material>: attribute friction = \"high\" is not a finite number");
  // An envelope that would reach 0.
  const std::string ice = OneRoad("<material sOffset=\"0\" friction=\"0.08\"/>");
  CHECK(error_for(ice, "road_id = \"7\"\n") == f + ":" + std::to_string(LineOf(ice, "<material")) +
                                                   ": <material>: friction = 0.08 ± road.friction_half_width "
                                                   "0.1 gives the envelope [-0.02, 0.18], outside (0, 10)");
  // A surface code the table does not have.
  const std::string gravel = OneRoad("<material sOffset=\"0\" surface=\"gravel\" friction=\"0.6\"/>");
  CHECK(error_for(gravel, "road_id = \"7\"\nmapping = \"surface\"\n") ==
        f + ":" + std::to_string(LineOf(gravel, "<material")) +
            ": <material>: surface = \"gravel\" is not in the class table (codes: \"damp\", \"dry\", "
            "\"ice\", \"snow\", \"wet\")");
  // Materials out of order.
  const std::string order =
      OneRoad("<material sOffset=\"20\" friction=\"0.5\"/><material sOffset=\"10\" friction=\"0.4\"/>");
  CHECK(error_for(order, "road_id = \"7\"\n")
            .find(":" + std::to_string(LineOf(order, "<material")) +
                  ": <material>: sOffset = 10 is not greater than the previous material's 20") !=
        std::string::npos);
  // No length.
  CHECK(error_for(OneRoad("", "id=\"7\""), "road_id = \"7\"\n") ==
        f + ":3: <road>: missing attribute length");
  // Following a successor that is a junction.
  const std::string junction =
      OneRoad("", "length=\"100\" id=\"7\"",
              "    <link><successor elementType=\"junction\" elementId=\"3\"/></link>\n");
  CHECK(error_for(junction, "road_id = \"7\"\nfollow_successors = 1\n") ==
        f + ":4: <successor>: the successor is a junction, not a road (junctions are not followed; lower "
            "road.follow_successors to 0)");
  // Not XML; not OpenDRIVE.
  CHECK(error_for("<OpenDRIVE>\n  <road id=\"7\">\n</OpenDRIVE>\n", "road_id = \"7\"\n")
            .find(f + ":3: not a valid XML file: ") == 0);
  CHECK(error_for("<?xml version=\"1.0\"?>\n<svg/>\n", "road_id = \"7\"\n") ==
        f + ":2: not an OpenDRIVE file (its root element is <svg>, expected <OpenDRIVE>)");
  // An unreadable file: at the key that names it.
  fs::remove(d / "track.xodr");
  CHECK(OpendriveErrorOf(d / "s.toml")
            .find("s.toml:11:13: key 'road.opendrive': no such file \"track.xodr\"") != std::string::npos);
  // The road length is the file's; transitions would be overwritten by the materials.
  WriteFile(d / "track.xodr", good);
  WriteFile(d / "len.toml", Scenario("road_id = \"7\"\n") + "\n[sim]\nroad_length_m = 50\n");
  CHECK(OpendriveErrorOf(d / "len.toml")
            .find("key 'sim.road_length_m': the road length comes from road.opendrive (100 m") !=
        std::string::npos);
  WriteFile(d / "tr.toml", Scenario("road_id = \"7\"\n") +
                               "\n[[friction.transitions]]\nat_m = 50\nlower = 0.2\nupper = 0.4\n");
  CHECK(OpendriveErrorOf(d / "tr.toml")
            .find("key 'friction.transitions': the envelopes come from the <material> records") !=
        std::string::npos);
  WriteFile(d / "noid.toml", Scenario(""));
  CHECK(OpendriveErrorOf(d / "noid.toml").find("key 'road.road_id': missing key") != std::string::npos);
}

TEST_CASE("element lines are right in a file with CRLF line ends") {
  std::string crlf;
  const std::string lf = OneRoad("<material sOffset=\"0\" friction=\"-1\"/>");
  for (char c : lf) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  try {
    fasp::sim::ReadOpenDriveLane(crlf, "t.xodr", "7", -1, 0);
    FAIL("no error");
  } catch (const fasp::sim::ScenarioError& e) {
    CHECK(std::string(e.what()) == "t.xodr:" + std::to_string(LineOf(lf, "<material")) +
                                       ": <material>: attribute friction = -1 is negative");
  }
}
