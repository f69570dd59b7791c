// Per-run video frames (see video_frames.h): frame k draws the scene (scene::FrameScene) of
// the run at simulated time k/fps —
// the road ahead coloured by true friction, ego (and lead) to scale with speed and force
// arrows, the friction envelopes and the bound m_lower (37) the MPC used, the current MPC
// prediction and its terminal (tail) bound (or, at an update without a plan, the legend says
// why), and live traces so far. Frames are independent,
// so they are rendered by `jobs` threads (one Renderer each) and are byte-identical for any
// job count.
#include "render/video_frames.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "render/async_png_writer.h"
#include "render/figure.h"
#include "render/renderer.h"
#include "render/scene_draw_internal.h"
#include "render/vehicle_shape.h"
#include "render/video_mp4.h"

namespace fasp::render {

namespace {

using internal::Draw;

constexpr double kKphPerMps = 3.6;

std::string FrameFmt(const char* fmt, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::vector<double> ToKph(const std::vector<double>& v) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] * kKphPerMps;
  return out;
}

/// Style and legend text of a friction band in the friction-ahead panel.
FillStyle FrictionBandStyle(const scene::Band& b) {
  switch (b.kind) {
    case scene::BandKind::kPosterior:
      return FillStyle{.color = palette::kBlue.WithAlpha(0.25),
                       .label = FrameFmt("posterior %.0f %%", 100.0 * b.level)};
    case scene::BandKind::kPosteriorBounds:
      return FillStyle{.color = palette::kBlue.WithAlpha(0.12),
                       .edge = palette::kBlue,
                       .label = FrameFmt("posterior bounds (risk %.0f %%)", 100.0 * b.level)};
    default:
      return FillStyle{.color = palette::kGrey.WithAlpha(0.40), .label = "envelopes"};
  }
}

}  // namespace

