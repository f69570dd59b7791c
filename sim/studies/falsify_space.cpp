// Space files of fasp falsify and the map from a point to a feasible road (falsify_space.h).
#include "sim/studies/falsify_space.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "sim/scenario/options_schema.h"

namespace fasp::sim {
namespace {

namespace fs = std::filesystem;
constexpr double kG = 9.81;
/// The ACC ego speed cap's drop-back (the longest of the random roads').
constexpr double kAccDropBackM = 120.0;

enum ModeMask { kAebOnly = 1, kAccOnly = 2, kBoth = 3 };
enum class Kind { kNumber, kBoolean, kName };

// One row of the parameter table: the name in the space file, its unit, the modes it belongs
// to, what it is, its allowed range and default, and the member of FalsifyRoad it fills.
struct Spec {
  const char* name;
  const char* unit;
  int modes;
  Kind kind;
  double min = 0.0, max = 0.0;  // numbers: the allowed range (closed)
  double default_number = 0.0;
  const char* default_name = "";   // booleans ("true"/"false") and names
  std::vector<std::string> names;  // names: the allowed values (empty: vehicle names)
  double FalsifyRoad::*number = nullptr;
  bool FalsifyRoad::*boolean = nullptr;
  std::string FalsifyRoad::*text = nullptr;
  const char* meaning;
};

Spec Number(const char* name, const char* unit, int modes, double min, double max, double def,
            double FalsifyRoad::*member, const char* meaning) {
  return Spec{name, unit, modes, Kind::kNumber, min, max, def, "", {}, member, nullptr, nullptr, meaning};
}

Spec Boolean(const char* name, int modes, const char* def, bool FalsifyRoad::*member, const char* meaning) {
  return Spec{name, "–", modes, Kind::kBoolean, 0.0, 0.0, 0.0, def, {}, nullptr, member, nullptr, meaning};
}

Spec Name(const char* name, int modes, const char* def, std::vector<std::string> names,
          std::string FalsifyRoad::*member, const char* meaning) {
  return Spec{name,    "–",     modes,  Kind::kName, 0.0, 0.0, 0.0, def, std::move(names),
              nullptr, nullptr, member, meaning};
}

const std::vector<Spec>& Specs() {
  using R = FalsifyRoad;
  static const std::vector<Spec> kSpecs = {
      Number("risk", "–", kBoth, 1e-6, 0.5, 0.1, &R::risk,
             "α, the prescribed risk (controller.risk) the hit rate is judged against"),
      Number("initial_speed_kph", "km/h", kAebOnly, 10.0, 150.0, 60.0, &R::initial_speed_kph,
             "AEB: V_0, the ego's initial speed"),
      Number("ref_speed_ratio", "–", kAebOnly, 1.0, 2.0, 1.2, &R::ref_speed_ratio,
             "AEB: the reference speed over V_0 (controller.ref_speed_kph = ratio × V_0, at most 150 km/h or "
             "V_0)"),
      Number("stop_distance_m", "m", kAebOnly, 5.0, 200.0, 30.0, &R::stop_distance_m,
             "AEB: stop_at_m − braking_start_m (also the cruise stopping distance); the braking point leaves "
             "room to shed the reference speed at half the lowest lower bound"),
      Number(
          "initial_speed_kph", "km/h", kAccOnly, 20.0, 130.0, 70.0, &R::initial_speed_kph,
          "ACC: the ego's initial (and reference) speed, capped at √(2 g μ_min · 120 m) (the gap the chance "
          "constraint needs stays within a 120 m drop-back)"),
      Number("lead_speed_drop_kph", "km/h", kAccOnly, 0.0, 60.0, 10.0, &R::lead_speed_drop_kph,
             "ACC: the lead's speed below the ego's (lead speed at least 15 km/h)"),
      Number("initial_gap_m", "m", kAccOnly, 10.0, 200.0, 50.0, &R::initial_gap_m, "ACC: acc.initial_gap_m"),
      Number("lead_brake_at_m", "m", kAccOnly, 50.0, 500.0, 175.0, &R::lead_brake_at_m,
             "ACC: acc.lead_brake_at_m, where the lead starts braking"),
      Number("lower", "–", kBoth, 0.05, 1.2, 0.6, &R::lower,
             "μ_envL, the envelope's lower bound (friction.lower)"),
      Number("friction_width", "–", kBoth, 0.01, 0.8, 0.4, &R::friction_width,
             "μ_envU − μ_envL (friction.upper = lower + width)"),
      Boolean("spatially_uniform", kBoth, "false", &R::spatially_uniform,
              "one friction value per road (friction.spatially_uniform); such a road has no transitions"),
      Number("length_scale_m", "m", kBoth, 1.0, 500.0, 15.0, &R::length_scale_m,
             "ℓ, the Matérn-3/2 length scale (friction.length_scale_m)"),
      Name(
          "transitions", kBoth, "none", {"none", "step", "patch"}, &R::transitions,
          "\"none\"; \"step\": one sigmoid transition to the second envelope; \"patch\": the second envelope "
          "between two transitions"),
      Number("second_lower", "–", kBoth, 0.05, 1.2, 0.2, &R::second_lower,
             "the second envelope's lower bound (after the step, inside the patch)"),
      Number("second_width", "–", kBoth, 0.01, 0.8, 0.2, &R::second_width,
             "the second envelope's upper − lower"),
      Number("transition_at_m", "m", kBoth, -100.0, 100.0, 0.0, &R::transition_at_m,
             "where the (first) transition is, from the event: the AEB braking point, the ACC lead's braking "
             "point"),
      Number("transition_width_m", "m", kBoth, 0.0, 20.0, 2.0, &R::transition_width_m,
             "the sigmoid's width (friction.transitions.width_m)"),
      Number("patch_length_m", "m", kBoth, 1.0, 200.0, 10.0, &R::patch_length_m,
             "a patch's length (from the first transition to the second)"),
      Boolean("camera", kBoth, "false", &R::camera, "a forward camera ([camera])"),
      Number("camera_view_m", "m", kBoth, 5.0, 300.0, 100.0, &R::camera_view_m, "camera.view_distance_m"),
      Number("camera_confidence", "–", kBoth, 0.01, 1.0, 0.8, &R::camera_confidence,
             "camera.confidence_at_view"),
      Name(
          "vehicle", kBoth, "builtin", {}, &R::vehicle,
          "\"builtin\" (no scenario.vehicle: the built-in SUV) or a vehicle file's name (\"sedan\", \"suv\", "
          "\"van\": assets/vehicles)"),
  };
  return kSpecs;
}

int MaskOf(Mode m) {
  return m == Mode::kAeb ? kAebOnly : kAccOnly;
}

std::vector<const Spec*> SpecsOf(Mode mode) {
  std::vector<const Spec*> out;
  for (const Spec& s : Specs()) {
    if (s.modes & MaskOf(mode)) out.push_back(&s);
  }
  return out;
}

std::string Num(double v) {
  return schema::FormatNumber(v);
}

/// v with 4 significant digits, for descriptions.
std::string G4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

/// v to 4 significant digits (the precision the road's file is written with).
double Round4(double v) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  const double e = std::floor(std::log10(std::fabs(v)));
  const double scale = std::pow(10.0, 3.0 - e);
  return std::round(v * scale) / scale;
}

std::string SpaceWhere(const toml::source_region& r, const std::string& file) {
  std::ostringstream o;
  o << file;
  if (r.begin.line > 0) o << ':' << r.begin.line << ':' << r.begin.column;
  return o.str();
}

[[noreturn]] void Fail(const std::string& file, const toml::source_region& r, const std::string& key,
                       const std::string& what) {
  throw ScenarioError(SpaceWhere(r, file) + ": key '" + key + "': " + what);
}

std::string SpaceTypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    default:
      return "a date or time";
  }
}

