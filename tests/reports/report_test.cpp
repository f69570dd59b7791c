// Tests of the HTML report: content of a report built from a small fixture,
// links that resolve, escaping of text from files, atomic replacement of index.html under
// an injected failure and under SIGKILL half-way, and ReportError naming the bad file.
#include "reports/report.h"

#include <regex>
#include <set>
#include <string>
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <signal.h>
#include <unistd.h>

#include "report_fixture.h"
#include "reports/html_escape.h"

namespace fs = std::filesystem;
using fasp::reports::BuildReport;
using fasp::reports::HtmlEscape;
using fasp::reports::ReportError;
using fasp::reports::ReportOptions;
using namespace fasp::reports::testing;

namespace {

/// The text of <section ... id="id"> up to its closing tag.
std::string Section(const std::string& html, const std::string& id) {
  const auto start = html.find("id=\"" + id + "\"");
  if (start == std::string::npos) return "";
  const auto end = html.find("</section>", start);
  return html.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

/// The <tr> ... </tr> of `section` whose text contains `needle`.
std::string RowContaining(const std::string& section, const std::string& needle) {
  const auto at = section.find(needle);
  if (at == std::string::npos) return "";
  const auto start = section.rfind("<tr", at);
  const auto end = section.find("</tr>", at);
  return section.substr(start, end - start);
}

std::string HtmlUnescape(std::string s) {
  const std::pair<const char*, const char*> entities[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities) {
    for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + 1)) {
      s.replace(p, std::string(from).size(), to);
    }
  }
  return s;
}

std::string UrlDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

/// Every href/src of index.html (and every frame the viewer will load) names an existing
/// file inside `dir`, or an id of the page. Returns the number of links checked.
int CheckLinks(const fs::path& dir, const std::string& html) {
  std::set<std::string> ids;
  const std::regex id_re("id=\"([^\"]*)\"");
  for (std::sregex_iterator it(html.begin(), html.end(), id_re), end; it != end; ++it) ids.insert((*it)[1]);
  const std::regex link_re("(?:href|src)=\"([^\"]*)\"");
  int checked = 0;
  const fs::path root = fs::weakly_canonical(dir);
  for (std::sregex_iterator it(html.begin(), html.end(), link_re), end; it != end; ++it) {
    const std::string link = HtmlUnescape((*it)[1]);
    INFO("link " << link);
    REQUIRE_FALSE(link.empty());
    if (link[0] == '#') {
      CHECK(ids.count(link.substr(1)) == 1);
      ++checked;
      continue;
    }
    CHECK(link.find("://") == std::string::npos);
    CHECK(link.rfind("data:", 0) != 0);
    CHECK(link[0] != '/');
    const fs::path target = fs::weakly_canonical(dir / UrlDecode(link));
    CHECK(target.string().rfind(root.string(), 0) == 0);
    CHECK(fs::is_regular_file(target));
    ++checked;
  }
  const std::regex viewer_re("data-base=\"([^\"]*)\" data-count=\"([0-9]+)\"");
  for (std::sregex_iterator it(html.begin(), html.end(), viewer_re), end; it != end; ++it) {
    const std::string base = UrlDecode(HtmlUnescape((*it)[1]));
    const int count = std::stoi((*it)[2]);
    for (int k = 0; k < count; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", k);
      INFO("frame " << base << name);
      CHECK(fs::is_regular_file(dir / (base + name)));
      ++checked;
    }
  }
  return checked;
}

std::string BuildAndRead(const fs::path& in, const fs::path& out, const ReportOptions& o = {}) {
  BuildReport(in, out, o);
  return ReadFile(out / "index.html");
}

std::vector<std::string> StrayTemporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find("index.html") != std::string::npos && name != "index.html") out.push_back(name);
  }
  return out;
}

}  // namespace

