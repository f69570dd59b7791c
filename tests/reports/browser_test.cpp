// Browser test of the HTML report (CTest label `browser`): a report built from
// the small fixture is opened in headless Chromium at a wide-screen and a phone size; the
// DOM after load (the report's script records how many <img> decoded, the page and
// viewport widths, and which table boxes are narrower than their tables) must show every
// image loaded, the viewer initialised, the tables present, every table fitting its box at
// 1,280 px and no sideways scrolling of the page on the phone, where the wide tables scroll
// inside their boxes; the screenshots must be real pictures.
// A report with a deleted figure must be caught by the same check (the check can fail).
// The screenshots stay in <build>/tests/reports/browser/ for a person to look at.
#include <cstdlib>
#include <regex>
#include <set>
#include <string>
#include <sys/wait.h>

#include <catch2/catch.hpp>

#include "report_fixture.h"
#include "reports/report.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace fs = std::filesystem;
using namespace fasp::reports::testing;

namespace {

constexpr const char* kChromium = "/usr/bin/chromium";

struct BrowserRun {
  int exit_code = -1;
  std::string dom;
  std::string log;
};

/// Opens `page` in headless Chromium with a fresh profile; writes the screenshot to `png`
/// (if not empty) and returns the DOM after scripts ran (--virtual-time-budget).
BrowserRun OpenInChromium(const fs::path& page, const std::string& window, const fs::path& work,
                          const std::string& tag, const fs::path& png) {
  const fs::path profile = work / ("profile-" + tag);
  fs::remove_all(profile);
  fs::create_directories(profile);
  const fs::path dom = work / ("dom-" + tag + ".html");
  const fs::path log = work / ("chromium-" + tag + ".log");
  std::string cmd = "timeout 120 '" + std::string(kChromium) +
                    "' --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                    " --disable-background-networking --disable-component-update --disable-sync"
                    " --user-data-dir='" +
                    profile.string() + "' --window-size=" + window + " --virtual-time-budget=5000 --dump-dom";
  if (!png.empty()) cmd += " --screenshot='" + png.string() + "'";
  cmd += " 'file://" + fs::absolute(page).string() + "' > '" + dom.string() + "' 2> '" + log.string() + "'";
  BrowserRun r;
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.dom = fs::exists(dom) ? ReadFile(dom) : "";
  r.log = fs::exists(log) ? ReadFile(log) : "";
  fs::remove_all(profile);
  return r;
}

/// The integer value of attribute `name` on <body>, or -1.
long BodyAttribute(const std::string& dom, const std::string& name) {
  const auto body = dom.find("<body");
  if (body == std::string::npos) return -1;
  const std::string tag = dom.substr(body, dom.find('>', body) - body);
  const std::regex re(name + "=\"([0-9]+)\"");
  std::smatch m;
  if (!std::regex_search(tag, m, re)) return -1;
  return std::stol(m[1]);
}

std::size_t Count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

/// Width, height and number of distinct colours of a PNG (0, 0, 0 if unreadable).
struct PngInfo {
  int width = 0, height = 0;
  std::size_t colours = 0;
  bool dark_header = false;
};

PngInfo InspectPng(const fs::path& file) {
  PngInfo info;
  int channels = 0;
  unsigned char* px = stbi_load(file.c_str(), &info.width, &info.height, &channels, 3);
  if (!px) return {};
  std::set<unsigned> colours;
  for (long i = 0; i < static_cast<long>(info.width) * info.height; i += 7) {
    colours.insert((px[3 * i] << 16) | (px[3 * i + 1] << 8) | px[3 * i + 2]);
  }
  info.colours = colours.size();
  const unsigned char* p = px + 3 * (10 * info.width + 10);  // pixel (10, 10): the header band
  info.dark_header = p[0] < 80 && p[1] < 80 && p[2] < 100;
  stbi_image_free(px);
  return info;
}

}  // namespace