std::optional<double> NumberOf(const toml::node& n) {
  if (auto v = n.as_floating_point()) return v->get();
  if (auto v = n.as_integer()) return static_cast<double>(v->get());
  return std::nullopt;
}

std::string Expected(const Spec& s) {
  switch (s.kind) {
    case Kind::kNumber:
      return "a number (fixed), [lo, hi] or { range = [lo, hi], scale = \"linear\" | \"log\" }";
    case Kind::kBoolean:
      return "true, false, or a list of them ([true, false])";
    case Kind::kName:
      return "a string, or a list of strings";
  }
  return "";
}

std::string AllowedText(const Spec& s) {
  return "[" + Num(s.min) + ", " + Num(s.max) + "]";
}

bool IsSpaceVehicleName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

void CheckVehicle(const std::string& name, const ReadOptions& read, const std::string& file,
                  const toml::source_region& r, const std::string& key) {
  if (name == "builtin") return;
  if (!IsSpaceVehicleName(name)) {
    Fail(file, r, key,
         "\"" + name + "\" is not a vehicle name (letters, digits, _ and -, e.g. \"van\"; or \"builtin\")");
  }
  std::string looked;
  std::error_code ec;
  for (const fs::path& d : read.vehicle_dirs) {
    const fs::path p = (d / (name + ".toml")).lexically_normal();
    if (fs::is_regular_file(p, ec)) return;
    looked += (looked.empty() ? "" : ", ") + p.string();
  }
  Fail(file, r, key,
       "no vehicle \"" + name + "\" (looked for " + (looked.empty() ? "nothing: no vehicle folder" : looked) +
           ")");
}

