// Scenario TOML loading: a strict typed reader over toml++ tables (every key known,
// typed and range-checked, errors at file:line:column) and [[sweep]] expansion.
#include "sim/scenario.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#define TOML_ENABLE_FORMATTERS 1
#include <toml++/toml.h>

namespace fasp::sim {
namespace {

constexpr double kKph = 1.0 / 3.6;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  std::string Text() const {
    auto num = [](double v) {
      if (std::isinf(v)) return std::string(v < 0 ? "-inf" : "inf");
      std::ostringstream o;
      o << v;
      return o.str();
    };
    return std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
  }
  bool Contains(double v) const {
    if (!std::isfinite(v)) return false;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
};
Range Open(double lo, double hi) { return {lo, hi, true, true}; }
// Road positions [m]. Assumption (issue 13): within ±1000 km, where double precision still
// resolves 1e-10 m and the GP integrals stay bounded; 1e300 made runs hang.
Range Position() { return {-1e6, 1e6, false, false}; }
Range Closed(double lo, double hi) { return {lo, hi, false, false}; }
Range Positive() { return {0.0, kInf, true, true}; }
Range NonNegative() { return {0.0, kInf, false, true}; }

std::string Repr(const toml::node& n) {
  std::ostringstream o;
  if (auto s = n.as_string()) {
    o << '"' << s->get() << '"';
  } else if (n.is_table()) {
    o << "a table";
  } else if (n.is_array()) {
    o << "an array";
  } else {
    n.visit([&](auto&& v) { o << v; });
  }
  return o.str();
}

std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    default: return "a date/time";
  }
}

std::string FormatValue(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  // Shortest representation that round-trips.
  for (int p = 1; p <= 17; ++p) {
    char b2[64];
    std::snprintf(b2, sizeof b2, "%.*g", p, v);
    if (std::strtod(b2, nullptr) == v) return b2;
  }
  return buf;
}

/// Context shared by the readers of one file.
struct Context {
  std::string file;
  /// dotted key -> where a sweep overrode it (so errors point at the sweep value).
  std::map<std::string, toml::source_region> overridden;
  std::vector<std::pair<std::string, std::string>> effective;

  std::string Where(const std::string& key, const toml::source_region& r) const {
    toml::source_region region = r;
    if (auto it = overridden.find(key); it != overridden.end()) {
      region = it->second;
    } else if (region.begin.line == 0) {
      // A table created by a sweep override has no source: point at the sweep value.
      for (const auto& [k, r] : overridden) {
        if (k.rfind(key + ".", 0) == 0) region = r;
      }
    }
    std::ostringstream o;
    o << file;
    if (region.begin.line > 0) o << ':' << region.begin.line << ':' << region.begin.column;
    return o.str();
  }
  [[noreturn]] void Fail(const std::string& key, const toml::source_region& r,
                         const std::string& what) const {
    throw ScenarioError(Where(key, r) + ": key '" + key + "': " + what);
  }
};

/// Reads one TOML table: typed getters with defaults and ranges; Finish() rejects
/// unknown keys.
class TableReader {
 public:
  TableReader(Context& ctx, const toml::table* table, std::string prefix)
      : ctx_(ctx), table_(table), prefix_(std::move(prefix)) {}

  bool present() const { return table_ != nullptr; }
  const toml::source_region& region() const {
    static const toml::source_region kNone{};
    return table_ ? table_->source() : kNone;
  }
  std::string Key(const std::string& k) const { return prefix_.empty() ? k : prefix_ + "." + k; }

  const toml::node* Get(const std::string& k) {
    seen_.insert(k);
    return table_ ? table_->get(k) : nullptr;
  }

