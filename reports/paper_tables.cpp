// The paper's published tables and row matching (see paper_tables_internal.h).
#include <cmath>

#include "reports/json_file_internal.h"
#include "reports/paper_tables_internal.h"

namespace fasp::reports::internal {

using nlohmann::json;

PaperTables ParsePaperTables(const std::string& text, const std::string& source_name) {
  const json j = ParseJson(text, source_name);
  const Fields top(j, source_name);
  PaperTables out;
  out.about = top.StringOr("about", "");
  const Fields tables = top.Nested("tables");
  for (const auto& [name, unused] : tables.value().items()) {
    (void)unused;
    const Fields t = tables.Nested(name.c_str());
    PaperTable pt;
    pt.name = name;
    pt.ref = t.String("ref");
    pt.caption = t.StringOr("caption", "");
    pt.runs = t.Has("runs") ? t.Integer("runs") : 0;
    for (std::size_t i = 0; i < t.Array("columns").size(); ++i) {
      const Fields c = t.Element("columns", i);
      PaperColumn col;
      col.field = c.String("field");
      col.label = c.String("label");
      col.unit = c.StringOr("unit", "");
      col.scale = c.Has("scale") ? c.Number("scale") : 1.0;
      col.decimals = c.Has("decimals") ? static_cast<int>(c.Integer("decimals")) : 1;
      if (col.decimals < 0 || col.decimals > 6) c.Fail("decimals", "not in [0, 6]");
      col.diff_unit = c.StringOr("diff_unit", col.unit);
      pt.columns.push_back(std::move(col));
    }
    for (std::size_t i = 0; i < t.Array("rows").size(); ++i) {
      const Fields r = t.Element("rows", i);
      PaperRow row;
      row.label = r.String("label");
      row.match = r.Object("match");
      row.values = r.Object("values");
      for (const auto& [field, value] : row.values.items()) {
        if (!value.is_number() && !value.is_null()) r.Fail("values." + field, "expected a number or null");
      }
      pt.rows.push_back(std::move(row));
    }
    if (t.Has("notes")) {
      for (const json& n : t.Array("notes")) {
        if (!n.is_string()) t.Fail("notes", "expected strings");
        pt.notes.push_back(n.get<std::string>());
      }
    }
    out.tables.emplace(name, std::move(pt));
  }
  return out;
}

namespace {

json DecodeParameter(const json& v) {
  if (!v.is_string()) return v;
  const std::string& s = v.get_ref<const std::string&>();
  json parsed = json::parse(s, nullptr, /*allow_exceptions=*/false);
  if (parsed.is_discarded() || parsed.is_object() || parsed.is_array()) return v;
  return parsed;
}

std::string LastComponent(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

bool MatchScalar(const json& paper, const json& ours) {
  if (paper.is_number() && ours.is_number()) {
    const double a = paper.get<double>(), b = ours.get<double>();
    return std::abs(a - b) <= 1e-9 * std::max(1.0, std::max(std::abs(a), std::abs(b)));
  }
  if (paper.is_boolean()) {
    if (ours.is_boolean()) return paper == ours;
    if (ours.is_string()) {
      const std::string& s = ours.get_ref<const std::string&>();
      return paper.get<bool>() ? (s == "true" || s == "yes") : (s == "false" || s == "no");
    }
    return false;
  }
  if (paper.is_string() && ours.is_string()) return paper == ours;
  return false;
}

}  // namespace

std::optional<json> LookupRowValue(const TableRow& row, const std::string& key) {
  if (row.values.contains(key)) return DecodeParameter(row.values.at(key));
  const json parameters(row.summary.parameters);
  if (parameters.contains(key)) return DecodeParameter(parameters.at(key));
  if (key.find('.') == std::string::npos && key != "parameters") {
    const json fields = SummaryFields(row.summary);
    if (fields.contains(key)) return fields.at(key);
  }
  const std::string last = LastComponent(key);
  std::optional<json> found;
  std::string found_key;
  for (const json* source : {&row.values, &parameters}) {
    for (const auto& [k, v] : source->items()) {
      if (LastComponent(k) != last || k == found_key) continue;
      if (found) return std::nullopt;  // ambiguous
      found = DecodeParameter(v);
      found_key = k;
    }
  }
  return found;
}

bool MatchValue(const json& paper, const json& ours) {
  if (paper.is_array()) {
    for (const json& alt : paper) {
      if (MatchScalar(alt, ours)) return true;
    }
    return false;
  }
  return MatchScalar(paper, ours);
}

std::vector<std::size_t> MatchingPaperRows(const PaperTable& table, const TableRow& row) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    bool all = !table.rows[i].match.empty();
    for (const auto& [key, value] : table.rows[i].match.items()) {
      const auto ours = LookupRowValue(row, key);
      if (!ours || !MatchValue(value, *ours)) {
        all = false;
        break;
      }
    }
    if (all) out.push_back(i);
  }
  return out;
}

}  // namespace fasp::reports::internal