// A number parameter: a number, [lo, hi], or { range = [lo, hi], scale = "..." }.
void ReadNumber(const Spec& s, const toml::node& n, const std::string& file, const std::string& key,
                SpaceDimension* d) {
  auto check_in = [&](double v, const toml::source_region& r) {
    if (!(v >= s.min && v <= s.max)) {
      Fail(file, r, key, "value " + Num(v) + " is outside the allowed range " + AllowedText(s));
    }
  };
  if (auto v = NumberOf(n)) {
    check_in(*v, n.source());
    d->lo = d->hi = *v;
    return;
  }
  const toml::array* range = n.as_array();
  const toml::node* range_node = &n;
  if (const toml::table* t = n.as_table()) {
    range = nullptr;
    for (const auto& [k, v] : *t) {
      const std::string sub(k.str());
      if (sub == "range") {
        range = v.as_array();
        range_node = &v;
        if (!range) Fail(file, v.source(), key + ".range", "expected [lo, hi], got " + SpaceTypeName(v));
      } else if (sub == "scale") {
        const auto* str = v.as_string();
        const std::string text = str ? std::string(str->get()) : "";
        if (text == "log") {
          d->scale = SpaceScale::kLog;
        } else if (text == "linear") {
          d->scale = SpaceScale::kLinear;
        } else {
          Fail(file, v.source(), key + ".scale",
               "expected \"linear\" or \"log\", got " + (str ? "\"" + text + "\"" : SpaceTypeName(v)));
        }
      } else {
        Fail(file, k.source(), key + "." + sub, "unknown key (known keys here: range, scale)");
      }
    }
    if (!range) Fail(file, n.source(), key, "missing required key 'range' ([lo, hi])");
  }
  if (!range) Fail(file, n.source(), key, "expected " + Expected(s) + ", got " + SpaceTypeName(n));
  if (range->size() != 2) {
    Fail(file, range_node->source(), key,
         "expected [lo, hi] (two numbers), got an array of " + std::to_string(range->size()));
  }
  const auto lo = NumberOf(*range->get(0));
  const auto hi = NumberOf(*range->get(1));
  if (!lo || !hi) Fail(file, range_node->source(), key, "expected [lo, hi] (two numbers)");
  if (!(*lo < *hi)) {
    Fail(file, range_node->source(), key,
         "empty range [" + Num(*lo) + ", " + Num(*hi) +
             "]: lo must be less than hi (a single number fixes the parameter)");
  }
  check_in(*lo, range->get(0)->source());
  check_in(*hi, range->get(1)->source());
  if (d->scale == SpaceScale::kLog && !(*lo > 0.0)) {
    Fail(file, range_node->source(), key,
         "a log scale needs a positive range, got [" + Num(*lo) + ", " + Num(*hi) + "]");
  }
  d->lo = *lo;
  d->hi = *hi;
}