  double Number(const std::string& k, std::optional<double> def, Range range,
                double scale = 1.0) {
    const toml::node* n = Get(k);
    double v;
    if (!n) {
      if (!def) ctx_.Fail(Key(k), region(), "missing required key (a number in " + range.Text() + ")");
      v = *def;
    } else if (auto f = n->as_floating_point()) {
      v = f->get();
    } else if (auto i = n->as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      ctx_.Fail(Key(k), n->source(), "expected a number in " + range.Text() + ", got " +
                                         TypeName(*n) + " (" + Repr(*n) + ")");
    }
    if (!range.Contains(v)) {
      ctx_.Fail(Key(k), n ? n->source() : region(),
                "value " + FormatValue(v) + " is out of range; allowed " + range.Text());
    }
    ctx_.effective.emplace_back(Key(k), FormatValue(v));
    return v * scale;
  }

  int Integer(const std::string& k, std::optional<long long> def, long long lo, long long hi) {
    const toml::node* n = Get(k);
    long long v;
    std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!n) {
      if (!def) ctx_.Fail(Key(k), region(), "missing required key (an integer in " + range + ")");
      v = *def;
    } else if (auto i = n->as_integer()) {
      v = i->get();
    } else {
      ctx_.Fail(Key(k), n->source(), "expected an integer in " + range + ", got " + TypeName(*n) +
                                         " (" + Repr(*n) + ")");
    }
    if (v < lo || v > hi) {
      ctx_.Fail(Key(k), n ? n->source() : region(),
                "value " + std::to_string(v) + " is out of range; allowed " + range);
    }
    ctx_.effective.emplace_back(Key(k), std::to_string(v));
    return static_cast<int>(v);
  }

  bool Boolean(const std::string& k, bool def) {
    const toml::node* n = Get(k);
    bool v = def;
    if (n) {
      auto b = n->as_boolean();
      if (!b) {
        ctx_.Fail(Key(k), n->source(),
                  "expected true or false, got " + TypeName(*n) + " (" + Repr(*n) + ")");
      }
      v = b->get();
    }
    ctx_.effective.emplace_back(Key(k), v ? "true" : "false");
    return v;
  }

  std::string String(const std::string& k, std::optional<std::string> def,
                     const std::vector<std::string>& allowed = {}) {
    const toml::node* n = Get(k);
    std::string v;
    std::string allowed_text;
    for (size_t i = 0; i < allowed.size(); ++i) {
      allowed_text += (i ? ", \"" : "\"") + allowed[i] + "\"";
    }
    if (!n) {
      if (!def) {
        ctx_.Fail(Key(k), region(),
                  "missing required key (a string" +
                      (allowed.empty() ? std::string() : ": one of " + allowed_text) + ")");
      }
      v = *def;
    } else if (auto s = n->as_string()) {
      v = s->get();
    } else {
      ctx_.Fail(Key(k), n->source(), "expected a string" +
                                         (allowed.empty() ? std::string() : " (one of " + allowed_text + ")") +
                                         ", got " + TypeName(*n) + " (" + Repr(*n) + ")");
    }
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      ctx_.Fail(Key(k), n ? n->source() : region(),
                "value \"" + v + "\" is not allowed; one of " + allowed_text);
    }
    ctx_.effective.emplace_back(Key(k), "\"" + v + "\"");
    return v;
  }

  /// An array of tables (e.g. [[friction.transitions]]); empty when absent.
  std::vector<const toml::table*> TableArray(const std::string& k) {
    const toml::node* n = Get(k);
    std::vector<const toml::table*> out;
    if (!n) return out;
    auto arr = n->as_array();
    if (!arr) ctx_.Fail(Key(k), n->source(), "expected an array of tables ([[" + Key(k) + "]]), got " + TypeName(*n));
    for (const toml::node& e : *arr) {
      auto t = e.as_table();
      if (!t) ctx_.Fail(Key(k), e.source(), "expected a table in [[" + Key(k) + "]], got " + TypeName(e));
      out.push_back(t);
    }
    return out;
  }

  /// A sub-table (nullptr when absent; error when not a table).
  const toml::table* SubTable(const std::string& k) {
    const toml::node* n = Get(k);
    if (!n) return nullptr;
    auto t = n->as_table();
    if (!t) ctx_.Fail(Key(k), n->source(), "expected a table [" + Key(k) + "], got " + TypeName(*n));
    return t;
  }

  void Finish() const {
    if (!table_) return;
    for (auto&& [key, node] : *table_) {
      std::string k(key.str());
      if (!seen_.count(k)) {
        std::string known;
        for (const auto& s : seen_) known += (known.empty() ? "" : ", ") + s;
        ctx_.Fail(Key(k), key.source().begin.line > 0 ? key.source() : node.source(),
                  "unknown key (known keys here: " + known + ")");
      }
    }
  }

 private:
  Context& ctx_;
  const toml::table* table_;
  std::string prefix_;
  std::set<std::string> seen_;
};