TEST_CASE("report from a small fixture shows every row, figure, verdict and the provenance") {
  TempDir tmp("content");
  WriteFixture(tmp.path());
  const std::string html = BuildAndRead(tmp.path(), tmp.path());

  SECTION("verdict table: a row per sweep row with the rule's outcome") {
    const std::string v = Section(html, "verdict");
    REQUIRE_FALSE(v.empty());
    CHECK(v.find("<th class=\"l\">Verdict</th>") != std::string::npos);
    CHECK(v.find("Wilson 95 % interval") != std::string::npos);
    CHECK(v.find("lo ≤ α_T") != std::string::npos);  // the rule is stated
    // 0/20 at 1 %: Wilson [0, 16.1 %] contains 1 % -> met.
    CHECK(RowContaining(v, ">risk 1 %<").find("badge met") != std::string::npos);
    CHECK(RowContaining(v, ">risk 1 %<").find("[0.0, 16.1] %") != std::string::npos);
    // 3/20 at 50 %: Wilson [5.2 %, 36.0 %] is below 50 % -> conservative.
    CHECK(RowContaining(v, ">risk 50 %<").find("badge conservative") != std::string::npos);
    CHECK(RowContaining(v, ">risk 50 %<").find("[5.2, 36.0] %") != std::string::npos);
    // 17/20 at 10 %: far above -> exceeded.
    CHECK(RowContaining(v, "lead mean<").find("badge exceeded") != std::string::npos);
    CHECK(RowContaining(v, ">baseline<").find("badge met") != std::string::npos);
    // The paper's own verdict for 6.2 % of 1000 at 10 %: [4.9 %, 7.9 %] -> conservative.
    CHECK(RowContaining(v, ">risk 10 %<")
              .find("6.2 %</td><td class=\"l\"><span class=\"badge conservative\"") != std::string::npos);
  }

  SECTION("Tables I, II and IV: every row, ours next to the paper's, and the difference") {
    const std::string t1 = Section(html, "tab-table1");
    const std::string t2 = Section(html, "tab-table2");
    const std::string t4 = Section(html, "tab-table4");
    REQUIRE_FALSE(t1.empty());
    REQUIRE_FALSE(t2.empty());
    REQUIRE_FALSE(t4.empty());
    CHECK(t1.find("Table I, §IX") != std::string::npos);
    for (const char* label : {"risk 1 %", "risk 10 %", "risk 50 %"}) {
      CHECK(t1.find(std::string(">") + label + "<") != std::string::npos);
    }
    // risk 10 %: ours 1/20 = 5.0 %, paper 6.2 %, Δ −1.2 pp; pre-braking speed 60.8 vs 60.5.
    const std::string r10 = RowContaining(t1, ">risk 10 %<");
    CHECK(r10.find(">5.0</td><td class=\"paper\">6.2</td><td class=\"diff\">-1.2 pp<") != std::string::npos);
    CHECK(r10.find(">60.8</td><td class=\"paper\">60.5</td><td class=\"diff\">+0.3 km/h<") !=
          std::string::npos);
    // Paper rows we did not run are listed, not dropped.
    CHECK(t1.find("α_T = 5 % (paper only)") != std::string::npos);
    CHECK(t1.find("α_T = 99 % (paper only)") != std::string::npos);
    CHECK(t2.find("camera 100 % · not occluded · lead upper") != std::string::npos);
    CHECK(RowContaining(t2, ">camera 100 % · not occluded · lead upper<")
              .find("<td class=\"paper\">10.8</td>") != std::string::npos);
    CHECK(RowContaining(t4, ">CC-MPC<").find("<td class=\"paper\">7.7</td>") != std::string::npos);
    CHECK(RowContaining(t4, ">baseline<").find("<td class=\"paper\">0.6</td>") != std::string::npos);
    // Solver statistics, failures/fallbacks, parameters and the scenario text.
    CHECK(t1.find("Solver failures") != std::string::npos);
    CHECK(t1.find("Fallback reasons") != std::string::npos);
    CHECK(t1.find("<td>2 / 1 / 0 / 0 / 0</td><td>0</td>") != std::string::npos);  // reasons, failed runs
    CHECK(t1.find("21.50") != std::string::npos);                                 // solve time median [ms]
    CHECK(t1.find("aeb.braking_start_m") != std::string::npos);
    CHECK(t1.find("<pre class=\"toml\">[scenario]") != std::string::npos);
    CHECK(t4.find("controller.actuator_buffer") != std::string::npos);
  }

  SECTION("figures with captions and their source run; a frame viewer per sequence") {
    const std::string f = Section(html, "figures");
    CHECK(f.find("<img src=\"figures/fig3_aeb_run.png\"") != std::string::npos);
    CHECK(f.find("<img src=\"figures/fig4_acc_run.png\"") != std::string::npos);
    CHECK(f.find("AEB run that misses the target speed") != std::string::npos);
    CHECK(f.find("seed 1, run index 0") != std::string::npos);
    CHECK(f.find("run index 3") != std::string::npos);
    const std::string fr = Section(html, "frames");
    CHECK(fr.find("class=\"viewer\"") != std::string::npos);
    CHECK(fr.find("data-base=\"frames/aeb_hit/\" data-count=\"6\"") != std::string::npos);
    for (const char* act : {"first", "prev", "play", "next", "last"}) {
      CHECK(fr.find(std::string("data-act=\"") + act + "\"") != std::string::npos);
    }
    CHECK(fr.find("type=\"range\"") != std::string::npos);
  }

  SECTION("provenance block") {
    const std::string p = Section(html, "provenance");
    REQUIRE_FALSE(p.empty());
    for (const char* s : {"abcdef123456", "2026-12-13T14:00:00Z", "2 cores", "ci-runner",
                          "fasp paper --runs 20", ">table2<", "40.0 %", "50.0 s"}) {
      INFO(s);
      CHECK(p.find(s) != std::string::npos);
    }
  }

  SECTION("consistent inputs raise no warnings; the page is self-contained") {
    CHECK(Section(html, "checks").find("All checks passed") != std::string::npos);
    CHECK(html.find("http://") == std::string::npos);
    CHECK(html.find("https://") == std::string::npos);
    CHECK(html.find("<link") == std::string::npos);
    CHECK(html.find("name=\"viewport\"") != std::string::npos);
    CHECK(html.find("@media (max-width") != std::string::npos);
  }

  SECTION("every link resolves to a file inside the folder") {
    CHECK(CheckLinks(tmp.path(), html) > 30);
    CHECK(html.find("href=\"table1/risk-10/runs.csv\"") != std::string::npos);
    CHECK(html.find("href=\"table2/table.csv\"") != std::string::npos);
    CHECK(html.find("href=\"table4/cc-mpc/summary.json\"") != std::string::npos);
  }
}

