// The field lists (sim/scenario/scenario_schema.h): struct defaults equal the lists' defaults, the
// committed docs/scenarios.md holds the generated key tables, and the effective parameters
// are read from the struct (a scenario changed in code reports what it runs).
#include <fstream>
#include <set>
#include <sstream>
#include <variant>

#include <catch2/catch.hpp>

#include "controller/supervisor.h"
#include "sim/plant/vehicle_plant.h"
#include "sim/scenario/scenario.h"
#include "sim/scenario/scenario_schema.h"
#include "tests/support/files.h"

namespace schema = fasp::sim::schema;
using fasp::sim::ParseScenario;
using fasp::sim::Scenario;

using fasp::testing::ReadFile;

namespace {

// The default a field gives in stored units, for the owner `o` (derived defaults read o).
template <class Owner>
schema::Value StoredDefault(const schema::Field<Owner>& f, const Owner& o) {
  schema::Value v = f.default_value ? *f.default_value : f.default_of(o);
  if (f.type == schema::Type::kNumber) v = std::get<double>(v) * f.scale;
  return v;
}

template <class Owner>
void CheckDefaults(const std::string& table, const std::vector<schema::Field<Owner>>& fields,
                   const Owner& o) {
  for (const auto& f : fields) {
    if (f.required()) continue;
    INFO(table + "." + f.key);
    const schema::Value file = StoredDefault(f, o);
    const schema::Value member = f.get(o);
    if (f.struct_default_differs.empty()) {
      CHECK(file == member);  // exact: the same bits
    } else {
      CHECK_FALSE(file == member);  // the documented difference still exists
    }
  }
}

}  // namespace

TEST_CASE("every struct default equals its field list's default") {
  const Scenario s;
  for (const auto& t : schema::ScenarioTables()) CheckDefaults(t.name, t.fields, s);
  CheckDefaults("friction.transitions", schema::TransitionFields(), fasp::gp::EnvelopeStep{});
  CheckDefaults("friction.observations", schema::ObservationFields(), fasp::gp::FrictionObservation{});
}

TEST_CASE("the prediction model's τ_av and k_d defaults are the built-in vehicle's") {
  const fasp::controller::SupervisorOptions o;
  const fasp::sim::VehicleParams v;
  CHECK(o.lag_s == v.actuator_time_constant_s);
  CHECK(o.drag_per_m == v.drag_per_m());
  // The paper's files write k_d rounded to three digits.
  CHECK(v.drag_per_m() == Approx(2.46e-4).epsilon(2e-3));
}

TEST_CASE("every member of a table has one field, and keys are unique") {
  std::set<std::string> keys;
  size_t n = 0;
  for (const auto& t : schema::ScenarioTables()) {
    for (const auto& f : t.fields) {
      keys.insert(t.name + "." + f.key);
      ++n;
      CHECK_FALSE(f.meaning.empty());
      CHECK_FALSE(f.paper.empty());
    }
  }
  CHECK(keys.size() == n);
  // VehicleParams has 32 parameters; gravity is the project's constant, not a vehicle key.
  CHECK(schema::FindTable("vehicle")->fields.size() == 31);
}

TEST_CASE("every field reads its value from the file into its member") {
  // Set each number key to a value inside its range that differs from the default, one at
  // a time, and read it back through the struct (catches a field bound to the wrong member).
  const std::string base = R"([scenario]
name = "t"
mode = "acc"
initial_speed_kph = 70
[friction]
lower = 0.3
upper = 0.5
)";
  for (const auto& t : schema::ScenarioTables()) {
    for (const auto& f : t.fields) {
      if (f.type != schema::Type::kNumber || t.name == "scenario" || t.name == "friction") continue;
      const Scenario def = ParseScenario(base, "x.toml").base;
      const double now = std::get<double>(f.get(def)) / f.scale;
      double v = now * 1.01 + (now == 0.0 ? 0.001 : 0.0);
      const schema::Range r = f.range_of ? f.range_of(def) : f.range;
      if (!r.Contains(v)) v = now * 0.99;
      if (!r.Contains(v) || v == now) continue;
      INFO(t.name + "." + f.key + " = " + schema::FormatNumber(v));
      Scenario s;
      try {
        s = ParseScenario(base + "[" + t.name + "]\n" + f.key + " = " + schema::FormatNumber(v) + "\n",
                          "x.toml")
                .base;
      } catch (const std::exception& e) {
        // A rule between keys may refuse the changed value (e.g. the lag bound); then the
        // message must name the key.
        CHECK_THAT(e.what(), Catch::Contains(t.name));
        continue;
      }
      CHECK(std::get<double>(f.get(s)) == v * f.scale);
      // Only this member changed among the table's fields.
      for (const auto& g : t.fields) {
        if (g.key == f.key || g.default_of) continue;
        INFO("other " + g.key);
        CHECK(g.get(s) == g.get(def));
      }
    }
  }
}