void ReadFriction(Context& ctx, TableReader& root, Scenario& s) {
  const toml::table* ft = root.SubTable("friction");
  if (!ft) {
    throw ScenarioError(ctx.file + ":1:1: missing required table [friction] (keys lower, upper, ...)");
  }
  TableReader f(ctx, ft, "friction");
  gp::FrictionModelOptions& o = s.friction;
  // §IX: damp asphalt 0.6–1.0; §X: snow/ice ±0.1. Bounds are required: they are the scenario.
  o.envelope.lower = f.Number("lower", std::nullopt, Open(0.0, 10.0));
  o.envelope.upper = f.Number("upper", std::nullopt, Open(0.0, 10.0));
  if (o.envelope.lower > o.envelope.upper) {
    ctx.Fail("friction.lower", ft->get("lower")->source(),
             "lower " + FormatValue(o.envelope.lower) + " must be <= upper " +
                 FormatValue(o.envelope.upper) + " (0 < lower <= upper)");
  }
  // (1 + c)/2 must stay inside (0.5, 1) in double precision (z_{(1+c)/2} finite, non-zero).
  o.confidence_level = f.Number("confidence_level", 0.95, Closed(kMinRisk, 1.0 - kMinRisk));
  o.length_scale_m = f.Number("length_scale_m", 15.0, Positive());
  o.spatially_uniform = f.Boolean("spatially_uniform", false);
  int i = 0;
  double prev_at = -kInf;
  for (const toml::table* t : f.TableArray("transitions")) {
    std::string prefix = "friction.transitions[" + std::to_string(i) + "]";
    TableReader r(ctx, t, prefix);
    gp::EnvelopeStep step;
    step.at_m = r.Number("at_m", std::nullopt, Position());
    step.width_m = r.Number("width_m", 0.0, NonNegative());
    step.lower = r.Number("lower", std::nullopt, Open(0.0, 10.0));
    step.upper = r.Number("upper", std::nullopt, Open(0.0, 10.0));
    if (step.lower > step.upper) {
      ctx.Fail(prefix + ".lower", t->get("lower")->source(),
               "lower " + FormatValue(step.lower) + " must be <= upper " + FormatValue(step.upper));
    }
    if (!(step.at_m > prev_at)) {
      ctx.Fail(prefix + ".at_m", t->get("at_m")->source(),
               "transitions must have increasing at_m: " + FormatValue(step.at_m) +
                   " is not greater than the previous " + FormatValue(prev_at));
    }
    prev_at = step.at_m;
    r.Finish();
    o.envelope.steps.push_back(step);
    ++i;
  }
  i = 0;
  for (const toml::table* t : f.TableArray("observations")) {
    TableReader r(ctx, t, "friction.observations[" + std::to_string(i) + "]");
    gp::FrictionObservation ob;
    ob.at_m = r.Number("at_m", std::nullopt, Position());
    ob.mu = r.Number("mu", std::nullopt, Open(0.0, 10.0));
    ob.noise_std = r.Number("noise_std", std::nullopt, Positive());
    r.Finish();
    o.observations.push_back(ob);
    ++i;
  }
  f.Finish();

  TableReader c(ctx, root.SubTable("camera"), "camera");
  o.camera.view_distance_m = c.Number("view_distance_m", 100.0, Positive());
  o.camera.confidence_at_view = c.Number("confidence_at_view", 1.0, {0.0, 1.0, true, false});
  c.Finish();
}

