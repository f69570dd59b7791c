// `fasp report`: the HTML report from outputs already on disk, optionally compared with a
// baseline run, and the verdicts as Markdown and JUnit XML for CI.
#include <filesystem>
#include <iostream>

#include "app/assets_dir.h"
#include "app/commands.h"
#include "reports/report.h"
#include "results/atomic_file.h"

namespace fasp::app {

Action RegisterReport(CLI::App& app) {
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto baseline = std::make_shared<std::string>();
  auto z = std::make_shared<double>(3.0);
  auto assets = std::make_shared<std::string>(DefaultAssetsDir());
  auto markdown = std::make_shared<std::string>();
  auto junit = std::make_shared<std::string>();
  CLI::App* cmd =
      app.add_subcommand("report", "Assemble index.html from Monte Carlo outputs and figures on disk");
  cmd->add_option("--in", *in, "Folder written by `fasp paper` or `fasp mc`")->required();
  cmd->add_option("--out", *out, "Report folder (may equal --in)")->required();
  cmd->add_option(
      "--baseline", *baseline,
      "An older run's folder (same layout): show its values beside ours, flag changes beyond MC error");
  cmd->add_option("--baseline-z", *z, "|z| above which a change is flagged (default 3)")
      ->check(CLI::Range(0.1, 100.0));
  cmd->add_option("--assets", *assets, "Assets folder with paper/tables.json");
  cmd->add_option(
      "--markdown", *markdown,
      "Also write the verdicts as Markdown to FILE (verdict table, calibration pool, rows changed against "
      "--baseline): for a CI job summary or a merge-request comment");
  cmd->add_option(
      "--junit", *junit,
      "Also write the verdicts as JUnit XML to FILE: one test case per verdict row, calibration row and "
      "pool, failed when the risk is exceeded");
  return [in, out, baseline, z, assets, markdown, junit]() {
    if (!std::filesystem::is_directory(*in)) throw UsageError(*in + ": input folder does not exist");
    if (!baseline->empty() && !std::filesystem::is_directory(*baseline)) {
      throw UsageError("--baseline " + *baseline + ": folder does not exist");
    }
    results::RequireOutputDir(*out, true);
    reports::ReportOptions ro;
    ro.title = "fasp — reproduction of Karyotakis et al.";
    ro.paper_tables_file = std::filesystem::path(*assets) / "paper" / "tables.json";
    ro.baseline_dir = *baseline;
    ro.baseline_z_threshold = *z;
    ro.markdown_file = *markdown;
    ro.junit_file = *junit;
    for (const std::string* f : {markdown.get(), junit.get()}) {
      if (f->empty()) continue;
      const std::filesystem::path parent = std::filesystem::absolute(*f).parent_path();
      if (!std::filesystem::is_directory(parent)) throw UsageError(*f + ": its folder does not exist");
    }
    try {
      reports::BuildReport(*in, *out, ro);
    } catch (const reports::ReportError& e) {
      throw UsageError(e.what());
    }
    std::cout << (std::filesystem::path(*out) / "index.html").string() << '\n';
    return 0;
  };
}

}  // namespace fasp::app