TEST_CASE("report into another folder copies what it links and leaves the input untouched") {
  TempDir in("copy_in"), out("copy_out");
  WriteFixture(in.path());
  const std::string html = BuildAndRead(in.path(), out.path() / "report");
  CHECK(CheckLinks(out.path() / "report", html) > 30);
  CHECK_FALSE(fs::exists(in.path() / "index.html"));
  CHECK(ReadFile(out.path() / "report" / "frames" / "aeb_hit" / "frame_00005.png") ==
        ReadFile(in.path() / "frames" / "aeb_hit" / "frame_00005.png"));
  // Same inputs, same bytes, wherever the report is written.
  CHECK(BuildAndRead(in.path(), in.path()) == html);
  CHECK(BuildAndRead(in.path(), in.path()) == html);
}

TEST_CASE("the single-table layout of fasp mc --out is reported too") {
  TempDir tmp("single");
  WriteFixture(tmp.path(), {.figures = false, .frames = false});
  const fs::path table = tmp.path() / "table4";
  // `fasp mc` names the table after its scenario file; it still pairs with Table IV.
  const fs::path tj = table / "table.json";
  std::string t = ReadFile(tj);
  t.replace(t.find("\"name\": \"table4\""), 16, "\"name\": \"table4_acc_baseline\"");
  WriteFile(tj, t);
  const std::string html = BuildAndRead(table, table);
  CHECK(Section(html, "tab-table4-acc-baseline").find("<td class=\"paper\">7.7</td>") != std::string::npos);
  CHECK(html.find("Table IV — CC-MPC vs. RSS baseline") != std::string::npos);
  CHECK(html.find("href=\"cc-mpc/runs.csv\"") != std::string::npos);
  CHECK(Section(html, "checks").find("provenance.json: missing") != std::string::npos);
  CheckLinks(table, html);
}