void ReadController(Context& ctx, TableReader& root, Scenario& s) {
  TableReader c(ctx, root.SubTable("controller"), "controller");
  controller::SupervisorOptions& o = s.controller;
  std::string kind = c.String("kind", "mpc", {"mpc", "rss_baseline"});
  s.controller_kind = kind == "mpc" ? ControllerKind::kMpc : ControllerKind::kRssBaseline;
  s.solver = c.String("solver", "fast", {"ipopt", "fast"});
  // Below kMinRisk, 1 − risk rounds (to a multiple of 2^-53) so coarsely that z_{1−risk}
  // is no longer the quantile asked for (1e-320 even rounds to 1: z = inf).
  o.risk = c.Number("risk", 0.10, {kMinRisk, 1.0, false, true});
  o.horizon_m = c.Number("horizon_m", 10.0, Positive());
  o.intervals = c.Integer("intervals", 20, 2, 400);
  o.target_speed_mps = c.Number("target_speed_kph", 5.0, Positive(), kKph);
  o.ref_speed_mps = c.Number("ref_speed_kph", 70.0, Open(0.0, 400.0), kKph);
  o.max_speed_offset_mps = c.Number("max_speed_offset_kph", 10.0, Positive(), kKph);
  o.min_speed_mps = c.Number("min_speed_kph", 1.8, Positive(), kKph);
  if (!(o.min_speed_mps < o.target_speed_mps)) {
    ctx.Fail("controller.min_speed_kph", c.region(),
             "V_min " + FormatValue(o.min_speed_mps * 3.6) + " km/h must be below target_speed_kph " +
                 FormatValue(o.target_speed_mps * 3.6));
  }
  o.comfort_accel_mps2 = c.Number("comfort_accel_mps2", 2.0, Positive());
  o.weights.speed = c.Number("speed_weight", 1.0, NonNegative());
  o.weights.input = c.Number("input_weight", 0.25, NonNegative());
  o.weights.slack = c.Number("slack_weight", 10.0, NonNegative());
  const double ds = o.horizon_m / o.intervals;
  o.weights.jerk = c.Number("jerk_weight", 10.0 * ds * ds, NonNegative());
  o.lag_s = c.Number("lag_s", 0.15, Positive());
  o.drag_per_m = c.Number("drag_per_m", 2.46e-4, NonNegative());
  o.actuator_buffer = c.Boolean("actuator_buffer", false);
  o.full_braking_below_m = c.Number("full_braking_below_m", 10.0, NonNegative());
  {
    const std::string model =
        c.String("braking_model", std::string(controller::ToString(kDefaultBrakingModel)),
                 {"paper", "abs", "pointwise_tail", "pointwise_tail_abs", "whole_stop"});
    controller::ParseBrakingModel(model, &o.braking_model);
  }
  o.abs_demand_mps2 = c.Number("abs_demand_mps2", 12.0, Positive());
  s.sim.control_rate_hz = c.Number("control_rate_hz", 20.0, Closed(0.5, 1000.0));
  c.Finish();
}

