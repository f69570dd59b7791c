#include "sim/scenario/opendrive.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

#include <pugixml.hpp>

#include "sim/scenario/options_schema.h"
#include "sim/scenario/scenario.h"

namespace fasp::sim {
namespace {

using schema::FormatNumber;

/// file:line of elements, from pugixml's offsets into the text it parsed.
class Lines {
 public:
  explicit Lines(const std::string& text) {
    for (size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '\n') starts_.push_back(i + 1);
    }
  }
  /// The 1-based line of a character offset.
  int Of(std::ptrdiff_t offset) const {
    if (offset < 0) return 0;
    const auto it = std::upper_bound(starts_.begin(), starts_.end(), static_cast<size_t>(offset));
    return static_cast<int>(it - starts_.begin()) + 1;
  }

 private:
  std::vector<size_t> starts_;
};

struct Reader {
  const std::string& file;
  Lines lines;

  int LineOf(const pugi::xml_node& n) const { return lines.Of(n.offset_debug()); }

  [[noreturn]] void Fail(const pugi::xml_node& n, const std::string& what) const {
    throw ScenarioError(file + ":" + std::to_string(LineOf(n)) + ": <" + n.name() + ">: " + what);
  }

  /// A number attribute (required, or `fallback` when absent and `required` is false).
  double Number(const pugi::xml_node& n, const char* name, bool required, double fallback = 0.0) const {
    const pugi::xml_attribute a = n.attribute(name);
    if (!a) {
      if (required) Fail(n, std::string("missing attribute ") + name);
      return fallback;
    }
    const char* v = a.value();
    const char* end = v + std::strlen(v);
    while (v < end && (*v == ' ' || *v == '\t')) ++v;
    while (end > v && (end[-1] == ' ' || end[-1] == '\t')) --end;
    if (v < end && *v == '+') ++v;
    double d = 0.0;
    const auto [ptr, ec] = std::from_chars(v, end, d);
    if (v == end || ec != std::errc() || ptr != end || !std::isfinite(d)) {
      Fail(n, std::string("attribute ") + name + " = \"" + a.value() + "\" is not a finite number");
    }
    return d;
  }