Figure FrameFigure(const scene::FrameScene& sc, const FrameOptions& o) {
  const bool aeb = sc.aeb;
  const float W = static_cast<float>(o.width_px), H = static_cast<float>(o.height_px);
  const float k = std::min(W / 1280.0f, H / 720.0f);  // layout scale relative to 1280×720
  FigureOptions fo;
  fo.theme = Theme::Screen().Scaled(k);
  Figure f(o.width_px, o.height_px, fo);

  // Header.
  const float header = std::round(34.0f * k);
  f.Rect(PixelRect{0, 0, W, header}, Color::Hex(0xEFF1F4));
  std::string h = FrameFmt("t = %.2f s", sc.time_s) + FrameFmt("    s = %.1f m", sc.ego.s_m) +
                  FrameFmt("    v = %.1f km/h", sc.ego.speed_mps * kKphPerMps) +
                  "    mode: " + (sc.mode.empty() ? std::string("—") : sc.mode) +
                  FrameFmt("    risk %.0f %%", 100.0 * sc.risk);
  if (!aeb && std::isfinite(sc.gap_m)) h += FrameFmt("    gap %.1f m", sc.gap_m);
  if (sc.abs_active) h += "    ABS";
  f.Text(12.0f * k, 0.5f * header, h,
         TextStyle{.size_px = 16.0f * k, .v_align = VAlign::kMiddle, .bold = true});
  const std::string right_text =
      std::string(aeb ? "AEB" : "ACC") + " · " + sc.scenario_name + FrameFmt(" · run %.0f", sc.run_index);
  f.Text(W - 12.0f * k, 0.5f * header, right_text,
         TextStyle{.size_px = 13.0f * k, .h_align = HAlign::kRight, .v_align = VAlign::kMiddle});
  const float right_w = MeasureText(right_text, 13.0f * k).x;

  // Colour key of the road (friction μ), in the header between the two texts: placed left
  // of the right-hand text with a gap wide enough for its "1.2" label.
  {
    const float kx1 = W - 12.0f * k - right_w - 40.0f * k, kx0 = kx1 - 180.0f * k;
    Axes& key = f.AddAxes(PixelRect{kx0, 0.25f * header, kx1, 0.75f * header});
    key.SetFrame(false)
        .SetGrid(false, false)
        .SetMargins(0.0, 0.0)
        .SetXLimits(kFrictionColorMin, kFrictionColorMax)
        .SetYLimits(0.0, 1.0);
    std::vector<double> edges;
    std::vector<Color> colors;
    for (int i = 0; i <= 44; ++i)
      edges.push_back(kFrictionColorMin + (kFrictionColorMax - kFrictionColorMin) * i / 44.0);
    for (int i = 0; i < 44; ++i) colors.push_back(FrictionColor(0.5 * (edges[i] + edges[i + 1])));
    key.ColorStrip(edges, colors, 0.0, 1.0);
    key.Rect(kFrictionColorMin, 0.0, kFrictionColorMax, 1.0,
             ShapeStyle{.fill = Color{0, 0, 0, 0}, .stroke = palette::kGrey, .stroke_width_px = 1.0f});
    key.SetClip(false);
    const TextStyle ks{.size_px = 12.0f * k, .v_align = VAlign::kMiddle};
    TextStyle left = ks, right = ks;
    left.h_align = HAlign::kRight;
    f.Text(kx0 - 5.0f * k, 0.5f * header, FrameFmt("road μ %.1f", kFrictionColorMin), left);
    f.Text(kx1 + 5.0f * k, 0.5f * header, FrameFmt("%.1f", kFrictionColorMax), right);
  }

  const double x0 = sc.road_x.min, x1 = sc.road_x.max;
  const VehicleShape ego{.body = palette::kBlue, .label = "ego"};
  const VehicleShape lead{.body = palette::kRed, .label = "lead"};

  // Road strip: true friction in cells, lanes, vehicles to scale, arrows.
  Axes& road = f.AddAxes(PixelRect{4.0f * k, header + 4.0f * k, W - 4.0f * k, header + 178.0f * k});
  {
    std::vector<Color> colors(sc.cell_mu.size());
    for (std::size_t i = 0; i < colors.size(); ++i) {
      colors[i] = std::isnan(sc.cell_mu[i]) ? palette::kGrey : FrictionColor(sc.cell_mu[i]);
    }
    road.SetXLimits(x0, x1).SetYLimits(-4.2, 4.2).SetGrid(false, false);
    road.ColorStrip(sc.cell_edges_m, colors, -3.6, 3.6);
    road.HLine(0.0, LineStyle{.color = palette::kWhite, .width_px = 2.0f * k, .dash = Dash::kDashed});
    road.HLine(-3.6, LineStyle{.color = palette::kAxis, .width_px = 2.0f * k});
    road.HLine(3.6, LineStyle{.color = palette::kAxis, .width_px = 2.0f * k});
    if (sc.stop_m) {
      road.VLine(
          *sc.stop_m,
          LineStyle{
              .color = palette::kRed, .width_px = 2.5f * k, .dash = Dash::kDashDot, .label = "stop point"});
    }
    if (sc.tail_from_m) {
      road.VLine(*sc.tail_from_m, LineStyle{.color = palette::kYellow,
                                            .width_px = 2.0f * k,
                                            .dash = Dash::kDashed,
                                            .label = "horizon end / tail"});
    }
    DrawVehicleTop(road, sc.ego.s_m, -1.8, ego);
    if (sc.lead) {
      // The lead's logged position is its rear bumper.
      DrawVehicleTop(road, sc.lead->s_m + lead.length_m, -1.8, lead);
      road.ArrowPx(sc.lead->s_m + lead.length_m, -1.8, static_cast<float>(sc.lead->speed_mps * 3.0 * k), 0.0f,
                   ArrowStyle{.color = palette::kDarkRed, .width_px = 3.0f * k});
    }
    road.ArrowPx(sc.ego.s_m, -1.8, static_cast<float>(sc.ego.speed_mps * 3.0 * k), 0.0f,
                 ArrowStyle{.color = palette::kDarkBlue,
                            .width_px = 3.0f * k,
                            .head_length_px = 10.0f * k,
                            .head_width_px = 8.0f * k,
                            .label = "velocity"});
    if (sc.ego.accel_mps2 < -0.05) {
      road.ArrowPx(sc.ego.s_m - ego.length_m, -1.8, static_cast<float>(sc.ego.accel_mps2 * 12.0 * k), 0.0f,
                   ArrowStyle{.color = palette::kOrange,
                              .width_px = 3.0f * k,
                              .head_length_px = 10.0f * k,
                              .head_width_px = 8.0f * k,
                              .label = "braking force"});
    }
    road.SetYTicks({}).ShowYTickLabels(false).SetXLabel("position s [m]");
    road.Legend(LegendOptions{.corner = Corner::kUpperRight, .columns = 4});
  }

  // Bottom row: friction ahead, speed over position with the MPC plan, acceleration.
  auto cells = f.Subplots(
      1, 3, GridSpec{.area = PixelRect{4.0f * k, header + 184.0f * k, W - 4.0f * k, H - 4.0f * k}});
  // Friction ahead: bands (envelopes, then any posterior), truth, bound used by the plan.
  {
    Axes& a = *cells[0];
    for (const scene::Band& b : sc.friction_bands) Draw(a, b, FrictionBandStyle(b));
    Draw(a, sc.truth, LineStyle{.color = palette::kBlack, .width_px = 1.5f * k, .label = "true μ"});
    if (sc.observations.size() > 0) {
      a.ErrorBars(sc.observations.x, sc.observations.lower, sc.observations.upper,
                  LineStyle{.color = palette::kGreen.WithAlpha(0.6), .width_px = 1.0f * k}, 2.0f * k);
      a.Scatter(sc.observations.x, sc.observations.y,
                MarkerStyle{.shape = MarkerShape::kCircle,
                            .size_px = 5.0f * k,
                            .color = palette::kGreen,
                            .label = "observations ± 2σ"});
    }
    if (!sc.plan_mu_lower.empty()) {
      Draw(a, sc.plan_mu_lower,
           LineStyle{.color = palette::kRed, .width_px = 2.0f * k, .label = "m_lower (plan)"});
    }
    a.VLine(sc.ego.s_m, LineStyle{.color = palette::kBlue, .width_px = 1.5f * k, .dash = Dash::kDotted});
    a.SetXLimits(x0, x1)
        .SetYLimits(sc.friction_y.min, sc.friction_y.max)
        .SetXLabel("position s [m]")
        .SetYLabel("friction μ [−]")
        .SetTitle("friction ahead");
    a.Legend(LegendOptions{.corner = Corner::kUpperRight});
  }
  // Speed over position: driven so far, the current MPC prediction, the tail bound.
  {
    Axes& a = *cells[1];
    a.Line(sc.speed_so_far.x, ToKph(sc.speed_so_far.y),
           LineStyle{.color = palette::kBlue, .label = "speed so far"});
    if (!aeb) {
      a.Line(sc.lead_speed_so_far.x, ToKph(sc.lead_speed_so_far.y),
             LineStyle{.color = palette::kRed, .width_px = 1.5f * k, .label = "lead"});
    }
    if (!sc.plan_speed.empty()) {
      a.Line(sc.plan_speed.x, ToKph(sc.plan_speed.y),
             LineStyle{.color = palette::kOrange, .width_px = 2.5f * k, .label = "MPC prediction"});
    }
    if (sc.tail_bound) {
      const double bx[] = {sc.tail_bound->first}, by[] = {sc.tail_bound->second * kKphPerMps};
      a.Scatter(bx, by,
                MarkerStyle{.shape = MarkerShape::kTriangle,
                            .size_px = 10.0f * k,
                            .color = palette::kRed,
                            .label = "tail bound (32)"});
    }
    // No plan at this update: the legend says why (entries without a swatch).
    for (const std::string& line : sc.no_plan_reason) {
      a.Line(std::span<const double>(), std::span<const double>(),
             LineStyle{.color = palette::kWhite.WithAlpha(0.0), .label = line});
    }
    if (sc.stop_m)
      a.VLine(*sc.stop_m, LineStyle{.color = palette::kRed, .width_px = 2.0f * k, .dash = Dash::kDashDot});
    a.SetXLimits(x0, x1)
        .SetYLimits(sc.speed_y.min * kKphPerMps, sc.speed_y.max * kKphPerMps)
        .SetXLabel("position s [m]")
        .SetYLabel("speed v [km/h]")
        .SetTitle("speed and MPC plan");
    a.Legend(LegendOptions{.corner = Corner::kLowerLeft});
  }
  // Acceleration over time so far.
  {
    Axes& a = *cells[2];
    Draw(a, sc.command,
         LineStyle{
             .color = palette::kPurple, .width_px = 1.5f * k, .dash = Dash::kDashed, .label = "command"});
    Draw(a, sc.accel, LineStyle{.color = palette::kBlue, .label = "actual"});
    a.SetXLimits(sc.time_x.min, sc.time_x.max)
        .SetYLimits(-10.0, 3.0)
        .SetXLabel("time t [s]")
        .SetYLabel("accel. a [m/s²]")
        .SetTitle("acceleration");
    a.Legend(LegendOptions{.corner = Corner::kLowerLeft});
  }
  return f;
}