TEST_CASE("text from files is HTML-escaped, in content and in attributes") {
  TempDir tmp("escape");
  const std::string evil = "Damp <script>alert(\"x\")</script> & 'co'";
  WriteFixture(tmp.path(), {.table1_title = evil});
  // A figure title lands in an alt attribute.
  const fs::path figs = tmp.path() / "figures" / "figures.json";
  std::string fj = ReadFile(figs);
  fj.replace(fj.find("AEB run that misses the target speed"), 36, "fig \\\"quoted\\\" <b> & more");
  WriteFile(figs, fj);
  const std::string html = BuildAndRead(tmp.path(), tmp.path());
  CHECK(html.find("<script>alert") == std::string::npos);
  CHECK(html.find("</script> &") == std::string::npos);
  const std::string escaped = "Damp &lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt; &amp; &#39;co&#39;";
  CHECK(escaped == HtmlEscape(evil));
  CHECK(
      Section(html, "tab-table1").find("<h2>Table I — " + escaped + " <span class=\"ref\">§IX</span></h2>") !=
      std::string::npos);
  CHECK(Section(html, "tab-table1").find("<td class=\"l label\">" + escaped + "</td>") !=
        std::string::npos);  // name
  CHECK(html.find("alt=\"fig &quot;quoted&quot; &lt;b&gt; &amp; more\"") != std::string::npos);
  CHECK(html.find("<b> & more") == std::string::npos);
  // The scenario file text (which contains the name) is escaped inside <pre> too.
  CHECK(html.find("name = &quot;" + escaped) != std::string::npos);
  // Exactly one <script> element: the report's own viewer script.
  std::size_t scripts = 0;
  for (std::size_t p = html.find("<script"); p != std::string::npos; p = html.find("<script", p + 1))
    ++scripts;
  CHECK(scripts == 1);
}

TEST_CASE("an interrupted report build leaves the previous index.html intact") {
  TempDir tmp("atomic");
  WriteFixture(tmp.path());
  const fs::path index = tmp.path() / "index.html";
  const std::string old = BuildAndRead(tmp.path(), tmp.path());
  // Make the next report differ, so a partial or finished write would be visible.
  const fs::path prov = tmp.path() / "provenance.json";
  std::string pj = ReadFile(prov);
  pj.replace(pj.find("abcdef123456"), 12, "fedcba654321");
  WriteFile(prov, pj);

  SECTION("failure injected after half of the file is written") {
    ReportOptions o;
    bool called = false;
    o.after_partial_write = [&](const fs::path& temp) {
      called = true;
      CHECK(fs::file_size(temp) > 0);
      CHECK(fs::file_size(temp) < old.size());
      throw std::runtime_error("injected failure");
    };
    CHECK_THROWS_WITH(BuildReport(tmp.path(), tmp.path(), o), "injected failure");
    CHECK(called);
    CHECK(ReadFile(index) == old);
    CHECK(StrayTemporaries(tmp.path()).empty());
  }

  SECTION("process killed (SIGKILL) half-way through writing") {
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      ReportOptions o;
      o.after_partial_write = [](const fs::path&) { ::kill(::getpid(), SIGKILL); };
      try {
        BuildReport(tmp.path(), tmp.path(), o);
      } catch (...) {
        ::_exit(3);
      }
      ::_exit(0);  // not reached: the hook kills the process
    }
    int status = 0;
    REQUIRE(::waitpid(child, &status, 0) == child);
    REQUIRE(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == SIGKILL);
    CHECK(ReadFile(index) == old);
    // The half-written temporary is left behind under its own name, never as index.html.
    const auto stray = StrayTemporaries(tmp.path());
    REQUIRE(stray.size() == 1);
    CHECK(stray[0].rfind(".index.html.tmp-" + std::to_string(child) + "-", 0) == 0);
    const std::string partial = ReadFile(tmp.path() / stray[0]);
    CHECK(partial.size() > 0);
    CHECK(partial.size() < old.size());
    // The next build replaces the report and clears the leftover.
    const std::string fresh = BuildAndRead(tmp.path(), tmp.path());
    CHECK(fresh != old);
    CHECK(fresh.find("fedcba654321") != std::string::npos);
    CHECK(StrayTemporaries(tmp.path()).empty());
  }
}

