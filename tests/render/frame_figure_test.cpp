// A video frame drawn from a hand-written scene (render/video_frames.h FrameFigure; no sim,
// no gp): the ego is drawn where its pose says, and a second friction band (a posterior, as a
// friction estimator would add) appears in the friction-ahead panel without other changes.
#include <cmath>
#include <cstdlib>

#include <catch2/catch.hpp>

#include "render/color.h"
#include "render/renderer.h"
#include "render/video_frames.h"

using namespace fasp;

namespace {

scene::FrameScene SyntheticScene() {
  scene::FrameScene f;
  f.aeb = true;
  f.time_s = 1.5;
  f.mode = "tail";
  f.risk = 0.1;
  f.scenario_name = "synthetic";
  f.ego = {60.0, 15.0, -3.0};
  f.road_x = {40.0, 160.0};
  for (int i = 0; i <= 240; ++i) f.cell_edges_m.push_back(40.0 + 0.5 * i);
  for (int i = 0; i < 240; ++i) f.cell_mu.push_back(i < 120 ? 0.8 : 0.3);
  f.stop_m = 100.0;
  scene::Band env;
  for (int i = 0; i <= 60; ++i) {
    env.x.push_back(40.0 + 2.0 * i);
    env.lower.push_back(0.2);
    env.upper.push_back(0.9);
  }
  f.friction_bands.push_back(env);
  f.truth = {env.x, std::vector<double>(env.x.size(), 0.5)};
  f.friction_y = {0.0, 1.1};
  f.speed_so_far = {{0.0, 60.0}, {16.0, 15.0}};
  f.speed_y = {0.0, 18.0};
  f.accel = {{0.0, 1.5}, {0.0, -3.0}};
  f.command = {{0.0, 1.5}, {0.0, -3.5}};
  f.time_x = {0.0, 5.0};
  return f;
}

bool Near(const std::uint8_t* px, render::Color c, int tol) {
  return std::abs(px[0] - c.r) <= tol && std::abs(px[1] - c.g) <= tol && std::abs(px[2] - c.b) <= tol;
}

}  // namespace

TEST_CASE("a frame draws the ego at its pose and a second friction band only in the friction panel") {
  render::Renderer renderer;
  const render::FrameOptions o;
  scene::FrameScene sc = SyntheticScene();
  render::Figure f1 = render::FrameFigure(sc, o);
  const render::Image a = renderer.Render(f1);
  REQUIRE(a.width == 1280);
  REQUIRE(a.height == 720);
  // Axes: 0 colour key, 1 road, 2 friction ahead, 3 speed, 4 acceleration. The ego's body
  // (top view, front bumper at s = 60 m) covers the point 1.5 m behind its front.
  render::Axes& road = f1.axes(1);
  const render::PixelPoint body = road.ToPixel(sc.ego.s_m - 1.5, -1.8);
  CHECK(Near(a.Pixel(static_cast<int>(body.x), static_cast<int>(body.y)), render::palette::kBlue, 40));
  // 3 m ahead of the front bumper is road, not vehicle.
  const render::PixelPoint ahead = road.ToPixel(sc.ego.s_m + 3.0, -1.8);
  CHECK_FALSE(
      Near(a.Pixel(static_cast<int>(ahead.x), static_cast<int>(ahead.y)), render::palette::kBlue, 40));

  // Add a posterior band (95 %) between 0.4 and 0.6 over 80 .. 140 m.
  scene::Band post;
  post.kind = scene::BandKind::kPosterior;
  post.level = 0.95;
  for (int i = 0; i <= 30; ++i) {
    post.x.push_back(80.0 + 2.0 * i);
    post.lower.push_back(0.4);
    post.upper.push_back(0.6);
  }
  sc.friction_bands.push_back(post);
  render::Figure f2 = render::FrameFigure(sc, o);
  const render::Image b = renderer.Render(f2);
  const render::PixelRect fr = f2.axes(2).plot_box();
  std::size_t inside = 0, outside = 0;
  for (int y = 0; y < b.height; ++y) {
    for (int x = 0; x < b.width; ++x) {
      const std::uint8_t* pa = a.Pixel(x, y);
      const std::uint8_t* pb = b.Pixel(x, y);
      if (pa[0] == pb[0] && pa[1] == pb[1] && pa[2] == pb[2]) continue;
      // The friction panel's box, its legend included.
      const bool in = x >= fr.x0 - 1 && x <= fr.x1 + 1 && y >= fr.y0 - 1 && y <= fr.y1 + 1;
      (in ? inside : outside) += 1;
    }
  }
  CHECK(inside > 1000);  // 60 m × 0.2 of a ~400 × 400 px panel, at alpha 0.25
  CHECK(outside == 0);
  // The band's centre is bluer than before.
  const render::PixelPoint c = f2.axes(2).ToPixel(110.0, 0.45);
  const std::uint8_t* before = a.Pixel(static_cast<int>(c.x), static_cast<int>(c.y));
  const std::uint8_t* after = b.Pixel(static_cast<int>(c.x), static_cast<int>(c.y));
  CHECK(after[2] - after[0] > before[2] - before[0] + 20);
}

TEST_CASE("a frame without a plan draws the tail bound and the reason in the speed panel only") {
  render::Renderer renderer;
  const render::FrameOptions o;
  scene::FrameScene sc = SyntheticScene();
  render::Figure f1 = render::FrameFigure(sc, o);
  const render::Image a = renderer.Render(f1);
  // The same update, now with a tail bound at the horizon end and no plan (a fallback).
  sc.tail_from_m = 70.0;
  sc.tail_bound = std::make_pair(70.0, 12.0);
  sc.no_plan_reason = {"no MPC plan: infeasible", "→ full-braking fallback"};
  render::Figure f2 = render::FrameFigure(sc, o);
  const render::Image b = renderer.Render(f2);
  const render::PixelRect road = f2.axes(1).plot_box();
  const render::PixelRect speed = f2.axes(3).plot_box();
  std::size_t in_speed = 0, in_road = 0, elsewhere = 0;
  for (int y = 0; y < b.height; ++y) {
    for (int x = 0; x < b.width; ++x) {
      const std::uint8_t* pa = a.Pixel(x, y);
      const std::uint8_t* pb = b.Pixel(x, y);
      if (pa[0] == pb[0] && pa[1] == pb[1] && pa[2] == pb[2]) continue;
      auto inside = [&](const render::PixelRect& r) {
        return x >= r.x0 - 1 && x <= r.x1 + 1 && y >= r.y0 - 1 && y <= r.y1 + 1;
      };
      (inside(speed) ? in_speed : inside(road) ? in_road : elsewhere) += 1;
    }
  }
  CHECK(in_speed > 500);  // the marker and two legend lines of text
  CHECK(in_road > 0);     // the horizon-end line and its legend entry
  CHECK(elsewhere == 0);
  // The tail-bound marker is drawn at (70 m, 12 m/s) in red.
  const render::PixelPoint m = f2.axes(3).ToPixel(70.0, 12.0 * 3.6);
  CHECK(Near(b.Pixel(static_cast<int>(m.x), static_cast<int>(m.y)), render::palette::kRed, 60));
}
