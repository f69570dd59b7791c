// Off-screen rendering end to end (render/renderer.h, figure.h, image.h): PNG size and
// content, data→pixel mapping checked on rendered pixels, determinism, validation.
#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <thread>
#include <vector>

#include <GL/gl.h>
#include <backends/imgui_impl_opengl2.h>
#include <catch2/catch.hpp>
#include <imgui.h>
#include <unistd.h>

#include "render/color.h"
#include "render/figure.h"
#include "render/fonts_internal.h"
#include "render/image.h"
#include "render/painter_internal.h"

using namespace fasp::render;

namespace {

// One renderer per test thread (OSMesa contexts are per thread).
Renderer& TestRenderer() {
  thread_local Renderer r;
  return r;
}

int ColorDistance(const std::uint8_t* p, Color c) {
  return std::abs(p[0] - c.r) + std::abs(p[1] - c.g) + std::abs(p[2] - c.b);
}

bool IsWhite(const std::uint8_t* p) {
  return p[0] > 250 && p[1] > 250 && p[2] > 250;
}

// A figure with a bit of everything, built the same way every time.
Figure DemoFigure(int supersample) {
  FigureOptions o;
  o.supersample = supersample;
  Figure f(640, 400, o);
  f.SetTitle("Determinism check");
  auto ax = f.Subplots(2, 1);
  std::vector<double> x, y, lo, hi;
  for (int i = 0; i <= 500; ++i) {
    x.push_back(0.02 * i);
    y.push_back(std::sin(0.02 * i));
    lo.push_back(y.back() - 0.2);
    hi.push_back(y.back() + 0.2);
  }
  ax[0]->Band(x, lo, hi, FillStyle{.label = "band"});
  ax[0]->Line(x, y, LineStyle{.label = "sin"});
  ax[0]->Line(x, hi, LineStyle{.color = palette::kRed, .dash = Dash::kDashed, .label = "upper"});
  ax[0]->SetYLabel("y [m]").SetPanelLabel("(a)").Legend();
  const double px[] = {1.0, 2.0, 3.0}, py[] = {0.5, 0.1, -0.4};
  ax[1]->Scatter(px, py, MarkerStyle{.shape = MarkerShape::kSquare, .label = "points"});
  ax[1]->Arrow(4.0, 0.0, 6.0, 0.5, ArrowStyle{.label = "arrow"});
  ax[1]->Text(8.0, 0.0, "μ = 0.3 ± 0.1", TextStyle{.h_align = HAlign::kCenter});
  ax[1]->Rect(7.0, -0.8, 9.0, -0.5, ShapeStyle{.fill = palette::kOrange});
  ax[1]->SetXLabel("time t [s]").SetYLabel("v [m/s]").Legend(LegendOptions{.corner = Corner::kLowerLeft});
  return f;
}

}  // namespace

TEST_CASE("a rendered PNG decodes to the requested size and is not blank") {
  for (int ss : {1, 2}) {
    Figure f = DemoFigure(ss);
    const Image img = TestRenderer().Render(f);
    const std::vector<std::uint8_t> png = EncodePng(img);
    REQUIRE(png.size() > 8);
    CHECK(png[1] == 'P');
    CHECK(png[2] == 'N');
    CHECK(png[3] == 'G');
    const Image back = DecodePng(png);
    CHECK(back.width == 640);
    CHECK(back.height == 400);
    CHECK(back.rgb == img.rgb);  // lossless round trip
    std::size_t ink = 0, blue = 0;
    for (int y = 0; y < back.height; ++y) {
      for (int x = 0; x < back.width; ++x) {
        const std::uint8_t* p = back.Pixel(x, y);
        if (!IsWhite(p)) ++ink;
        if (ColorDistance(p, palette::kBlue) < 30) ++blue;
      }
    }
    INFO("supersample " << ss << ": " << ink << " non-white, " << blue << " line-blue pixels");
    CHECK(ink > 10000);            // axes, text, data
    CHECK(ink < 640u * 400u / 2);  // still a white-background figure
    CHECK(blue > 300);             // the sine curve
  }
}

