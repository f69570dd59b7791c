// Reading the on-disk outputs of `fasp paper` / `fasp mc` into ReportInputs, with a
// ReportError naming the file for anything missing or corrupt, and consistency checks
// (hit rate vs hits/runs, the engine's interval vs our Wilson interval, table.json's copy
// of each summary vs summary.json) collected as warnings for the report.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "reports/json_file_internal.h"
#include "reports/report.h"
#include "reports/wilson.h"
#include "results/json_file.h"
#include "results/mc_summary.h"
#include "results/mc_timing.h"
#include "results/sweep_table.h"

namespace fasp::reports {
namespace {

namespace fs = std::filesystem;
using internal::Fields;
using internal::ReadJsonFile;
using nlohmann::json;

std::string Rel(const fs::path& p) {
  return p.generic_string();
}

using results::CheckedRelativePath;

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// A summary as the report needs it: the results module's, with at least one run and a risk
// in (0, 1).
RowSummary ReadSummary(const fs::path& file) {
  RowSummary t = results::ReadMcSummary(file);
  auto fail = [&](const char* key, const std::string& what) {
    throw ReportError(file.string() + ": key '" + key + "': " + what);
  };
  if (t.runs < 1) fail("runs", std::to_string(t.runs) + " is not >= 1");
  if (!(t.risk > 0.0 && t.risk < 1.0)) fail("risk", Format("%g is not in (0, 1)", t.risk));
  return t;
}

void RequireFile(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw ReportError(file.string() + ": missing");
}

void CheckSummary(const RowSummary& s, const std::string& where, std::vector<std::string>& warnings) {
  const double rate = static_cast<double>(s.hits) / static_cast<double>(s.runs);
  if (std::abs(rate - s.hit_rate) > 1e-9) {
    warnings.push_back(where + ": hit_rate " + Format("%.9g", s.hit_rate) +
                       " differs from hits/runs = " + Format("%.9g", rate));
  }
  const Interval w = WilsonInterval(s.hits, s.runs);
  if (std::abs(w.lo - s.hit_rate_ci95.lo) > 1e-6 || std::abs(w.hi - s.hit_rate_ci95.hi) > 1e-6) {
    warnings.push_back(where + ": hit_rate_ci95 [" + Format("%.6f", s.hit_rate_ci95.lo) + ", " +
                       Format("%.6f", s.hit_rate_ci95.hi) + "] differs from the Wilson interval [" +
                       Format("%.6f", w.lo) + ", " + Format("%.6f", w.hi) +
                       "] recomputed from hits/runs (the report uses the recomputed one)");
  }
}

TableInput ReadTable(const fs::path& in_dir, const std::string& folder, std::vector<std::string>& warnings) {
  const fs::path dir = folder.empty() ? in_dir : in_dir / folder;
  const fs::path file = dir / "table.json";
  const nlohmann::ordered_json j = results::ReadOrderedJsonFile(file);
  const results::SweepTable table = results::SweepTableFromJson(j, file);
  auto fail = [&](const std::string& key, const std::string& what) {
    throw ReportError(file.string() + ": key '" + key + "': " + what);
  };
  TableInput t;
  t.folder = folder;
  t.name = table.name;
  t.title = table.title;
  if (!table.scenario_file.empty()) {
    t.scenario_file = table.scenario_file;
    t.scenario_text = internal::ReadTextFile(dir / t.scenario_file);
  } else {
    warnings.push_back(Rel(file) + ": no scenario_file recorded; the scenario text cannot be shown");
  }
  t.sweep_keys = table.sweep_keys;
  RequireFile(dir / "table.csv");
  t.has_csv = true;
  if (table.rows.empty()) fail("rows", "empty: a table needs at least one row");
  std::set<std::string> dirs;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const results::SweepRow& tr = table.rows[i];
    TableRow row;
    row.label = tr.label;
    row.dir = tr.dir;
    if (!dirs.insert(row.dir).second) {
      fail("rows[" + std::to_string(i) + "].dir", "'" + row.dir + "' is used by two rows");
    }
    row.values = nlohmann::json(tr.values);
    const fs::path row_dir = dir / row.dir;
    row.summary = ReadSummary(row_dir / "summary.json");
    row.timing = results::ReadMcTiming(row_dir / "timing.json");
    RequireFile(row_dir / "runs.csv");
    const std::string where = Rel(row_dir / "summary.json");
    CheckSummary(row.summary, where, warnings);
    if (j.at("rows")[i].contains("summary") && tr.summary != row.summary) {
      warnings.push_back(Rel(file) + ": rows[" + std::to_string(i) + "].summary differs from " + where +
                         " (the report shows summary.json)");
    }
    for (const std::string& key : t.sweep_keys) {
      if (!row.values.contains(key)) {
        warnings.push_back(Rel(file) + ": rows[" + std::to_string(i) + "] has no value for sweep key '" +
                           key + "'");
      }
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

Provenance ReadProvenance(const fs::path& file) {
  const json j = ReadJsonFile(file);
  const Fields f(j, file);
  Provenance p;
  p.fasp_version = f.String("fasp_version");
  p.git_commit = f.String("git_commit");
  p.date_utc = f.String("date_utc");
  const Fields m = f.Nested("machine");
  p.cores = m.Integer("cores");
  p.hostname = m.StringOr("hostname", "");
  p.seed = f.Unsigned("seed");
  p.runs_per_row = f.Integer("runs_per_row");
  p.solver = f.StringOr("solver", "");
  p.command = f.StringOr("command", "");
  const json& stages = f.Array("stages");
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const Fields s = f.Element("stages", i);
    p.stages.push_back(
        {s.String("name"), s.Number("wall_time_s"), s.Has("runs_per_row") ? s.Integer("runs_per_row") : 0});
  }
  p.wall_time_s = f.Number("wall_time_s");
  return p;
}

std::vector<FigureInput> ReadFigures(const fs::path& in_dir, std::vector<std::string>& warnings) {
  std::vector<FigureInput> figures;
  const fs::path dir = in_dir / "figures";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return figures;
  const fs::path file = dir / "figures.json";
  const json j = ReadJsonFile(file, json::value_t::array);
  std::set<std::string> listed;
  for (std::size_t i = 0; i < j.size(); ++i) {
    std::string where = "[";
    where += std::to_string(i);
    where += "].";
    const Fields g(j[i], file, where);
    FigureInput fig;
    fig.file = CheckedRelativePath(g, "file");
    fig.title = g.String("title");
    fig.caption = g.StringOr("caption", "");
    if (g.Has("source")) fig.source = g.Object("source");
    RequireFile(dir / fig.file);
    listed.insert(fig.file);
    figures.push_back(std::move(fig));
  }
  std::vector<std::string> unlisted;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && e.path().extension() == ".png" && !listed.count(name))
      unlisted.push_back(name);
  }
  std::sort(unlisted.begin(), unlisted.end());
  for (const auto& name : unlisted) {
    warnings.push_back(Rel(dir / name) + ": not listed in figures.json, not shown");
  }
  return figures;
}

std::vector<FrameSequence> ReadFrames(const fs::path& in_dir) {
  std::vector<FrameSequence> seqs;
  const fs::path dir = in_dir / "frames";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return seqs;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory()) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  for (const std::string& name : names) {
    const fs::path file = dir / name / "frames.json";
    const json j = ReadJsonFile(file);
    const Fields f(j, file);
    FrameSequence s;
    s.dir = name;
    s.title = f.String("title");
    s.caption = f.StringOr("caption", "");
    s.fps = f.Number("fps");
    if (!(s.fps > 0.0 && s.fps <= 240.0)) f.Fail("fps", Format("%g is not in (0, 240]", s.fps));
    s.count = f.Integer("count");
    if (s.count < 1 || s.count > 99999) f.Fail("count", std::to_string(s.count) + " is not in [1, 99999]");
    s.width = f.Integer("width");
    s.height = f.Integer("height");
    if (s.width < 1 || s.height < 1) f.Fail("width", "width and height must be >= 1");
    if (f.Has("source")) s.source = f.Object("source");
    if (f.Has("video")) {
      s.video = CheckedRelativePath(f, "video");
      RequireFile(dir / name / s.video);
    }
    for (std::int64_t k = 0; k < s.count; ++k) {
      char frame[32];
      std::snprintf(frame, sizeof frame, "frame_%05lld.png", static_cast<long long>(k));
      RequireFile(dir / name / frame);
    }
    seqs.push_back(std::move(s));
  }
  return seqs;
}

