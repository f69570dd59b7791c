// Per-run video frames (see video_frames.h): frame k shows the run at simulated time k/fps —
// the road ahead coloured by true friction, ego (and lead) to scale with speed and force
// arrows, the friction envelopes and the bound m_lower (37) the MPC used, the current MPC
// prediction and its terminal (tail) bound, and live traces so far. Frames are independent,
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
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "render/async_png_writer.h"
#include "render/figure.h"
#include "render/renderer.h"
#include "render/video_mp4.h"
#include "render/vehicle_shape.h"

namespace fasp::render {

namespace {

constexpr double kKph = 3.6;
// Road window around the ego [m] (assumption: 20 m behind, 100 m ahead covers the MPC
// horizon, the tail and a stop point at AEB distances).
constexpr double kBehind_m = 20.0, kAhead_m = 100.0;
// At most this many points per live trace (older samples are strided; simplification in
// the painter makes the rest free).
constexpr std::size_t kMaxTracePoints = 3000;

std::string Fmt(const char* fmt, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::size_t SampleAt(const sim::RunLog& log, double t_s) {
  auto it = std::upper_bound(log.samples.begin(), log.samples.end(), t_s,
                             [](double t, const sim::PlantSample& p) { return t < p.time_s; });
  return it == log.samples.begin() ? 0 : static_cast<std::size_t>(it - log.samples.begin() - 1);
}

const sim::ControlRecord* ControlAt(const sim::RunLog& log, double t_s) {
  auto it = std::upper_bound(log.controls.begin(), log.controls.end(), t_s,
                             [](double t, const sim::ControlRecord& c) { return t < c.time_s; });
  return it == log.controls.begin() ? nullptr : &*(it - 1);
}

Figure BuildFrame(const sim::RunLog& log, const sim::Scenario& sc, const FrameOptions& o, double t_s) {
  const bool aeb = sc.mode == sim::Mode::kAeb;
  const std::size_t si = SampleAt(log, t_s);
  const sim::PlantSample& p = log.samples[si];
  const sim::ControlRecord* c = ControlAt(log, t_s);
  const float W = static_cast<float>(o.width_px), H = static_cast<float>(o.height_px);
  const float k = std::min(W / 1280.0f, H / 720.0f);  // layout scale relative to 1280×720
  FigureOptions fo;
  fo.theme = Theme::Screen().Scaled(k);
  Figure f(o.width_px, o.height_px, fo);
  const Theme& th = f.theme();

  // Header.
  const float header = std::round(34.0f * k);
  f.Rect(PixelRect{0, 0, W, header}, Color::Hex(0xEFF1F4));
  std::string h = Fmt("t = %.2f s", p.time_s) + Fmt("    s = %.1f m", p.position_m) +
                  Fmt("    v = %.1f km/h", p.speed_mps * kKph) + "    mode: " + (c ? c->mode : std::string("—")) +
                  Fmt("    risk %.0f %%", 100.0 * sc.controller.risk);
  if (!aeb && std::isfinite(p.gap_m)) h += Fmt("    gap %.1f m", p.gap_m);
  if (p.abs_active) h += "    ABS";
  f.Text(12.0f * k, 0.5f * header, h, TextStyle{.size_px = 16.0f * k, .v_align = VAlign::kMiddle, .bold = true});
  const std::string right_text =
      std::string(aeb ? "AEB" : "ACC") + " · " + log.scenario_name + Fmt(" · run %.0f", log.run_index);
  f.Text(W - 12.0f * k, 0.5f * header, right_text,
         TextStyle{.size_px = 13.0f * k, .h_align = HAlign::kRight, .v_align = VAlign::kMiddle});
  const float right_w = MeasureText(right_text, 13.0f * k).x;

  // Colour key of the road (friction μ), in the header between the two texts: placed left
  // of the right-hand text with a gap wide enough for its "1.2" label.
  {
    const float kx1 = W - 12.0f * k - right_w - 40.0f * k, kx0 = kx1 - 180.0f * k;
    Axes& key = f.AddAxes(PixelRect{kx0, 0.25f * header, kx1, 0.75f * header});
    key.SetFrame(false).SetGrid(false, false).SetMargins(0.0, 0.0).SetXLimits(kFrictionColorMin, kFrictionColorMax).SetYLimits(0.0, 1.0);
    std::vector<double> edges;
    std::vector<Color> colors;
    for (int i = 0; i <= 44; ++i) edges.push_back(kFrictionColorMin + (kFrictionColorMax - kFrictionColorMin) * i / 44.0);
    for (int i = 0; i < 44; ++i) colors.push_back(FrictionColor(0.5 * (edges[i] + edges[i + 1])));
    key.ColorStrip(edges, colors, 0.0, 1.0);
    key.Rect(kFrictionColorMin, 0.0, kFrictionColorMax, 1.0,
             ShapeStyle{.fill = Color{0, 0, 0, 0}, .stroke = palette::kGrey, .stroke_width_px = 1.0f});
    key.SetClip(false);
    const TextStyle ks{.size_px = 12.0f * k, .v_align = VAlign::kMiddle};
    TextStyle left = ks, right = ks;
    left.h_align = HAlign::kRight;
    f.Text(kx0 - 5.0f * k, 0.5f * header, Fmt("road μ %.1f", kFrictionColorMin), left);
    f.Text(kx1 + 5.0f * k, 0.5f * header, Fmt("%.1f", kFrictionColorMax), right);
  }

  const double x0 = p.position_m - kBehind_m, x1 = p.position_m + kAhead_m;
  const VehicleShape ego{.body = palette::kBlue, .label = "ego"};
  const VehicleShape lead{.body = palette::kRed, .label = "lead"};

  // Road strip: true friction in 0.5 m cells, lanes, vehicles to scale, arrows.
  Axes& road = f.AddAxes(PixelRect{4.0f * k, header + 4.0f * k, W - 4.0f * k, header + 178.0f * k});
  {
    const int n = static_cast<int>((x1 - x0) / 0.5);
    std::vector<double> edges(n + 1);
    std::vector<Color> colors(n);
    for (int i = 0; i <= n; ++i) edges[i] = x0 + 0.5 * i;
    for (int i = 0; i < n; ++i) {
      colors[i] = log.true_friction.mu.empty() ? palette::kGrey : FrictionColor(log.true_friction.At(edges[i] + 0.25));
    }
    road.SetXLimits(x0, x1).SetYLimits(-4.2, 4.2).SetGrid(false, false);
    road.ColorStrip(edges, colors, -3.6, 3.6);
    road.HLine(0.0, LineStyle{.color = palette::kWhite, .width_px = 2.0f * k, .dash = Dash::kDashed});
    road.HLine(-3.6, LineStyle{.color = palette::kAxis, .width_px = 2.0f * k});
    road.HLine(3.6, LineStyle{.color = palette::kAxis, .width_px = 2.0f * k});
    if (aeb) {
      road.VLine(sc.aeb.stop_at_m, LineStyle{.color = palette::kRed, .width_px = 2.5f * k, .dash = Dash::kDashDot, .label = "stop point"});
    }
    if (c && c->has_tail) {
      road.VLine(c->tail_from_m, LineStyle{.color = palette::kYellow, .width_px = 2.0f * k, .dash = Dash::kDashed, .label = "horizon end / tail"});
    }
    DrawVehicleTop(road, p.position_m, -1.8, ego);
    if (!aeb && std::isfinite(p.lead_position_m)) {
      DrawVehicleTop(road, p.lead_position_m + lead.length_m, -1.8, lead);
      road.ArrowPx(p.lead_position_m + lead.length_m, -1.8, static_cast<float>(p.lead_speed_mps * 3.0 * k), 0.0f,
                   ArrowStyle{.color = palette::kDarkRed, .width_px = 3.0f * k});
    }
    road.ArrowPx(p.position_m, -1.8, static_cast<float>(p.speed_mps * 3.0 * k), 0.0f,
                 ArrowStyle{.color = palette::kDarkBlue, .width_px = 3.0f * k, .head_length_px = 10.0f * k, .head_width_px = 8.0f * k, .label = "velocity"});
    if (p.accel_mps2 < -0.05) {
      road.ArrowPx(p.position_m - ego.length_m, -1.8, static_cast<float>(p.accel_mps2 * 12.0 * k), 0.0f,
                   ArrowStyle{.color = palette::kOrange, .width_px = 3.0f * k, .head_length_px = 10.0f * k, .head_width_px = 8.0f * k, .label = "braking force"});
    }
    road.SetYTicks({}).ShowYTickLabels(false).SetXLabel("position s [m]");
    road.Legend(LegendOptions{.corner = Corner::kUpperRight, .columns = 4});
  }

  // Bottom row: friction ahead, speed over position with the MPC plan, acceleration.
  auto cells = f.Subplots(1, 3, GridSpec{.area = PixelRect{4.0f * k, header + 184.0f * k, W - 4.0f * k, H - 4.0f * k}});
  // Friction ahead: envelopes, truth, bound used by the current plan.
  {
    Axes& a = *cells[0];
    std::vector<double> s, lo, hi, tr;
    for (int i = 0; i <= 240; ++i) {
      const double x = x0 + (x1 - x0) * i / 240.0;
      s.push_back(x);
      lo.push_back(sc.friction.envelope.Lower(x));
      hi.push_back(sc.friction.envelope.Upper(x));
      tr.push_back(log.true_friction.mu.empty() ? NAN : log.true_friction.At(x));
    }
    a.Band(s, lo, hi, FillStyle{.color = palette::kGrey.WithAlpha(0.40), .label = "envelopes"});
    a.Line(s, tr, LineStyle{.color = palette::kBlack, .width_px = 1.5f * k, .label = "true μ"});
    if (c && !c->plan.empty()) {
      std::vector<double> ps, pm;
      for (const auto& n : c->plan) {
        ps.push_back(n.s_m);
        pm.push_back(n.mu_lower);
      }
      a.Line(ps, pm, LineStyle{.color = palette::kRed, .width_px = 2.0f * k, .label = "m_lower (plan)"});
    }
    a.VLine(p.position_m, LineStyle{.color = palette::kBlue, .width_px = 1.5f * k, .dash = Dash::kDotted});
    double top = 0.2;
    for (double v : hi) top = std::max(top, v);
    for (double v : tr) top = std::isfinite(v) ? std::max(top, v) : top;
    a.SetXLimits(x0, x1).SetYLimits(0.0, 1.2 * top).SetXLabel("position s [m]").SetYLabel("friction μ [−]").SetTitle("friction ahead");
    a.Legend(LegendOptions{.corner = Corner::kUpperRight});
  }
  // Speed over position: driven so far, the current MPC prediction, the tail bound.
  {
    Axes& a = *cells[1];
    const std::size_t stride = std::max<std::size_t>(1, (si + 1) / kMaxTracePoints);
    std::vector<double> s, v;
    for (std::size_t i = 0; i <= si; i += stride) {
      s.push_back(log.samples[i].position_m);
      v.push_back(log.samples[i].speed_mps * kKph);
    }
    s.push_back(p.position_m);
    v.push_back(p.speed_mps * kKph);
    double vmax = sc.initial_speed_mps * kKph * 1.1;
    a.Line(s, v, LineStyle{.color = palette::kBlue, .label = "speed so far"});
    if (!aeb) {
      std::vector<double> ls, lv;
      for (std::size_t i = 0; i <= si; i += stride) {
        if (!std::isfinite(log.samples[i].lead_position_m)) continue;
        ls.push_back(log.samples[i].lead_position_m);
        lv.push_back(log.samples[i].lead_speed_mps * kKph);
        vmax = std::max(vmax, lv.back() * 1.1);
      }
      a.Line(ls, lv, LineStyle{.color = palette::kRed, .width_px = 1.5f * k, .label = "lead"});
    }
    if (c && !c->plan.empty()) {
      std::vector<double> ps, pv;
      for (const auto& n : c->plan) {
        ps.push_back(n.s_m);
        pv.push_back(n.speed_mps * kKph);
      }
      a.Line(ps, pv, LineStyle{.color = palette::kOrange, .width_px = 2.5f * k, .label = "MPC prediction"});
      if (c->has_tail && std::isfinite(c->terminal_speed_bound_mps)) {
        const double bx[] = {c->plan.back().s_m}, by[] = {c->terminal_speed_bound_mps * kKph};
        a.Scatter(bx, by, MarkerStyle{.shape = MarkerShape::kTriangle, .size_px = 10.0f * k, .color = palette::kRed, .label = "tail bound"});
      }
    }
    if (aeb) a.VLine(sc.aeb.stop_at_m, LineStyle{.color = palette::kRed, .width_px = 2.0f * k, .dash = Dash::kDashDot});
    a.SetXLimits(x0, x1).SetYLimits(0.0, vmax).SetXLabel("position s [m]").SetYLabel("speed v [km/h]").SetTitle("speed and MPC plan");
    a.Legend(LegendOptions{.corner = Corner::kLowerLeft});
  }
  // Acceleration over time so far.
  {
    Axes& a = *cells[2];
    const std::size_t stride = std::max<std::size_t>(1, (si + 1) / kMaxTracePoints);
    std::vector<double> t, ac, cm;
    for (std::size_t i = 0; i <= si; i += stride) {
      t.push_back(log.samples[i].time_s);
      ac.push_back(log.samples[i].accel_mps2);
      cm.push_back(log.samples[i].command_mps2);
    }
    a.Line(t, cm, LineStyle{.color = palette::kPurple, .width_px = 1.5f * k, .dash = Dash::kDashed, .label = "command"});
    a.Line(t, ac, LineStyle{.color = palette::kBlue, .label = "actual"});
    const double t_end = std::max(1.0, log.samples.back().time_s);
    a.SetXLimits(0.0, t_end).SetYLimits(-10.0, 3.0).SetXLabel("time t [s]").SetYLabel("accel. a [m/s²]").SetTitle("acceleration");
    a.Legend(LegendOptions{.corner = Corner::kLowerLeft});
  }
  (void)th;
  return f;
}

}  // namespace

int WriteRunFrames(const sim::RunLog& log, const sim::Scenario& scenario, const std::filesystem::path& dir,
                   const FrameOptions& options) {
  if (options.width_px < 320 || options.width_px > 3840 || options.height_px < 180 || options.height_px > 2160) {
    throw std::invalid_argument("FrameOptions: size " + std::to_string(options.width_px) + "x" +
                                std::to_string(options.height_px) + " outside 320x180 .. 3840x2160");
  }
  if (!(options.fps > 0.0) || options.fps > 240.0) {
    throw std::invalid_argument("FrameOptions.fps = " + std::to_string(options.fps) + "; allowed (0, 240]");
  }
  if (log.samples.empty()) throw std::invalid_argument("WriteRunFrames: the log has no plant samples");
  if (!options.png && options.video.empty()) throw std::invalid_argument("FrameOptions: neither png nor video");
  if (options.png) std::filesystem::create_directories(dir);  // throws filesystem_error naming the path
  const double t_end = log.samples.back().time_s;
  const int count = static_cast<int>(std::floor(t_end * options.fps + 1e-9)) + 1;
  int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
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
      Renderer renderer;  // one OSMesa context per thread
      AsyncPngWriter writer;  // encodes frame i while this thread renders the next one
      for (int i = next++; i < count; i = next++) {
        Figure f = BuildFrame(log, scenario, options, i / options.fps);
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