// A boolean or name parameter: one value, or a list of distinct values.
void ReadChoices(const Spec& s, const toml::node& n, const std::string& file, const std::string& key,
                 const ReadOptions& read, SpaceDimension* d) {
  d->choice = true;
  auto one = [&](const toml::node& v) {
    std::string text;
    if (s.kind == Kind::kBoolean) {
      const auto* b = v.as_boolean();
      if (!b) Fail(file, v.source(), key, "expected " + Expected(s) + ", got " + SpaceTypeName(v));
      text = b->get() ? "true" : "false";
    } else {
      const auto* str = v.as_string();
      if (!str) Fail(file, v.source(), key, "expected " + Expected(s) + ", got " + SpaceTypeName(v));
      text = std::string(str->get());
      if (!s.names.empty() && std::find(s.names.begin(), s.names.end(), text) == s.names.end()) {
        std::string allowed;
        for (const std::string& a : s.names) allowed += (allowed.empty() ? "\"" : ", \"") + a + "\"";
        Fail(file, v.source(), key, "value \"" + text + "\" is not allowed; one of " + allowed);
      }
      if (s.names.empty()) CheckVehicle(text, read, file, v.source(), key);
    }
    if (std::find(d->choices.begin(), d->choices.end(), text) != d->choices.end()) {
      Fail(file, v.source(), key, "value " + text + " is listed twice");
    }
    d->choices.push_back(text);
  };
  if (const toml::array* a = n.as_array()) {
    if (a->empty()) Fail(file, n.source(), key, "empty list of choices (give at least one value)");
    for (const toml::node& v : *a) one(v);
  } else {
    one(n);
  }
}

SpaceDimension DefaultDimension(const Spec& s) {
  SpaceDimension d;
  d.name = s.name;
  if (s.kind == Kind::kNumber) {
    d.lo = d.hi = s.default_number;
  } else {
    d.choice = true;
    d.choices = {s.default_name};
  }
  return d;
}

std::string ReadText(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw ScenarioError(path.string() + ": no such file (expected a falsify space file)");
  if (fs::is_directory(path, ec)) throw ScenarioError(path.string() + ": is a directory, not a space file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path.string() + ": cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::vector<int> FalsifySpace::Free() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < dimensions.size(); ++i) {
    if (!dimensions[i].fixed()) out.push_back(static_cast<int>(i));
  }
  return out;
}

const SpaceDimension& FalsifySpace::Dimension(const std::string& name) const {
  for (const SpaceDimension& d : dimensions) {
    if (d.name == name) return d;
  }
  throw std::out_of_range("falsify space: no parameter " + name);
}

std::vector<std::string> FalsifyParameterNames(Mode mode) {
  std::vector<std::string> out;
  for (const Spec* s : SpecsOf(mode)) out.emplace_back(s->name);
  return out;
}