  int Integer(const pugi::xml_node& n, const char* name) const {
    const double d = Number(n, name, true);
    if (d != std::floor(d) || std::abs(d) > 1e9) {
      Fail(n,
           std::string("attribute ") + name + " = \"" + n.attribute(name).value() + "\" is not an integer");
    }
    return static_cast<int>(d);
  }
};

std::string IdsOf(const pugi::xml_node& parent, const char* child) {
  std::string ids;
  int shown = 0;
  for (const pugi::xml_node& r : parent.children(child)) {
    if (++shown > 20) {
      ids += ", ...";
      break;
    }
    ids += (ids.empty() ? "" : ", ") + std::string("\"") + r.attribute("id").value() + "\"";
  }
  return ids.empty() ? "none" : ids;
}

/// The <lane id=...> of a laneSection (any side), or an empty node.
pugi::xml_node LaneOf(const pugi::xml_node& section, int id) {
  for (const char* side : {"left", "center", "right"}) {
    for (const pugi::xml_node& lane : section.child(side).children("lane")) {
      const pugi::xml_attribute a = lane.attribute("id");
      if (a && std::strcmp(a.value(), std::to_string(id).c_str()) == 0) return lane;
    }
  }
  return {};
}

std::string LaneIdsOf(const pugi::xml_node& section) {
  std::vector<int> ids;
  for (const char* side : {"left", "center", "right"}) {
    for (const pugi::xml_node& lane : section.child(side).children("lane"))
      ids.push_back(lane.attribute("id").as_int());
  }
  std::sort(ids.begin(), ids.end());
  std::string t;
  for (int i : ids) t += (t.empty() ? "" : ", ") + std::to_string(i);
  return t.empty() ? "none" : t;
}

// A computed value in a message (0.08 − 0.1 is −0.020000000000000004 in full).
std::string G6(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

bool OpenDriveLane::HasMaterials() const {
  for (const LaneSectionSpan& s : sections) {
    if (!s.materials.empty()) return true;
  }
  return false;
}

OpenDriveLane ReadOpenDriveLane(const std::string& text, const std::string& file, const std::string& road_id,
                                int lane_id, int follow_successors) {
  const Reader rd{file, Lines(text)};
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed =
      doc.load_buffer(text.data(), text.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!parsed) {
    throw ScenarioError(file + ":" + std::to_string(rd.lines.Of(parsed.offset)) +
                        ": not a valid XML file: " + parsed.description());
  }
  const pugi::xml_node root = doc.child("OpenDRIVE");
  if (!root) {
    const pugi::xml_node first = doc.first_child();
    throw ScenarioError(file + ":" + std::to_string(first ? rd.LineOf(first) : 1) +
                        ": not an OpenDRIVE file (its root element is <" + (first ? first.name() : "") +
                        ">, expected <OpenDRIVE>)");
  }
  OpenDriveLane out;
  std::string id = road_id;
  int lane = lane_id;
  std::set<std::string> driven;
  pugi::xml_node link_from;  // the <successor> that led to the current road (for messages)
  for (int k = 0; k <= follow_successors; ++k) {
    pugi::xml_node road;
    for (const pugi::xml_node& r : root.children("road")) {
      if (id == r.attribute("id").value()) {
        road = r;
        break;
      }
    }
    if (!road) {
      const std::string roads = IdsOf(root, "road");
      if (link_from)
        rd.Fail(link_from, "the successor road \"" + id + "\" does not exist (roads: " + roads + ")");
      throw ScenarioError(file + ":" + std::to_string(rd.LineOf(root)) + ": <OpenDRIVE>: no <road id=\"" +
                          id + "\"> (roads: " + roads + ")");
    }
    if (!driven.insert(id).second)
      rd.Fail(link_from, "the successor road \"" + id + "\" was driven already (a loop)");
    const double length = rd.Number(road, "length", true);
    if (!(length > 0.0)) rd.Fail(road, "attribute length = " + FormatNumber(length) + " must be positive");
    const double offset = out.length_m;
    const pugi::xml_node lanes = road.child("lanes");
    if (!lanes || !lanes.child("laneSection")) rd.Fail(road, "has no <lanes><laneSection>");
    std::vector<pugi::xml_node> sections;
    for (const pugi::xml_node& sec : lanes.children("laneSection")) sections.push_back(sec);
    pugi::xml_node last_lane;
    for (size_t i = 0; i < sections.size(); ++i) {
      const pugi::xml_node& sec = sections[i];
      const double s = rd.Number(sec, "s", true);
      const double next = i + 1 < sections.size() ? rd.Number(sections[i + 1], "s", true) : length;
      if (i == 0 && s != 0.0)
        rd.Fail(sec, "the first laneSection must start at s = 0, not " + FormatNumber(s));
      if (!(next > s)) {
        rd.Fail(i + 1 < sections.size() ? sections[i + 1] : road,
                i + 1 < sections.size() ? "laneSection s = " + FormatNumber(next) +
                                              " is not greater than the previous one's " + FormatNumber(s)
                                        : "the road's length " + FormatNumber(length) +
                                              " is not beyond its last laneSection's s = " + FormatNumber(s));
      }
      const pugi::xml_node ln = LaneOf(sec, lane);
      if (!ln) {
        rd.Fail(sec, "road \"" + id + "\" has no lane " + std::to_string(lane) +
                         " in its laneSection at s = " + FormatNumber(s) + " (lanes: " + LaneIdsOf(sec) +
                         ")");
      }
      LaneSectionSpan span;
      span.start_m = offset + s;
      span.end_m = offset + next;
      span.line = rd.LineOf(sec);
      double prev = -1.0;
      for (const pugi::xml_node& m : ln.children("material")) {
        const double so = rd.Number(m, "sOffset", true);
        if (!(so >= 0.0) || !(s + so < next)) {
          rd.Fail(m, "sOffset = " + FormatNumber(so) + " is outside its laneSection [0, " +
                         FormatNumber(next - s) + ")");
        }
        if (!(so > prev)) {
          rd.Fail(m, "sOffset = " + FormatNumber(so) + " is not greater than the previous material's " +
                         FormatNumber(prev));
        }
        prev = so;
        LaneMaterial mat;
        mat.s_m = offset + s + so;
        mat.line = rd.LineOf(m);
        if (m.attribute("friction")) {
          mat.friction = rd.Number(m, "friction", true);
          mat.has_friction = true;
          if (mat.friction < 0.0)
            rd.Fail(m, "attribute friction = " + FormatNumber(mat.friction) + " is negative");
        }
        mat.surface = m.attribute("surface").value();
        span.materials.push_back(mat);
      }
      out.sections.push_back(std::move(span));
      last_lane = ln;
    }
    out.road_ids.push_back(id);
    out.lane_ids.push_back(lane);
    out.length_m = offset + length;
    if (k == follow_successors) break;
    // On to the successor road, entered at its start.
    const pugi::xml_node succ = road.child("link").child("successor");
    if (!succ) {
      rd.Fail(road, "road \"" + id + "\" has no <link><successor>, but road.follow_successors asks for " +
                        std::to_string(follow_successors - k) + " more road(s)");
    }
    const std::string type = succ.attribute("elementType").value();
    if (type != "road") {
      rd.Fail(succ, "the successor is a " +
                        (type.empty() ? std::string("element without elementType") : type) +
                        ", not a road (junctions are not followed; lower road.follow_successors to " +
                        std::to_string(k) + ")");
    }
    const std::string contact = succ.attribute("contactPoint").value();
    if (contact != "start") {
      rd.Fail(succ, "contactPoint = \"" + contact +
                        "\": only a successor entered at its start is followed (its s would run backwards)");
    }
    if (const pugi::xml_node ls = last_lane.child("link").child("successor")) lane = rd.Integer(ls, "id");
    id = succ.attribute("elementId").value();
    link_from = succ;
  }
  return out;
}

gp::FrictionEnvelope LaneEnvelope(const OpenDriveLane& lane, const MaterialMapping& mapping,
                                  const gp::FrictionEnvelope& outside, const std::string& file) {
  struct Level {
    double at_m, lower, upper;
  };
  std::vector<Level> levels;
  auto fail = [&](const LaneMaterial& m, const std::string& what) {
    throw ScenarioError(file + ":" + std::to_string(m.line) + ": <material>: " + what);
  };
  for (const LaneSectionSpan& sec : lane.sections) {
    if (sec.materials.empty() || sec.materials.front().s_m > sec.start_m) {
      levels.push_back({sec.start_m, outside.lower, outside.upper});  // no record (yet): [friction]'s level
    }
    for (const LaneMaterial& m : sec.materials) {
      Level l{m.s_m, 0.0, 0.0};
      if (mapping.by_surface) {
        if (m.surface.empty()) fail(m, "no attribute surface (road.mapping = \"surface\")");
        const auto c = std::find_if(mapping.classes.begin(), mapping.classes.end(),
                                    [&](const SurfaceClass& sc) { return sc.code == m.surface; });
        if (c == mapping.classes.end()) {
          std::string known;
          for (const SurfaceClass& sc : mapping.classes)
            known += (known.empty() ? "\"" : ", \"") + sc.code + "\"";
          fail(m, "surface = \"" + m.surface + "\" is not in the class table (codes: " + known + ")");
        }
        l.lower = c->lower;
        l.upper = c->upper;
      } else {
        if (!m.has_friction) fail(m, "no attribute friction (road.mapping = \"friction\")");
        l.lower = m.friction - mapping.half_width;
        l.upper = m.friction + mapping.half_width;
        if (!(l.lower > 0.0) || !(l.upper < 10.0)) {
          fail(m, "friction = " + FormatNumber(m.friction) + " ± road.friction_half_width " +
                      FormatNumber(mapping.half_width) + " gives the envelope [" + G6(l.lower) + ", " +
                      G6(l.upper) + "], outside (0, 10)");
        }
      }
      levels.push_back(l);
    }
  }
  gp::FrictionEnvelope env;
  env.lower = levels.front().lower;
  env.upper = levels.front().upper;
  double lower = env.lower, upper = env.upper;
  for (size_t i = 1; i < levels.size(); ++i) {
    const Level& l = levels[i];
    if (l.lower == lower && l.upper == upper) continue;  // the same envelope goes on
    env.steps.push_back({l.at_m, mapping.transition_width_m, l.lower, l.upper});
    lower = l.lower;
    upper = l.upper;
  }
  return env;
}

}  // namespace fasp::sim