TEST_CASE("an axis range maps its ends to the plot box edges") {
  Figure f(500, 300);
  Axes& a = f.AddAxes(PixelRect{0, 0, 500, 300});
  a.SetXLimits(-2.0, 8.0).SetYLimits(10.0, 30.0).SetXLabel("x [m]").SetYLabel("y [m]");
  Axes& inv = f.AddAxes(PixelRect{0, 0, 500, 300});
  inv.SetXLimits(5.0, -5.0).SetYLimits(1.0, 0.0);
  f.Layout();
  const PixelRect b = a.plot_box();
  CHECK(b.x0 > 0.0f);
  CHECK(b.x1 < 500.0f);
  CHECK(b.y0 > 0.0f);
  CHECK(b.y1 < 300.0f);
  const PixelPoint lo = a.ToPixel(-2.0, 10.0), hi = a.ToPixel(8.0, 30.0), mid = a.ToPixel(3.0, 20.0);
  CHECK(lo.x == Approx(b.x0));
  CHECK(lo.y == Approx(b.y1));  // y grows upwards
  CHECK(hi.x == Approx(b.x1));
  CHECK(hi.y == Approx(b.y0));
  CHECK(mid.x == Approx(0.5f * (b.x0 + b.x1)));
  CHECK(mid.y == Approx(0.5f * (b.y0 + b.y1)));
  // Inverted limits flip the mapping.
  const PixelRect c = inv.plot_box();
  CHECK(inv.ToPixel(5.0, 1.0).x == Approx(c.x0));
  CHECK(inv.ToPixel(5.0, 1.0).y == Approx(c.y1));
  CHECK(inv.ToPixel(-5.0, 0.0).x == Approx(c.x1));
  CHECK(inv.ToPixel(-5.0, 0.0).y == Approx(c.y0));
}

TEST_CASE("a line drawn at known data points colours the expected pixels") {
  for (int ss : {1, 2}) {
    FigureOptions o;
    o.supersample = ss;
    Figure f(400, 300, o);
    Axes& a = f.AddAxes(PixelRect{0, 0, 400, 300});
    a.SetXLimits(0.0, 10.0).SetYLimits(0.0, 10.0).SetGrid(false, false);
    const double hx[] = {1.0, 9.0}, hy[] = {5.0, 5.0};
    const double vx[] = {2.0, 2.0}, vy[] = {1.0, 9.0};
    const double dx[] = {0.0, 10.0}, dy[] = {0.0, 10.0};
    a.Line(hx, hy, LineStyle{.color = palette::kRed, .width_px = 3.0f});
    a.Line(vx, vy, LineStyle{.color = palette::kGreen, .width_px = 3.0f});
    a.Line(dx, dy, LineStyle{.color = palette::kBlue, .width_px = 3.0f});
    const double sx[] = {8.0}, sy[] = {2.0};
    a.Scatter(sx, sy, MarkerStyle{.size_px = 10.0f, .color = palette::kPurple});
    const Image img = TestRenderer().Render(f);
    auto at = [&](double x, double y) {
      const PixelPoint p = a.ToPixel(x, y);
      return img.Pixel(static_cast<int>(std::floor(p.x)), static_cast<int>(std::floor(p.y)));
    };
    INFO("supersample " << ss);
    for (double x : {3.0, 4.0, 6.0, 7.0, 8.5}) {
      CHECK(ColorDistance(at(x, 5.0), palette::kRed) < 40);
      CHECK(IsWhite(at(x, 5.5)));  // ~14 px above the line
      CHECK(IsWhite(at(x, 4.5)));
    }
    for (double y : {1.5, 3.0, 7.0, 8.5}) {
      CHECK(ColorDistance(at(2.0, y), palette::kGreen) < 40);
      CHECK(IsWhite(at(2.5, y)));
    }
    for (double t : {1.0, 4.0, 6.5, 9.0}) CHECK(ColorDistance(at(t, t), palette::kBlue) < 40);
    CHECK(ColorDistance(at(8.0, 2.0), palette::kPurple) < 40);
    CHECK(IsWhite(at(8.0, 3.0)));
    // Nothing is drawn outside the data: the line ends at x = 9.
    CHECK(IsWhite(at(9.6, 5.0)));
  }
}