std::vector<std::string> FalsifyParameterDocRows() {
  std::vector<std::string> rows;
  for (const Spec& s : Specs()) {
    const std::string modes = s.modes == kBoth ? "both" : (s.modes == kAebOnly ? "aeb" : "acc");
    std::string allowed, def;
    if (s.kind == Kind::kNumber) {
      allowed = AllowedText(s);
      def = Num(s.default_number);
    } else if (s.kind == Kind::kBoolean) {
      allowed = "true, false";
      def = s.default_name;
    } else {
      for (const std::string& n : s.names) allowed += (allowed.empty() ? "" : ", ") + ("\"" + n + "\"");
      if (allowed.empty()) allowed = "vehicle names";
      def = std::string("\"") + s.default_name + "\"";
    }
    rows.push_back("| `" + std::string(s.name) + "` | " + modes + " | " + s.unit + " | " + allowed + " | " +
                   def + " | " + s.meaning + " |");
  }
  return rows;
}

FalsifySpace ParseFalsifySpace(const std::string& text, const std::string& file, const ReadOptions& read) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw ScenarioError(file +
                        ": the file is empty (expected a falsify space file with [space] and [parameters])");
  }
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw ScenarioError(SpaceWhere(e.source(), file) +
                        ": not a valid TOML file: " + std::string(e.description()));
  }
  FalsifySpace space;
  space.source_path = file;
  space.source_text = text;
  space.name = fs::path(file).stem().string();
  const toml::table* head = nullptr;
  const toml::table* params = nullptr;
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key == "space") {
      head = v.as_table();
      if (!head) Fail(file, v.source(), key, "expected a table [space], got " + SpaceTypeName(v));
    } else if (key == "parameters") {
      params = v.as_table();
      if (!params) Fail(file, v.source(), key, "expected a table [parameters], got " + SpaceTypeName(v));
    } else {
      Fail(file, k.source(), key, "unknown key (known tables: space, parameters)");
    }
  }
  if (!head)
    throw ScenarioError(file + ":1:1: missing required table [space] (keys mode, name, description)");
  bool have_mode = false;
  for (const auto& [k, v] : *head) {
    const std::string key = "space." + std::string(k.str());
    const auto* str = v.as_string();
    if (key == "space.mode") {
      const std::string m = str ? std::string(str->get()) : "";
      if (m == "aeb") {
        space.mode = Mode::kAeb;
      } else if (m == "acc") {
        space.mode = Mode::kAcc;
      } else {
        Fail(file, v.source(), key,
             (str ? "value \"" + m + "\" is not allowed" : "expected a string, got " + SpaceTypeName(v)) +
                 "; one of \"aeb\", \"acc\"");
      }
      have_mode = true;
    } else if (key == "space.name" || key == "space.description") {
      if (!str) Fail(file, v.source(), key, "expected a string, got " + SpaceTypeName(v));
      (key == "space.name" ? space.name : space.description) = std::string(str->get());
    } else {
      Fail(file, k.source(), key, "unknown key (known keys here: mode, name, description)");
    }
  }
  if (!have_mode) Fail(file, head->source(), "space.mode", "missing required key (\"aeb\" or \"acc\")");

  const std::vector<const Spec*> specs = SpecsOf(space.mode);
  for (const Spec* s : specs) space.dimensions.push_back(DefaultDimension(*s));
  if (params) {
    for (const auto& [k, v] : *params) {
      const std::string name(k.str());
      const std::string key = "parameters." + name;
      std::size_t i = 0;
      while (i < specs.size() && specs[i]->name != name) ++i;
      if (i == specs.size()) {
        const Mode other = space.mode == Mode::kAeb ? Mode::kAcc : Mode::kAeb;
        const std::vector<std::string> others = FalsifyParameterNames(other);
        if (std::find(others.begin(), others.end(), name) != others.end()) {
          Fail(file, k.source(), key,
               std::string("not a parameter of mode \"") + (space.mode == Mode::kAeb ? "aeb" : "acc") + "\"");
        }
        std::string known;
        for (const Spec* s : specs) known += (known.empty() ? "" : ", ") + std::string(s->name);
        Fail(file, k.source(), key, "unknown key (known keys here: " + known + ")");
      }
      SpaceDimension d;
      d.name = name;
      d.from_file = true;
      if (specs[i]->kind == Kind::kNumber) {
        ReadNumber(*specs[i], v, file, key, &d);
      } else {
        ReadChoices(*specs[i], v, file, key, read, &d);
      }
      space.dimensions[i] = std::move(d);
    }
  }
  if (space.Free().empty()) {
    throw ScenarioError(file + ": [parameters] varies nothing: give at least one range or list of choices");
  }
  return space;
}