void ReadModes(Context& ctx, TableReader& root, Scenario& s) {
  TableReader a(ctx, root.SubTable("aeb"), "aeb");
  s.aeb.braking_start_m = a.Number("braking_start_m", 50.0, Position());
  s.aeb.stop_at_m = a.Number("stop_at_m", 80.0, Position());
  s.aeb.cruise_stopping_distance_m = a.Number("cruise_stopping_distance_m", 30.0, Positive());
  if (!(s.aeb.stop_at_m > s.aeb.braking_start_m)) {
    ctx.Fail("aeb.stop_at_m", a.region(),
             "stop_at_m " + FormatValue(s.aeb.stop_at_m) + " must be greater than braking_start_m " +
                 FormatValue(s.aeb.braking_start_m));
  }
  a.Finish();

  TableReader c(ctx, root.SubTable("acc"), "acc");
  // Assumption (issue 13): a lead within 10 km (far beyond sensing); the tail integrals grow
  // with the gap (1e6 m took > 20 s per run).
  s.acc.initial_gap_m = c.Number("initial_gap_m", 50.0, {0.0, 1e4, true, false});
  s.acc.lead_speed_mps = c.Number("lead_speed_kph", 60.0, Open(0.0, 400.0), kKph);
  s.acc.lead_brake_at_m = c.Number("lead_brake_at_m", 175.0, Position());
  std::string lf = c.String("lead_friction", "upper", {"upper", "mean"});
  s.controller.lead_friction =
      lf == "upper" ? controller::LeadFriction::kUpper : controller::LeadFriction::kMean;
  s.controller.occlusion = c.Boolean("occlusion", false);
  s.controller.standstill_gap_m = c.Number("standstill_gap_m", s.mode == Mode::kAcc ? 2.0 : 0.0,
                                           NonNegative());
  c.Finish();

  TableReader r(ctx, root.SubTable("rss"), "rss");
  s.rss.k1 = r.Number("k1", 15.0, NonNegative());
  s.rss.k2 = r.Number("k2", 0.2, NonNegative());
  const std::string clip = r.String("clip", "lower_bound", {"lower_bound", "ego_lower_bound", "none"});
  s.rss.reading.clip = clip == "lower_bound"       ? controller::RssClip::kMeanLowerBound
                       : clip == "ego_lower_bound" ? controller::RssClip::kLowerBoundAtEgo
                                                   : controller::RssClip::kNone;
  s.rss.reading.window = r.String("window", "to_lead", {"to_lead", "to_stop"}) == "to_lead"
                             ? controller::RssWindow::kToLead
                             : controller::RssWindow::kToStop;
  r.Finish();
}

// controller.lag_s against the RK4 steps that integrate the lag mode of (3) (issue 13):
// the MPC's spatial step over δs at speeds down to V_f (the speed it is asked to reach;
// (6) at V: da/ds = −a/(τ_av V)) and, in ACC, the lead vehicle's step in time over
// plant_step_s. Below controller::MinStableLagS one RK4 step amplifies the lag mode
// instead of damping it, the prediction (or the lead) runs away from its command, and a
// lead integrated that way overflows within milliseconds of braking (a 2.7e256 m
// position, then an unbounded tail integral: the hang of issue 13).
void CheckLagAgainstRk4(Context& ctx, TableReader& root, const Scenario& s) {
  const double lag = s.controller.lag_s;
  const double ds = s.controller.horizon_m / s.controller.intervals;
  const double vf = s.controller.target_speed_mps;
  const bool mpc = s.controller_kind == ControllerKind::kMpc;
  const bool acc = s.mode == Mode::kAcc;
  const double mpc_min = mpc ? controller::MinStableLagS(ds, vf) : 0.0;
  const double lead_min = acc ? controller::MinStableLagS(s.sim.plant_step_s) : 0.0;
  if (lag >= mpc_min && lag >= lead_min) return;
  toml::source_region region = root.region();
  if (const toml::node* ct = root.Get("controller"); ct && ct->as_table()) {
    region = ct->source();
    if (const toml::node* n = ct->as_table()->get("lag_s")) region = n->source();
  }
  auto g3 = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", x);
    return std::string(b);
  };
  std::string why;
  if (lag < mpc_min) {
    why = "one RK4 step over δs = " + g3(ds) + " m of the lag mode of (3)/(6) amplifies at speeds below δs/(2.785 τ_av) = " +
          g3(ds / (controller::kRk4StabilityLimit * lag)) + " m/s, above V_f = " + g3(vf) +
          " m/s, so the MPC's predictions run away from their command; the model needs lag_s >= δs/(2.785 V_f) = " +
          g3(mpc_min) + " s (or more intervals, or a higher target_speed_kph)";
  } else {
    why = "the lead vehicle integrates (3) with RK4 over plant_step_s = " + g3(s.sim.plant_step_s) +
          " s, which amplifies its lag mode below plant_step_s/2.785 = " + g3(lead_min) +
          " s (its state overflows once it brakes); decrease sim.plant_step_s or increase lag_s";
  }
  ctx.Fail("controller.lag_s", region, "τ_av = " + FormatValue(lag) + " s is too small: " + why);
}