TEST_CASE("rendering the same figure twice gives identical bytes") {
  for (int ss : {1, 2}) {
    Figure f1 = DemoFigure(ss), f2 = DemoFigure(ss);
    const std::vector<std::uint8_t> a = EncodePng(TestRenderer().Render(f1));
    const std::vector<std::uint8_t> b = EncodePng(TestRenderer().Render(f2));
    CHECK(a == b);
    // The same figure object rendered again (layout is idempotent).
    const std::vector<std::uint8_t> c = EncodePng(TestRenderer().Render(f1));
    CHECK(a == c);
  }
}

TEST_CASE("renderers on different threads produce identical bytes") {
  // No ImGuiContext is involved, so threads do not share mutable ImGui state.
  std::vector<std::vector<std::uint8_t>> out(3);
  std::vector<std::thread> threads;
  for (int k = 0; k < 3; ++k) {
    threads.emplace_back([&out, k] {
      Renderer r;
      Figure f = DemoFigure(1);
      out[k] = EncodePng(r.Render(f));
    });
  }
  for (auto& t : threads) t.join();
  Figure f = DemoFigure(1);
  const std::vector<std::uint8_t> here = EncodePng(TestRenderer().Render(f));
  for (const auto& o : out) CHECK(o == here);
}

TEST_CASE("a renderer refuses to run on another thread") {
  Renderer& r = TestRenderer();
  bool threw = false;
  std::thread t([&] {
    Figure f(10, 10);
    try {
      r.Render(f);
    } catch (const std::logic_error&) {
      threw = true;
    }
  });
  t.join();
  CHECK(threw);
}

TEST_CASE("the legend goes to the corner with the least data") {
  Figure f(600, 400);
  Axes& a = f.AddAxes(PixelRect{0, 0, 600, 400});
  // Data fills the upper half only: the legend must go low.
  std::vector<double> x, y;
  for (int i = 0; i <= 200; ++i) {
    x.push_back(i * 0.05);
    y.push_back(8.0 + std::sin(i * 0.2));
  }
  a.Line(x, y, LineStyle{.label = "upper data"}).SetYLimits(0.0, 10.0).Legend();
  f.Layout();
  REQUIRE(a.legend_box().has_value());
  const PixelRect l = *a.legend_box();
  const PixelRect b = a.plot_box();
  CHECK(l.y0 > 0.5f * (b.y0 + b.y1));
  CHECK(l.x0 >= b.x0);
  CHECK(l.x1 <= b.x1);
  CHECK(l.y1 <= b.y1);
  // An explicit corner is honoured.
  a.Legend(LegendOptions{.corner = Corner::kUpperLeft});
  f.Layout();
  CHECK(a.legend_box()->x0 < 0.5f * (b.x0 + b.x1));
  CHECK(a.legend_box()->y1 < 0.5f * (b.y0 + b.y1));
}

TEST_CASE("subplot grids align their plot boxes") {
  Figure f(800, 600);
  auto ax = f.Subplots(2, 2);
  ax[0]->SetYLimits(0.0, 100000.0).SetYLabel("wide labels");
  ax[2]->SetYLimits(0.0, 1.0);
  ax[2]->SetXLabel("x");
  f.Layout();
  CHECK(ax[0]->plot_box().x0 == ax[2]->plot_box().x0);  // same column
  CHECK(ax[0]->plot_box().y0 == ax[1]->plot_box().y0);  // same row
  CHECK(ax[2]->plot_box().y1 == ax[3]->plot_box().y1);
  CHECK(ax[0]->plot_box().x1 < ax[1]->plot_box().x0);  // no overlap
  CHECK(ax[0]->plot_box().y1 < ax[2]->plot_box().y0);
}