FalsifySpace LoadFalsifySpace(const fs::path& path, const ReadOptions& read) {
  return ParseFalsifySpace(ReadText(path), path.string(), read);
}

double DimensionValue(const SpaceDimension& d, double u) {
  if (d.choice) return std::clamp(std::floor(u), 0.0, static_cast<double>(d.choices.size() - 1));
  if (d.fixed()) return d.lo;
  u = std::clamp(u, 0.0, 1.0);
  const double x = d.scale == SpaceScale::kLog ? d.lo * std::pow(d.hi / d.lo, u) : d.lo + u * (d.hi - d.lo);
  return std::clamp(Round4(x), d.lo, d.hi);
}

FalsifyRoad DecodePoint(const FalsifySpace& space, const SpacePoint& point) {
  const std::vector<const Spec*> specs = SpecsOf(space.mode);
  if (point.u.size() != specs.size() || space.dimensions.size() != specs.size()) {
    throw std::invalid_argument("DecodePoint: the point has " + std::to_string(point.u.size()) +
                                " coordinates, the space " + std::to_string(specs.size()));
  }
  FalsifyRoad r;
  r.mode = space.mode;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const Spec& s = *specs[i];
    const SpaceDimension& d = space.dimensions[i];
    const double x = DimensionValue(d, point.u[i]);
    if (s.kind == Kind::kNumber) {
      r.*s.number = x;
    } else {
      const std::string& c = d.choices[static_cast<std::size_t>(x)];
      if (s.kind == Kind::kBoolean) {
        r.*s.boolean = c == "true";
      } else {
        r.*s.text = (s.text == &FalsifyRoad::vehicle && c == "builtin") ? std::string() : c;
      }
    }
  }
  return r;
}

std::vector<std::string> ParameterValueTexts(const FalsifySpace& space, const FalsifyRoad& road) {
  std::vector<std::string> out;
  for (const Spec* s : SpecsOf(space.mode)) {
    if (s->kind == Kind::kNumber) {
      out.push_back(Num(road.*s->number));
    } else if (s->kind == Kind::kBoolean) {
      out.emplace_back(road.*s->boolean ? "true" : "false");
    } else {
      const std::string& t = road.*s->text;
      out.push_back(s->text == &FalsifyRoad::vehicle && t.empty() ? std::string("builtin") : t);
    }
  }
  return out;
}