TEST_CASE("docs/scenarios.md holds the generated key tables") {
  const std::string doc = ReadFile(std::string(FASP_SOURCE_DIR) + "/docs/scenarios.md");
  REQUIRE_FALSE(doc.empty());
  // Regenerate with `fasp keys --update-doc docs/scenarios.md`.
  CHECK(schema::UpdateGeneratedBlocks(doc) == doc);
  for (const std::string& name : schema::KeysTableNames()) {
    INFO(name);
    CHECK(doc.find("<!-- fasp keys --markdown " + name + " -->") != std::string::npos);
  }
}

TEST_CASE("the generated blocks are replaced and the rest of the text kept") {
  const std::string doc =
      "intro\n<!-- fasp keys --markdown aeb -->\nstale\n<!-- end of generated table -->\nafter\n";
  const std::string out = schema::UpdateGeneratedBlocks(doc);
  CHECK(out.rfind("intro\n<!-- fasp keys --markdown aeb -->\n| key |", 0) == 0);
  CHECK_THAT(
      out, Catch::Contains("| `stop_at_m` |") && Catch::EndsWith("<!-- end of generated table -->\nafter\n"));
  CHECK_THROWS_AS(schema::UpdateGeneratedBlocks(
                      "<!-- fasp keys --markdown nosuch -->\nx\n<!-- end of generated table -->"),
                  std::invalid_argument);
  CHECK_THROWS_AS(schema::UpdateGeneratedBlocks("<!-- fasp keys --markdown aeb -->\nx\n"),
                  std::invalid_argument);
}

TEST_CASE("effective parameters come from the struct, in file units") {
  auto set =
      fasp::sim::LoadScenarioFile(std::string(FASP_SOURCE_DIR) + "/assets/scenarios/table1_aeb_risk.toml");
  Scenario s = set.combinations[1];
  auto find = [](const std::vector<std::pair<std::string, std::string>>& p, const std::string& k) {
    for (const auto& [key, v] : p) {
      if (key == k) return v;
    }
    return std::string("<absent>");
  };
  auto params = fasp::sim::EffectiveParameters(s);
  CHECK(find(params, "controller.risk") == "0.05");
  CHECK(find(params, "controller.ref_speed_kph") == "70");
  CHECK(find(params, "scenario.initial_speed_kph") == "60");
  CHECK(find(params, "controller.braking_model") == "\"paper\"");
  CHECK(find(params, "vehicle.mass_kg") == "2100");
  CHECK(find(params, "controller.drag_per_m") == "0.000246");
  // Changed in code (as the sensitivity stage does): the report shows what runs.
  s.controller.lag_s = 0.05;
  s.controller.target_speed_mps = 10.0 * fasp::sim::schema::kKph;
  params = fasp::sim::EffectiveParameters(s);
  CHECK(find(params, "controller.lag_s") == "0.05");
  CHECK(find(params, "controller.target_speed_kph") == "10");
  std::set<std::string> keys;
  for (const auto& [k, v] : params) keys.insert(k);
  CHECK(keys.size() == params.size());
}

TEST_CASE("keys text lists every key with unit, default and range") {
  const std::string text = schema::KeysText();
  CHECK_THAT(text, Catch::Contains("controller.risk") && Catch::Contains("[1e-12, 1)") &&
                       Catch::Contains("vehicle.mass_kg") && Catch::Contains("friction.transitions[].at_m"));
}