void ReadSimAndMc(Context& ctx, TableReader& root, Scenario& s) {
  TableReader m(ctx, root.SubTable("sim"), "sim");
  s.sim.plant_step_s = m.Number("plant_step_s", 0.001, {0.0, 0.001, true, false});
  s.sim.log_step_s = m.Number("log_step_s", 0.01, Closed(s.sim.plant_step_s, 10.0));
  s.sim.max_time_s = m.Number("max_time_s", 60.0, {0.0, 3600.0, true, false});
  s.sim.friction_grid_step_m = m.Number("friction_grid_step_m", 0.25, Closed(1e-3, 100.0));
  s.sim.road_length_m = m.Number("road_length_m", 400.0, {0.0, 1e6, true, false});
  // Budgets (assumptions, issue 13): a run is at most 1e7 plant steps (~10 s of CPU) and
  // the true friction at most 1e7 grid points (80 MB); beyond, exit 2 instead of a hang
  // or an allocation failure.
  if (const double steps = s.sim.max_time_s / s.sim.plant_step_s; !(steps <= 1e7)) {
    ctx.Fail("sim.max_time_s", m.region(),
             "max_time_s / plant_step_s = " + FormatValue(steps) + " plant steps exceeds the budget of 1e7");
  }
  if (const double points = (s.sim.road_length_m + 10.0) / s.sim.friction_grid_step_m; !(points <= 1e7)) {
    ctx.Fail("sim.road_length_m", m.region(),
             "(road_length_m + 10) / friction_grid_step_m = " + FormatValue(points) +
                 " friction grid points exceeds the budget of 1e7");
  }
  m.Finish();

  TableReader mc(ctx, root.SubTable("monte_carlo"), "monte_carlo");
  s.monte_carlo.runs = mc.Integer("runs", 1000, 1, 100000000);
  s.monte_carlo.seed =
      static_cast<std::uint64_t>(mc.Integer("seed", 1, 0, std::numeric_limits<int>::max()));
  mc.Finish();
}

Scenario ReadScenario(Context& ctx, const toml::table& root_table) {
  Scenario s;
  TableReader root(ctx, &root_table, "");
  TableReader sc(ctx, root.SubTable("scenario"), "scenario");
  if (!sc.present()) {
    throw ScenarioError(ctx.file + ":1:1: missing required table [scenario] (keys name, mode, initial_speed_kph)");
  }
  s.name = sc.String("name", std::nullopt);
  s.description = sc.String("description", "");
  std::string mode = sc.String("mode", std::nullopt, {"aeb", "acc"});
  s.mode = mode == "aeb" ? Mode::kAeb : Mode::kAcc;
  s.initial_speed_mps = sc.Number("initial_speed_kph", std::nullopt, Open(0.0, 400.0), kKph);
  s.initial_position_m = sc.Number("initial_position_m", 0.0, Position());
  sc.Finish();
  ReadFriction(ctx, root, s);
  ReadController(ctx, root, s);
  ReadModes(ctx, root, s);
  ReadSimAndMc(ctx, root, s);
  CheckLagAgainstRk4(ctx, root, s);
  root.Get("sweep");  // handled by the caller
  root.Finish();
  s.controller.Validate();
  return s;
}

std::vector<std::string> SplitDots(const std::string& key) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : key) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

std::string DefaultLabel(const std::string& key, const toml::node& v) {
  std::string last = SplitDots(key).back();
  std::string value;
  if (auto s = v.as_string()) {
    value = s->get();
  } else if (auto b = v.as_boolean()) {
    value = b->get() ? "yes" : "no";
  } else {
    value = Repr(v);
  }
  return last + " " + value;
}