/// "table1", "table4": the folders `fasp paper` writes its sweeps into.
bool IsTableFolderName(const std::string& name) {
  if (name.size() <= 5 || name.rfind("table", 0) != 0) return false;
  return std::all_of(name.begin() + 5, name.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

nlohmann::json SummaryFields(const RowSummary& summary) {
  return nlohmann::json(results::ToJson(summary));
}

ReportInputs ReadReportInputs(const fs::path& in_dir) {
  std::error_code ec;
  if (!fs::is_directory(in_dir, ec)) throw ReportError(in_dir.string() + ": not a folder");
  ReportInputs in;
  in.source_dir = in_dir;
  const fs::path prov = in_dir / "provenance.json";
  if (fs::exists(prov, ec)) {
    in.provenance = ReadProvenance(prov);
  } else {
    in.warnings.push_back(Rel(prov) + ": missing; version, commit and machine are unknown");
  }
  if (fs::exists(in_dir / "table.json", ec)) {
    in.tables.push_back(ReadTable(in_dir, "", in.warnings));
  } else {
    // A folder holding table.json is a table; one named tableN (or a provenance stage
    // named tableN) must hold its table.json.
    std::set<std::string> folders;
    for (const auto& e : fs::directory_iterator(in_dir)) {
      const std::string name = e.path().filename().string();
      if (!e.is_directory()) continue;
      if (IsTableFolderName(name) || fs::exists(e.path() / "table.json", ec)) folders.insert(name);
    }
    if (in.provenance) {
      for (const Stage& s : in.provenance->stages) {
        if (IsTableFolderName(s.name)) folders.insert(s.name);
      }
    }
    for (const std::string& folder : folders) in.tables.push_back(ReadTable(in_dir, folder, in.warnings));
  }
  if (in.tables.empty()) {
    throw ReportError((in_dir / "table.json").string() +
                      ": missing (no table.json in the folder nor in any table*/ subfolder)");
  }
  in.figures = ReadFigures(in_dir, in.warnings);
  in.frames = ReadFrames(in_dir);
  if (in.provenance) {
    for (const TableInput& t : in.tables) {
      // A stage may run fewer runs per row than the job (provenance stages[].runs_per_row);
      // a row of such a stage may also be a batch of the job's count taken whole from an
      // earlier stage (Table IV's own reading in the readings table).
      std::int64_t expected = in.provenance->runs_per_row;
      for (const Stage& s : in.provenance->stages) {
        if (s.name == t.folder && s.runs_per_row > 0) expected = s.runs_per_row;
      }
      for (const TableRow& r : t.rows) {
        if (r.summary.runs != expected && r.summary.runs != in.provenance->runs_per_row) {
          in.warnings.push_back(
              Rel(in_dir / t.folder / r.dir / "summary.json") + ": runs = " + std::to_string(r.summary.runs) +
              " but provenance.json says runs_per_row = " + std::to_string(expected) +
              (expected != in.provenance->runs_per_row ? " for stage " + t.folder : std::string()));
        }
      }
    }
  }
  return in;
}

}  // namespace fasp::reports