RandomRoad BuildFalsifyRoad(const FalsifyRoad& p, const std::string& stem) {
  auto round = [](double x, double step) { return std::round(x / step) * step; };
  RandomRoad r;
  r.stem = stem;
  r.acc = p.mode == Mode::kAcc;
  r.vehicle = p.vehicle;
  r.risk = p.risk;
  r.lower = p.lower;
  r.upper = Round4(p.lower + p.friction_width);
  r.spatially_uniform = p.spatially_uniform;
  r.length_scale_m = p.length_scale_m;
  const int n_transitions =
      p.spatially_uniform ? 0 : (p.transitions == "step" ? 1 : (p.transitions == "patch" ? 2 : 0));
  const double second_upper = Round4(p.second_lower + p.second_width);
  const double mu_min = n_transitions > 0 ? std::min(p.lower, p.second_lower) : p.lower;
  r.camera = p.camera;
  r.camera_view_m = p.camera_view_m;
  r.camera_confidence = p.camera_confidence;

  double event_m = 0.0;
  std::ostringstream what;
  if (!r.acc) {
    const double v0 = p.initial_speed_kph / 3.6;
    r.initial_speed_kph = p.initial_speed_kph;
    // As the random roads: the reference at most 150 km/h (and never below V_0).
    r.ref_speed_kph =
        std::max(p.initial_speed_kph, std::min(150.0, Round4(p.initial_speed_kph * p.ref_speed_ratio)));
    const double v_ref = r.ref_speed_kph / 3.6;
    // Room to reach the stop's entry speed before it at half the lowest lower bound.
    r.braking_start_m = round(30.0 + v_ref * v_ref / (kG * mu_min), 1.0);
    r.stop_at_m = r.braking_start_m + p.stop_distance_m;
    r.road_length_m = r.stop_at_m + 60.0;
    r.max_time_s = std::min(120.0, round(20.0 + 3.0 * r.stop_at_m / v0, 1.0));
    event_m = r.braking_start_m;
    what << "AEB, " << Num(r.initial_speed_kph) << " km/h (ref " << Num(r.ref_speed_kph) << "), "
         << Num(p.stop_distance_m) << " m stop";
  } else {
    const double v_cap = std::sqrt(2.0 * kG * mu_min * kAccDropBackM);
    const double v0 = std::min(p.initial_speed_kph / 3.6, std::max(v_cap, 20.0 / 3.6));
    r.initial_speed_kph = std::min(p.initial_speed_kph, Round4(3.6 * v0));
    r.ref_speed_kph = r.initial_speed_kph;
    r.lead_speed_kph = Round4(std::max(15.0, r.initial_speed_kph - p.lead_speed_drop_kph));
    r.gap_m = p.initial_gap_m;
    r.lead_brake_at_m = p.lead_brake_at_m;
    const double vl = r.lead_speed_kph / 3.6;
    r.road_length_m = round(r.lead_brake_at_m + r.gap_m + vl * vl / (2.0 * kG * mu_min) + 100.0, 1.0);
    r.max_time_s = std::min(120.0, round(20.0 + 2.0 * r.road_length_m / vl, 1.0));
    event_m = r.lead_brake_at_m;
    what << "ACC, ego " << Num(r.initial_speed_kph) << " km/h behind a " << Num(r.lead_speed_kph)
         << " km/h lead " << Num(r.gap_m) << " m ahead braking at " << Num(r.lead_brake_at_m) << " m";
  }
  if (n_transitions > 0) {
    const double at = round(event_m + p.transition_at_m, 0.01);
    r.transitions.push_back({at, p.transition_width_m, p.second_lower, second_upper});
    if (n_transitions == 2) {
      r.transitions.push_back({round(at + p.patch_length_m, 0.01), p.transition_width_m, r.lower, r.upper});
    }
  }
  std::ostringstream d;
  d << what.str() << "; friction " << Num(r.lower) << "–" << Num(r.upper);
  if (r.spatially_uniform) {
    d << ", one value per road";
  } else {
    d << ", Matérn ℓ = " << Num(r.length_scale_m) << " m";
  }
  if (n_transitions == 1) {
    d << ", step to " << Num(p.second_lower) << "–" << Num(second_upper) << " at "
      << Num(r.transitions[0].at_m) << " m";
  }
  if (n_transitions == 2) {
    d << ", " << Num(p.second_lower) << "–" << Num(second_upper) << " patch " << Num(r.transitions[0].at_m)
      << "–" << Num(r.transitions[1].at_m) << " m";
  }
  if (r.camera)
    d << ", camera " << G4(100.0 * r.camera_confidence) << " % at " << Num(r.camera_view_m) << " m";
  if (!r.vehicle.empty()) d << ", " << r.vehicle;
  d << "; risk " << G4(100.0 * r.risk) << " %";
  r.description = d.str();
  return r;
}

}  // namespace fasp::sim