TEST_CASE("a missing or corrupt input fails with ReportError naming the file") {
  TempDir tmp("errors");
  WriteFixture(tmp.path());
  const fs::path index = tmp.path() / "index.html";
  const std::string old = BuildAndRead(tmp.path(), tmp.path());
  auto message_of = [&]() -> std::string {
    try {
      BuildReport(tmp.path(), tmp.path(), {});
    } catch (const ReportError& e) {
      return e.what();
    }
    return "(no ReportError)";
  };
  const fs::path summary = tmp.path() / "table1" / "risk-10" / "summary.json";
  const std::string summary_text = ReadFile(summary);

  SECTION("missing summary.json") {
    fs::remove(summary);
    CHECK(message_of() == summary.string() + ": missing");
  }
  SECTION("truncated summary.json: file and parse position") {
    WriteFile(summary, summary_text.substr(0, 40));
    const std::string m = message_of();
    CHECK(m.rfind(summary.string() + ": invalid JSON at byte ", 0) == 0);
    CHECK(m.find("parse error at line") != std::string::npos);
  }
  SECTION("summary.json with a wrong type names the key") {
    std::string t = summary_text;
    t.replace(t.find("\"hits\": 1"), 9, "\"hits\": \"1\"");
    WriteFile(summary, t);
    CHECK(message_of() == summary.string() + ": key 'hits': expected an integer, found string");
  }
  SECTION("summary.json with hits > runs") {
    std::string t = summary_text;
    t.replace(t.find("\"hits\": 1"), 9, "\"hits\": 21");
    WriteFile(summary, t);
    CHECK(message_of() == summary.string() + ": key 'hits': 21 is not in [0, runs = 20]");
  }
  SECTION("corrupt table.json") {
    const fs::path table = tmp.path() / "table2" / "table.json";
    WriteFile(table, "{\"name\": \"table2\", \"rows\": [");
    const std::string m = message_of();
    CHECK(m.rfind(table.string() + ": invalid JSON at byte ", 0) == 0);
  }
  SECTION("missing table.json of a table folder") {
    const fs::path table = tmp.path() / "table4" / "table.json";
    fs::remove(table);
    CHECK(message_of() == table.string() + ": missing");
  }
  SECTION("a table folder named in provenance.json's stages that is gone") {
    fs::remove_all(tmp.path() / "table2");
    CHECK(message_of() == (tmp.path() / "table2" / "table.json").string() + ": missing");
  }
  SECTION("corrupt provenance.json") {
    WriteFile(tmp.path() / "provenance.json", "{\"fasp_version\": \"0.1.0\"}");
    CHECK(message_of() == (tmp.path() / "provenance.json").string() + ": key 'git_commit': missing");
  }
  SECTION("a row directory escaping the table folder") {
    const fs::path table = tmp.path() / "table4" / "table.json";
    std::string t = ReadFile(table);
    t.replace(t.find("\"dir\": \"baseline\""), 17, "\"dir\": \"../table1\"");
    WriteFile(table, t);
    CHECK(message_of() ==
          table.string() + ": key 'rows[1].dir': '../table1' is not a relative path inside the folder");
  }
  SECTION("missing runs.csv, figure and frame") {
    fs::remove(tmp.path() / "table1" / "risk-1" / "runs.csv");
    CHECK(message_of() == (tmp.path() / "table1" / "risk-1" / "runs.csv").string() + ": missing");
    WriteFile(tmp.path() / "table1" / "risk-1" / "runs.csv", "run_index\n");
    fs::remove(tmp.path() / "figures" / "fig4_acc_run.png");
    CHECK(message_of() == (tmp.path() / "figures" / "fig4_acc_run.png").string() + ": missing");
    WritePng(tmp.path() / "figures" / "fig4_acc_run.png", 8, 8, 0);
    fs::remove(tmp.path() / "frames" / "aeb_hit" / "frame_00003.png");
    CHECK(message_of() == (tmp.path() / "frames" / "aeb_hit" / "frame_00003.png").string() + ": missing");
  }
  // Whatever failed, the previous report is still there.
  CHECK(ReadFile(index) == old);
}

TEST_CASE("inconsistent inputs are reported as warnings, not hidden") {
  TempDir tmp("warnings");
  WriteFixture(tmp.path());
  const fs::path summary = tmp.path() / "table1" / "risk-50" / "summary.json";
  auto j = nlohmann::json::parse(ReadFile(summary));
  j["hit_rate_ci95"] = {0.10, 0.20};
  WriteFile(summary, j.dump(2));
  // A sweep row that matches no paper row.
  const fs::path table = tmp.path() / "table2" / "table.json";
  std::string t = ReadFile(table);
  for (std::size_t p = t.find("\"mean\""); p != std::string::npos; p = t.find("\"mean\"", p + 1)) {
    t.replace(p, 6, "\"zero\"");
  }
  WriteFile(table, t);
  const std::string html = BuildAndRead(tmp.path(), tmp.path());
  const std::string checks = Section(html, "checks");
  CHECK(checks.find("4 problems found") != std::string::npos);
  CHECK(checks.find("risk-50/summary.json: hit_rate_ci95 [0.100000, 0.200000] differs from the Wilson") !=
        std::string::npos);
  // table.json's copies of the summaries no longer equal the summary.json files.
  CHECK(checks.find("table1/table.json: rows[2].summary differs from") != std::string::npos);
  CHECK(checks.find("table2/table.json: rows[1].summary differs from") != std::string::npos);
  CHECK(checks.find("row &#39;camera 100 % · not occluded · lead mean&#39; matches no row") !=
        std::string::npos);
  // The report still uses the Wilson interval recomputed from hits/runs: 3/20 -> [5.2, 36.0].
  CHECK(RowContaining(Section(html, "verdict"), ">risk 50 %<").find("[5.2, 36.0] %") != std::string::npos);
}