int WriteRunFrames(const scene::FrameSource& frames, const std::filesystem::path& dir,
                   const FrameOptions& options) {
  if (options.width_px < 320 || options.width_px > 3840 || options.height_px < 180 ||
      options.height_px > 2160) {
    throw std::invalid_argument("FrameOptions: size " + std::to_string(options.width_px) + "x" +
                                std::to_string(options.height_px) + " outside 320x180 .. 3840x2160");
  }
  if (!(options.fps > 0.0) || options.fps > 240.0) {
    throw std::invalid_argument("FrameOptions.fps = " + std::to_string(options.fps) + "; allowed (0, 240]");
  }
  if (!options.png && options.video.empty())
    throw std::invalid_argument("FrameOptions: neither png nor video");
  if (options.png) std::filesystem::create_directories(dir);  // throws filesystem_error naming the path
  const double t_end = frames.end_time_s();
  const int count = static_cast<int>(std::floor(t_end * options.fps + 1e-9)) + 1;
  int jobs =
      options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = std::min(jobs, count);
  // The video takes the frames in order: a frame that finishes early waits in `pending`
  // (at most one per worker, since workers take frames in order) until its turn.
  std::unique_ptr<Mp4Writer> video;
  if (!options.video.empty()) {
    video = std::make_unique<Mp4Writer>(options.video, options.width_px, options.height_px,
                                        Mp4Options{.fps = options.fps});
  }
  std::mutex video_mutex;
  std::map<int, Image> pending;
  int next_video = 0;
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    try {
      Renderer renderer;                           // one OSMesa context per thread
      AsyncPngWriter writer(options.png_options);  // encodes frame i while this thread renders the next one
      for (int i = next++; i < count; i = next++) {
        Figure f = FrameFigure(frames.At(i / options.fps), options);
        Image img = renderer.Render(f);
        if (video) {
          std::lock_guard<std::mutex> lock(video_mutex);
          pending.emplace(i, options.png ? img : std::move(img));
          for (auto it = pending.find(next_video); it != pending.end(); it = pending.find(next_video)) {
            video->Write(it->second);
            pending.erase(it);
            ++next_video;
          }
        }
        if (options.png) {
          char name[32];
          std::snprintf(name, sizeof name, "frame_%05d.png", i);
          writer.Submit(dir / name, std::move(img));
        }
      }
      writer.Finish();
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = count;  // stop the others
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);  // ~Mp4Writer removes an unfinished video
  if (video) video->Finish();
  return count;
}

}  // namespace fasp::render