TEST_CASE("equal aspect makes one data unit the same size on both axes") {
  Figure f(800, 300);
  Axes& a = f.AddAxes(PixelRect{0, 0, 800, 300});
  a.SetXLimits(0.0, 10.0).SetYLimits(-1.0, 1.0).SetEqualAspect(true);
  f.Layout();
  const PixelPoint o = a.ToPixel(0.0, 0.0), ux = a.ToPixel(1.0, 0.0), uy = a.ToPixel(0.0, 1.0);
  CHECK(ux.x - o.x == Approx(o.y - uy.y).epsilon(1e-4));
  // Both requested ranges stay visible.
  CHECK(a.x_limits().lo <= 0.0);
  CHECK(a.x_limits().hi >= 10.0);
  CHECK(a.y_limits().lo <= -1.0);
  CHECK(a.y_limits().hi >= 1.0);
}

TEST_CASE("PNG files are written atomically and read back") {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("fasp_render_test_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::create_directories(dir);
  Figure f = DemoFigure(1);
  const auto path = dir / "demo.png";
  TestRenderer().RenderToFile(f, path);
  const Image back = ReadPng(path);
  CHECK(back.width == 640);
  CHECK(back.height == 400);
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++files;
    CHECK(e.path().filename() == "demo.png");  // no temporary left behind
  }
  CHECK(files == 1);
  CHECK_THROWS_AS(WritePng(dir / "missing" / "x.png", back), std::runtime_error);
  CHECK_THROWS_AS(ReadPng(dir / "nope.png"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST_CASE("misuse of the plotting API throws with the offending value") {
  CHECK_THROWS_AS(Figure(0, 100), std::invalid_argument);
  CHECK_THROWS_AS(Figure(100, 100, FigureOptions{.supersample = 3}), std::invalid_argument);
  Figure f(100, 100);
  Axes& a = f.AddAxes(PixelRect{0, 0, 100, 100});
  CHECK_THROWS_AS(a.SetXLimits(1.0, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(a.SetYLimits(0.0, NAN), std::invalid_argument);
  const double x[] = {1.0, 2.0}, y[] = {1.0};
  CHECK_THROWS_AS(a.Line(x, y), std::invalid_argument);
  CHECK_THROWS_AS(a.Bars(x, x), std::invalid_argument);  // edges must be heights + 1
  CHECK_THROWS_AS(a.Polygon(x, x), std::invalid_argument);
  CHECK_THROWS_AS(f.Subplots(0, 1), std::invalid_argument);
  CHECK_THROWS_AS(f.Subplots(2, 1, GridSpec{.height_ratios = {1.0f}}), std::invalid_argument);
  CHECK_THROWS_AS(EncodePng(Image{}), std::invalid_argument);
  try {
    a.SetXLimits(2.0, 2.0);
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("2.0") != std::string::npos);
  }
}

TEST_CASE("the friction colour map is monotone in lightness and clamps") {
  auto lum = [](Color c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; };
  double prev = 1e9;
  for (double mu = kFrictionColorMin; mu <= kFrictionColorMax + 1e-9; mu += 0.05) {
    const double l = lum(FrictionColor(mu));
    CHECK(l < prev);
    prev = l;
  }
  CHECK(FrictionColor(-1.0) == FrictionColor(kFrictionColorMin));
  CHECK(FrictionColor(5.0) == FrictionColor(kFrictionColorMax));
  CHECK(Colormap::Viridis().At(0.0) == Color::Hex(0x440154));
  CHECK(Colormap::Viridis().At(1.0) == Color::Hex(0xFDE725));
  CHECK_THROWS_AS(Colormap({palette::kBlue}), std::invalid_argument);
}

TEST_CASE("a dense polyline is drawn along its whole length (path simplification keeps its shape)") {
  Figure f(600, 300);
  Axes& a = f.AddAxes(PixelRect{0, 0, 600, 300});
  a.SetXLimits(0.0, 1.0).SetYLimits(-1.2, 1.2).SetGrid(false, false);
  std::vector<double> x, y;
  for (int i = 0; i <= 20000; ++i) {
    x.push_back(i / 20000.0);
    y.push_back(std::sin(6.0 * M_PI * x.back()));
  }
  a.Line(x, y, LineStyle{.color = palette::kRed, .width_px = 2.0f});
  const Image img = TestRenderer().Render(f);
  const PixelRect b = a.plot_box();
  int misses = 0;
  for (int col = static_cast<int>(b.x0) + 2; col < static_cast<int>(b.x1) - 2; ++col) {
    const double xd = (col + 0.5 - b.x0) / (b.x1 - b.x0);
    const float yc = a.ToPixel(xd, std::sin(6.0 * M_PI * xd)).y;
    // Some pixel within ±2 px of the true curve in this column is red.
    bool hit = false;
    for (int dy = -2; dy <= 2 && !hit; ++dy) {
      const int row = static_cast<int>(std::floor(yc)) + dy;
      if (row >= 0 && row < img.height) hit = ColorDistance(img.Pixel(col, row), palette::kRed) < 60;
    }
    if (!hit) ++misses;
  }
  CHECK(misses == 0);
}

TEST_CASE("the image equals glReadPixels of the framebuffer") {
  // Render() converts the OSMesa colour buffer directly; the GL read-back must agree.
  Figure f = DemoFigure(1);
  const Image img = TestRenderer().Render(f);  // leaves its context current on this thread
  std::vector<std::uint8_t> gl(img.rgb.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, img.width, img.height, GL_RGB, GL_UNSIGNED_BYTE, gl.data());
  REQUIRE(glGetError() == GL_NO_ERROR);
  const std::size_t row = static_cast<std::size_t>(img.width) * 3;
  bool same = true;
  for (int y = 0; y < img.height && same; ++y) {  // GL rows are bottom-up
    same = std::equal(gl.begin() + row * (img.height - 1 - y), gl.begin() + row * (img.height - y),
                      img.rgb.begin() + row * y);
  }
  CHECK(same);
}

TEST_CASE("drawing each command in its pass gives the pixels of drawing everything textured and blended") {
  // Renderer::Render samples the font atlas only for text and blends only geometry that is
  // not opaque (painter_internal.h, Pass). Reference: the same draw lists through ImGui's
  // OpenGL2 backend with every command textured (glyphs and the atlas' white pixel) and
  // blended, as before the passes; the colour buffers must be byte-identical.
  for (int ss : {1, 2}) {
    Figure f = DemoFigure(ss);
    f.Rect(PixelRect{20, 20, 200, 60}, palette::kRed.WithAlpha(0.5));  // translucent over the title
    f.Rect(PixelRect{300, 10, 340, 30}, palette::kGreen);              // opaque
    f.Text(320, 20, "H 8",
           TextStyle{.size_px = 18.0f,
                     .color = palette::kBlack,
                     .h_align = HAlign::kCenter,
                     .v_align = VAlign::kMiddle});  // text over an opaque fill
    TestRenderer().Render(f);  // leaves its context current, holding the supersampled frame
    const int w = f.width_px() * ss, h = f.height_px() * ss;
    std::vector<std::uint8_t> passes(static_cast<std::size_t>(w) * h * 4), reference(passes.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, passes.data());

    const ImTextureID atlas = fasp::render::internal::FontAtlas::Get().atlas().TexID;
    fasp::render::internal::DrawTarget target;
    target.set_texture(atlas);
    target.Begin(static_cast<float>(w), static_cast<float>(h));
    fasp::render::internal::Painter(target, static_cast<float>(ss)).Paint(f);
    ImDrawData* data = target.Finish();
    int opaque = 0, untextured = 0;
    for (int n = 0; n < data->CmdListsCount; ++n) {
      for (ImDrawCmd& cmd : data->CmdLists[n]->CmdBuffer) {
        opaque += cmd.TextureId == fasp::render::internal::kOpaquePassId;
        untextured += cmd.TextureId != atlas;
        cmd.TextureId = atlas;
      }
    }
    CHECK(opaque > 0);
    CHECK(untextured > opaque);
    glDisable(GL_SCISSOR_TEST);
    glClearColor(1.0f, 1.0f, 1.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL2_RenderDrawData(data);  // enables GL_BLEND and GL_TEXTURE_2D for all
    glFinish();
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, reference.data());
    REQUIRE(glGetError() == GL_NO_ERROR);
    std::size_t differing = 0;
    for (std::size_t i = 0; i < passes.size(); ++i) differing += passes[i] != reference[i];
    INFO("supersample " << ss);
    CHECK(differing == 0);
  }
}
