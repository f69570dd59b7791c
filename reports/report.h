// The HTML report: reads the Monte Carlo outputs that `fasp paper` / `fasp mc`
// left on disk (provenance, table/summary/timing JSON, figures, frame sequences), compares
// Tables I, II and IV with the paper's published numbers (assets/paper/tables.json) and
// writes one self-contained `index.html` atomically (temporary name, then rename).
// The verdict per row uses the Wilson score interval of the hit rate (reports/wilson.h);
// the paper's validation criterion is "Hit Rate vs. prescribed risk α_T" (§IX, §X).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "results/error.h"
#include "results/mc_summary.h"
#include "results/mc_timing.h"

namespace fasp::reports {

/// A missing or corrupt input file (or an unusable output folder). The message starts with
/// the offending file's path and, for JSON syntax errors, gives the parse position. The
/// results module's error: its readers are the report's.
using ReportError = results::FileError;

struct ReportOptions {
  /// Report heading; empty = "fasp — paper reproduction report".
  std::string title;
  /// The paper's published tables; empty = the copy of assets/paper/tables.json built
  /// into the library (so an installed `fasp` needs no source tree).
  std::filesystem::path paper_tables_file;
  /// For tests only: called once after the first half of index.html has been written to
  /// the temporary file and flushed. A hook that throws or kills the process simulates an
  /// interrupted build; the previous index.html must survive either.
  std::function<void(const std::filesystem::path& temp_file)> after_partial_write;
  /// A baseline run's folder (an older commit's output, same layout): each row is shown
  /// beside the baseline's and changes beyond Monte Carlo error are flagged
  /// (reports/baseline_compare_internal.h). Empty = no comparison.
  std::filesystem::path baseline_dir;
  /// |z| above which a baseline comparison flags a change. > 0.
  double baseline_z_threshold = 3.0;
  /// When set, BuildReport also writes (atomically, from the same inputs and comparison) the
  /// verdicts as Markdown (RenderVerdictMarkdown) and as JUnit XML (RenderVerdictJunit).
  std::filesystem::path markdown_file;
  std::filesystem::path junit_file;
};

/// `summary.json` of one Monte Carlo batch (one table row), as the results module reads it
/// (results::ReadMcSummary); optional metrics are nullopt when they do not apply (mode) or
/// have no samples (no hits).
using RowSummary = results::McSummary;

/// The summary's JSON object (summary.json's fields), for fields looked up by name
/// (paper-row matching, table columns).
nlohmann::json SummaryFields(const RowSummary& summary);

/// `timing.json` of one batch.
using RowTiming = results::McTiming;

struct TableRow {
  std::string label;
  std::string dir;  // relative to the table folder
  /// Sweep key → value for this combination.
  nlohmann::json values = nlohmann::json::object();
  RowSummary summary;
  RowTiming timing;
};

struct TableInput {
  /// Folder relative to in_dir ("table1"; "" when in_dir itself is a single table).
  std::string folder;
  std::string name;
  std::string title;
  std::string scenario_file;  // relative to the table folder
  std::string scenario_text;  // its contents (empty if the file is absent; a warning then)
  std::vector<std::string> sweep_keys;
  std::vector<TableRow> rows;
  bool has_csv = false;
};

struct FigureInput {
  std::string file;  // relative to figures/
  std::string title;
  std::string caption;
  nlohmann::json source = nlohmann::json::object();
};

struct FrameSequence {
  std::string dir;  // relative to frames/
  std::string title;
  std::string caption;
  double fps = 30.0;
  std::int64_t count = 0;
  std::int64_t width = 0, height = 0;
  /// The sequence's H.264 MP4 relative to its folder ("video.mp4"), "" when there is none.
  std::string video;
  nlohmann::json source = nlohmann::json::object();
};

struct Stage {
  std::string name;
  double wall_time_s = 0.0;
  /// Runs per row of the stage's Monte Carlo batches (`fasp paper` records it for each;
  /// the readings and calibration stages run fewer than the job's runs_per_row); 0 = not
  /// recorded (older files, or not a Monte Carlo stage): the job's count is expected.
  std::int64_t runs_per_row = 0;
};

struct Provenance {
  std::string fasp_version, git_commit, date_utc, hostname, solver, command;
  std::int64_t cores = 0;
  std::uint64_t seed = 0;
  std::int64_t runs_per_row = 0;
  std::vector<Stage> stages;
  double wall_time_s = 0.0;
};

/// Everything the report shows, as read from disk.
struct ReportInputs {
  std::optional<Provenance> provenance;  // absent when there is no provenance.json
  std::vector<TableInput> tables;        // sorted by folder name
  std::vector<FigureInput> figures;
  std::vector<FrameSequence> frames;  // sorted by folder name
  /// Consistency problems found while reading (shown in the report, never hidden).
  std::vector<std::string> warnings;
  /// The folder these inputs were read from (runs.csv files are read from it on demand).
  std::filesystem::path source_dir;
};

/// Reads the layout of `fasp paper --out DIR` (tables in DIR/<table>/table.json) or of
/// `fasp mc --out DIR` (DIR/table.json). Throws ReportError for a missing or corrupt file.
ReportInputs ReadReportInputs(const std::filesystem::path& in_dir);

/// The complete index.html text for `inputs` (deterministic: same inputs, same bytes).
/// Links are relative to the folder that holds in_dir's files. Throws ReportError for a
/// corrupt paper table file.
std::string RenderReportHtml(const ReportInputs& inputs, const ReportOptions& options);

/// The verdicts as Markdown, for a CI job summary or a merge-request comment: the verdict
/// table (one line per row: hits, hit rate, Wilson interval, verdict, the paper's), the
/// calibration pool and, with options.baseline_dir, the rows that changed beyond Monte Carlo
/// error. Deterministic: same inputs, same bytes.
std::string RenderVerdictMarkdown(const ReportInputs& inputs, const ReportOptions& options);

/// The verdicts as JUnit XML (the form GitLab and Jenkins read): one <testcase> per row of the
/// verdict table, per calibration row (road × risk) and per calibration pool, failed
/// (<failure type="exceeded">) when the risk is exceeded, each with its numbers. Test case
/// times are the batches' wall times, so only they differ between identical runs.
std::string RenderVerdictJunit(const ReportInputs& inputs, const ReportOptions& options);

/// Reads in_dir, copies every file the report links into out_dir when they differ, and
/// writes out_dir/index.html atomically. Throws ReportError (message names the file).
void BuildReport(const std::filesystem::path& in_dir, const std::filesystem::path& out_dir,
                 const ReportOptions& options);

}  // namespace fasp::reports