std::string ValueText(const toml::node& v) {
  if (auto s = v.as_string()) return "\"" + s->get() + "\"";
  if (auto f = v.as_floating_point()) return FormatValue(f->get());
  return Repr(v);
}

}  // namespace

std::string ContentHash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string Slug(const std::string& label) {
  std::string out;
  bool dash = false;
  for (unsigned char c : label) {
    if (std::isalnum(c) || c == '.') {
      if (dash && !out.empty()) out += '-';
      out += static_cast<char>(std::tolower(c));
      dash = false;
    } else {
      dash = true;
    }
  }
  return out.empty() ? "default" : out;
}

ScenarioSet ParseScenario(const std::string& text, const std::string& source_name) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw ScenarioError(source_name + ": the file is empty (expected a TOML scenario with [scenario] and [friction])");
  }
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    std::ostringstream o;
    o << source_name << ':' << e.source().begin.line << ':' << e.source().begin.column
      << ": not a valid TOML file: " << e.description();
    throw ScenarioError(o.str());
  }

  ScenarioSet set;
  Context base_ctx{source_name, {}, {}};
  set.base = ReadScenario(base_ctx, root);
  set.base.source_path = source_name;
  set.base.source_text = text;

  // [[sweep]]: key, values, optional labels.
  struct Axis {
    std::string key;
    std::vector<const toml::node*> values;
    std::vector<std::string> labels;
  };
  std::vector<Axis> axes;
  if (const toml::node* sw = root.get("sweep")) {
    auto arr = sw->as_array();
    if (!arr) base_ctx.Fail("sweep", sw->source(), "expected an array of tables ([[sweep]]), got " + TypeName(*sw));
    int i = 0;
    for (const toml::node& e : *arr) {
      std::string prefix = "sweep[" + std::to_string(i++) + "]";
      auto t = e.as_table();
      if (!t) base_ctx.Fail(prefix, e.source(), "expected a table, got " + TypeName(e));
      Axis axis;
      for (auto&& [k, v] : *t) {
        std::string ks(k.str());
        if (ks != "key" && ks != "values" && ks != "labels") {
          base_ctx.Fail(prefix + "." + ks, k.source(), "unknown key (known keys here: key, values, labels)");
        }
      }
      const toml::node* key = t->get("key");
      if (!key || !key->as_string()) {
        base_ctx.Fail(prefix + ".key", key ? key->source() : t->source(),
                      "expected a string naming a scenario key, e.g. \"controller.risk\"");
      }
      axis.key = key->as_string()->get();
      const toml::node* values = t->get("values");
      if (!values || !values->as_array()) {
        base_ctx.Fail(prefix + ".values", values ? values->source() : t->source(),
                      "expected a non-empty array of values for '" + axis.key + "'");
      }
      for (const toml::node& v : *values->as_array()) {
        if (v.is_table() || v.is_array()) {
          base_ctx.Fail(prefix + ".values", v.source(), "sweep values must be scalars, got " + TypeName(v));
        }
        axis.values.push_back(&v);
      }
      if (axis.values.empty()) {
        base_ctx.Fail(prefix + ".values", values->source(), "empty list: a sweep needs at least one value");
      }
      if (const toml::node* labels = t->get("labels")) {
        auto la = labels->as_array();
        if (!la || la->size() != axis.values.size()) {
          base_ctx.Fail(prefix + ".labels", labels->source(),
                        "expected an array of " + std::to_string(axis.values.size()) +
                            " strings, one per value");
        }
        for (const toml::node& l : *la) {
          if (!l.as_string()) base_ctx.Fail(prefix + ".labels", l.source(), "expected a string, got " + TypeName(l));
          axis.labels.push_back(l.as_string()->get());
        }
      } else {
        for (const toml::node* v : axis.values) axis.labels.push_back(DefaultLabel(axis.key, *v));
      }
      auto parts = SplitDots(axis.key);
      if (parts.size() != 2 || parts[0] == "sweep") {
        base_ctx.Fail(prefix + ".key", key->source(),
                      "'" + axis.key + "' is not a sweepable key; use <table>.<key>, e.g. \"controller.risk\"");
      }
      for (const Axis& other : axes) {
        if (other.key == axis.key) base_ctx.Fail(prefix + ".key", key->source(), "'" + axis.key + "' is swept twice");
      }
      axes.push_back(std::move(axis));
    }
  }

  for (const Axis& a : axes) set.axes.push_back({a.key, a.labels});
  if (axes.empty()) {
    set.combinations.push_back(set.base);
    return set;
  }

  // Full factorial, first axis slowest.
  std::vector<size_t> idx(axes.size(), 0);
  while (true) {
    toml::table copy = root;
    copy.erase("sweep");
    Context ctx{source_name, {}, {}};
    std::string label;
    std::vector<std::pair<std::string, std::string>> overrides;
    for (size_t a = 0; a < axes.size(); ++a) {
      const Axis& axis = axes[a];
      auto parts = SplitDots(axis.key);
      toml::table* tbl = &copy;
      if (toml::node* sub = tbl->get(parts[0])) {
        if (!sub->is_table()) {
          ctx.Fail(axis.key, axis.values[idx[a]]->source(), "'" + parts[0] + "' is not a table");
        }
        tbl = sub->as_table();
      } else {
        tbl = tbl->insert_or_assign(parts[0], toml::table{}).first->second.as_table();
      }
      const toml::node& v = *axis.values[idx[a]];
      v.visit([&](auto&& val) { tbl->insert_or_assign(parts[1], val); });
      ctx.overridden[axis.key] = v.source();
      label += (a ? " · " : "") + axis.labels[idx[a]];
      overrides.emplace_back(axis.key, ValueText(v));
    }
    Scenario s = ReadScenario(ctx, copy);
    // A swept key that the reader never consumed is unknown: Finish() caught it above.
    s.source_path = source_name;
    s.source_text = text;
    s.label = label;
    s.overrides = overrides;
    set.combinations.push_back(std::move(s));
    for (size_t j = 0; j + 1 < set.combinations.size(); ++j) {
      if (Slug(set.combinations[j].label) == Slug(set.combinations.back().label)) {
        throw ScenarioError(source_name + ": sweep labels \"" + set.combinations[j].label + "\" and \"" +
                            set.combinations.back().label + "\" map to the same output folder \"" +
                            Slug(set.combinations.back().label) + "\"; give the values distinct labels");
      }
    }
    size_t a = axes.size();
    while (a > 0) {
      --a;
      if (++idx[a] < axes[a].values.size()) break;
      idx[a] = 0;
      if (a == 0) return set;
    }
  }
}

ScenarioSet LoadScenarioFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw ScenarioError(path.string() + ": no such file (expected a TOML scenario file)");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw ScenarioError(path.string() + ": is a directory, not a scenario file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path.string() + ": cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseScenario(ss.str(), path.string());
}

std::vector<std::pair<std::string, std::string>> EffectiveParameters(const Scenario& s) {
  // Re-read the scenario's own text with its overrides to collect every effective key.
  toml::table root = toml::parse(s.source_text, s.source_path);
  root.erase("sweep");
  for (const auto& [key, value] : s.overrides) {
    auto parts = SplitDots(key);
    toml::table* tbl = root.get(parts[0]) ? root.get(parts[0])->as_table()
                                          : root.insert_or_assign(parts[0], toml::table{}).first->second.as_table();
    toml::table parsed = toml::parse("v = " + value);
    parsed.get("v")->visit([&](auto&& val) { tbl->insert_or_assign(parts[1], val); });
  }
  Context ctx{s.source_path, {}, {}};
  ReadScenario(ctx, root);
  return ctx.effective;
}

}  // namespace fasp::sim