TEST_CASE("a stage's own runs per row is what its table's rows are checked against") {
  TempDir tmp("stage_runs");
  WriteFixture(tmp.path());  // 20 runs per row in every table
  const fs::path prov_file = tmp.path() / "provenance.json";
  auto prov = nlohmann::json::parse(ReadFile(prov_file));
  // The job claims 40 runs per row; the table4 stage records its own 20.
  prov["runs_per_row"] = 40;
  for (auto& s : prov["stages"]) {
    if (s["name"] == "table4") s["runs_per_row"] = 20;
  }
  WriteFile(prov_file, prov.dump(2));
  const std::string html = BuildAndRead(tmp.path(), tmp.path());
  const std::string checks = Section(html, "checks");
  CHECK(checks.find("table1/risk-50/summary.json: runs = 20 but provenance.json says runs_per_row = 40") !=
        std::string::npos);
  CHECK(checks.find("table4/") == std::string::npos);
  // The stage table shows the stage's count, and a dash where none is recorded.
  const std::string prov_section = Section(html, "provenance");
  CHECK(prov_section.find(">table4</td><td>9.5</td>") != std::string::npos);
  CHECK(RowContaining(prov_section, ">table4<").find("<td>20</td>") != std::string::npos);
  CHECK(RowContaining(prov_section, ">table1<").find("<td>—</td>") != std::string::npos);

  // A row may also have the job's count (a batch taken whole from an earlier stage): with
  // the job at 20 and table4's stage at 10, table4's 20-run rows raise no warning.
  prov["runs_per_row"] = 20;
  for (auto& s : prov["stages"]) {
    if (s["name"] == "table4") s["runs_per_row"] = 10;
  }
  WriteFile(prov_file, prov.dump(2));
  CHECK(Section(BuildAndRead(tmp.path(), tmp.path()), "checks").find("summary.json: runs =") ==
        std::string::npos);
  // A count that matches neither the stage's nor the job's is reported, naming the stage.
  prov["runs_per_row"] = 30;
  WriteFile(prov_file, prov.dump(2));
  const std::string checks3 = Section(BuildAndRead(tmp.path(), tmp.path()), "checks");
  CHECK(checks3.find(
            "table4/baseline/summary.json: runs = 20 but provenance.json says runs_per_row = 10 for stage "
            "table4") != std::string::npos);
}

TEST_CASE("a table that extends a paper table's name is headed and listed without repeating the reference") {
  TempDir tmp("readings_heading");
  WriteFixture(tmp.path(), {.figures = false, .frames = false});
  // The RSS readings table as `fasp paper` writes it: folder and name extend "table4".
  fs::copy(tmp.path() / "table4", tmp.path() / "table4_rss_readings", fs::copy_options::recursive);
  const fs::path tj = tmp.path() / "table4_rss_readings" / "table.json";
  std::string t = ReadFile(tj);
  t.replace(t.find("\"name\": \"table4\""), 16, "\"name\": \"table4_rss_readings\"");
  const std::string old_title = "\"title\": \"Table IV: CC-MPC vs. RSS baseline\"";
  t.replace(t.find(old_title), old_title.size(), "\"title\": \"Table IV, baseline readings of (41)-(44)\"");
  WriteFile(tj, t);
  const std::string html = BuildAndRead(tmp.path(), tmp.path());
  CHECK(html.find("<h2>Table IV — baseline readings of (41)-(44)") != std::string::npos);
  CHECK(html.find("Table IV — Table IV") == std::string::npos);
  CHECK(html.find("<h2>Table IV — CC-MPC vs. RSS baseline") != std::string::npos);
  // Navigation: the paper table by its reference, the other by the reference and its heading.
  const std::string nav =
      html.substr(html.find("<nav class=\"toc\">"), html.find("</nav>") - html.find("<nav class=\"toc\">"));
  CHECK(nav.find("\">Table IV</a>") != std::string::npos);
  CHECK(nav.find("\">Table IV · baseline readings</a>") != std::string::npos);
}