TEST_CASE("the report renders in headless Chromium with every image loaded", "[browser]") {
  if (!fs::exists(kChromium)) {
    WARN("SKIPPED: " << kChromium
                     << " is not installed (scripts/install-deps.sh installs Debian's chromium)");
    return;
  }
  const fs::path work = fs::path(FASP_REPORTS_TEST_OUTPUT_DIR) / "browser";
  fs::create_directories(work);
  const fs::path report = work / "report";
  fs::remove_all(report);
  WriteFixture(report);
  fasp::reports::BuildReport(report, report, {});
  const fs::path page = report / "index.html";
  const std::string html = ReadFile(page);
  const std::size_t imgs = Count(html, "<img ");
  const std::size_t tables = Count(html, "<table");
  REQUIRE(imgs == 3);  // two figures and the first frame of one sequence
  REQUIRE(tables >= 10);

  SECTION("wide screen") {
    const fs::path png = work / "screenshot-wide.png";
    const BrowserRun r = OpenInChromium(page, "1280,2000", work, "wide", png);
    INFO("chromium exit " << r.exit_code << ", log:\n" << r.log);
    REQUIRE(r.exit_code == 0);
    REQUIRE_FALSE(r.dom.empty());
    CHECK(BodyAttribute(r.dom, "data-img-total") == static_cast<long>(imgs));
    CHECK(BodyAttribute(r.dom, "data-img-ok") == static_cast<long>(imgs));
    CHECK(BodyAttribute(r.dom, "data-img-failed") == 0);
    CHECK(Count(r.dom, "<table") == tables);
    CHECK(Count(r.dom, "class=\"compare\"") == 3);
    CHECK(r.dom.find("class=\"verdict\"") != std::string::npos);
    CHECK(r.dom.find("data-ready=\"true\"") != std::string::npos);  // the frame viewer's script ran
    CHECK(r.dom.find("class=\"img-status bad\"") == std::string::npos);
    // At 1,280 px every table is in its own scroll box and fits it: no column is cut off
    // (the report's script compares each box's scrollWidth with its clientWidth).
    CHECK(BodyAttribute(r.dom, "data-tables") == static_cast<long>(tables));
    CHECK(BodyAttribute(r.dom, "data-tables-unboxed") == 0);
    CHECK(BodyAttribute(r.dom, "data-tables-overflowing") == 0);
    CHECK(Count(r.dom, "class=\"scroll-hint\"") == 0);
    CHECK(BodyAttribute(r.dom, "data-page-width") == BodyAttribute(r.dom, "data-viewport-width"));
    const PngInfo shot = InspectPng(png);
    CHECK(shot.width == 1280);
    CHECK(shot.height == 2000);
    CHECK(shot.colours > 100);
    CHECK(shot.dark_header);
    WARN("screenshot: " << png.string());
  }

  SECTION("narrow (phone-like) window: no sideways scrolling; the viewer script works") {
    // Headless Chromium does not make windows narrower than 500 px (viewport 485 px with
    // the scrollbar); that is still below the stylesheet's 640 px phone breakpoint.
    // The page is opened with a deep link to frame 4 of the first viewer: the script must
    // swap the image source and update the position text.
    const fs::path png = work / "screenshot-narrow.png";
    const BrowserRun r = OpenInChromium(page.string() + "#frames-1@4", "500,1600", work, "narrow", png);
    INFO("chromium exit " << r.exit_code << ", log:\n" << r.log);
    REQUIRE(r.exit_code == 0);
    CHECK(BodyAttribute(r.dom, "data-img-ok") == static_cast<long>(imgs));
    const long page_width = BodyAttribute(r.dom, "data-page-width");
    const long viewport = BodyAttribute(r.dom, "data-viewport-width");
    CHECK(viewport > 300);
    CHECK(viewport <= 500);
    CHECK(page_width == viewport);
    // The wide tables scroll inside their boxes, each marked and announced by a line above.
    CHECK(BodyAttribute(r.dom, "data-tables-unboxed") == 0);
    const long overflowing = BodyAttribute(r.dom, "data-tables-overflowing");
    CHECK(overflowing > 0);
    CHECK(static_cast<long>(Count(r.dom, "class=\"scroll-hint\"")) == overflowing);
    CHECK(static_cast<long>(Count(r.dom, "class=\"scroll overflows\"")) == overflowing);
    CHECK(InspectPng(png).width == 500);
    CHECK(r.dom.find("src=\"frames/aeb_hit/frame_00004.png\"") != std::string::npos);
    CHECK(r.dom.find("src=\"frames/aeb_hit/frame_00000.png\"") == std::string::npos);
    CHECK(r.dom.find("frame 5 / 6") != std::string::npos);
  }

  SECTION("a missing figure is detected and shown") {
    fs::remove(report / "figures" / "fig4_acc_run.png");
    const BrowserRun r = OpenInChromium(page, "1280,2000", work, "broken", "");
    INFO("chromium exit " << r.exit_code << ", log:\n" << r.log);
    REQUIRE(r.exit_code == 0);
    CHECK(BodyAttribute(r.dom, "data-img-total") == static_cast<long>(imgs));
    CHECK(BodyAttribute(r.dom, "data-img-ok") == static_cast<long>(imgs) - 1);
    CHECK(BodyAttribute(r.dom, "data-img-failed") == 1);
    CHECK(r.dom.find("class=\"img-status bad\"") != std::string::npos);
    CHECK(r.dom.find("figures/fig4_acc_run.png") != std::string::npos);
  }
}
