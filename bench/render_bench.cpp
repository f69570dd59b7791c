// Cost of one 1280×720 video frame: layout + ImGui draw lists +
// llvmpipe rasterisation + readback, and PNG encoding. The frame has a realistic amount of
// content on synthetic data: two time-series panels with 2,000 points each, a band, a
// friction panel, a road strip of 200 coloured quads, a vehicle outline, arrows and ~60
// text items. Reports the median per frame and the split. BM_RenderFrame1280x720/filter:F/
// encoder:E renders and encodes one frame at a time on one thread (E = 0: libdeflate level 2,
// what figures use; E = 1: the run-length deflate the video frames are written with).
//
// Old and new code side by side (target <= 8 ms wall median per frame), in one
// benchmark that interleaves them in blocks of 10 frames so that load from other processes
// on a shared machine hits all of them alike:
//  - old:       render, then encode with the previous encoder (stb_image_write with zlib's
//               compress2 at level 1 as its zlib hook, filter "up", under stb's process-global
//               options lock; kept here verbatim as OldEncodePng), then write;
//  - new:       render, then render::EncodePng (libdeflate, default level), then write;
//  - pipelined: render, then AsyncPngWriter::Submit — frame k is encoded and written on a
//               second thread while frame k+1 renders (what render::WriteRunFrames does per
//               worker);
//  - pipelined_rle: the same with the run-length deflate (PngOptions::run_length), what
//               render::WriteRunFrames uses by default (FrameOptions::png_options).
// All cycle through the same 30 prebuilt frames (Figure layout is idempotent), write to the
// same temporary folder, and time render + encode + write per frame (wall and process CPU).
//  - BM_PngEncode/<E>: encoding alone of one rendered frame: 0 the old encoder, 1..12 ours at
//                      libdeflate level E, 13 ours with the run-length deflate, 14 the old
//                      encoder with zlib's Z_RLE strategy (and a check that each decodes to
//                      the pixels).
//  - BM_Mp4/<preset>:  H.264 encoding of 60 rendered PNG frames with ffmpeg (x264 preset).
//  - BM_RunFrames/<jobs>: the real thing — render::WriteRunFrames on a closed-loop ACC run
//                      (acc_snow_ice.toml, seed 7) at 30 fps into PNGs: scene building
//                      (scene::RunFrameSource), figure, render, encode, write; wall and
//                      process CPU per frame over the whole sequence.
//
//   build/bench/fasp_render_bench --benchmark_filter='BM_FrameSequence|BM_PngEncode'
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <unistd.h>
#include <zlib.h>

#include "gp/friction_field.h"
#include "render/async_png_writer.h"
#include "render/figure.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/video_frames.h"
#include "render/video_mp4.h"
#include "scene/builders.h"
#include "sim/run/closed_loop.h"
#include "sim/scenario/scenario.h"

// ---- The previous PNG encoder (stb_image_write + zlib), for comparison only --------------
namespace old_png {
// zlib's strategy for the next compression (Z_DEFAULT_STRATEGY, or Z_RLE: distance-1 matches
// only, zlib's fast mode for images); set under StbOptionsMutex().
int g_strategy = Z_DEFAULT_STRATEGY;
unsigned char* ZlibCompress(unsigned char* data, int data_len, int* out_len, int quality) {
  z_stream z{};
  if (deflateInit2(&z, quality, Z_DEFLATED, 15, 8, g_strategy) != Z_OK) return nullptr;
  const uLong bound = deflateBound(&z, static_cast<uLong>(data_len));
  auto* out = static_cast<unsigned char*>(std::malloc(bound));
  if (out == nullptr) {
    deflateEnd(&z);
    return nullptr;
  }
  z.next_in = data;
  z.avail_in = static_cast<uInt>(data_len);
  z.next_out = out;
  z.avail_out = static_cast<uInt>(bound);
  const int rc = deflate(&z, Z_FINISH);
  *out_len = static_cast<int>(z.total_out);
  deflateEnd(&z);
  if (rc != Z_STREAM_END) {
    std::free(out);
    return nullptr;
  }
  return out;
}
}  // namespace old_png

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-but-set-variable"
#endif
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#define STBIW_ZLIB_COMPRESS old_png::ZlibCompress
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace old_png {
std::mutex& StbOptionsMutex() {
  static std::mutex m;
  return m;
}
/// The old EncodePng: stb_image_write, zlib level 1, forced filter, global-options lock.
/// With strategy = Z_RLE, zlib's run-length mode instead of its default matcher.
std::vector<std::uint8_t> OldEncodePng(const fasp::render::Image& image, int filter = 2, int level = 1,
                                       int strategy = Z_DEFAULT_STRATEGY) {
  std::lock_guard<std::mutex> lock(StbOptionsMutex());
  g_strategy = strategy;
  stbi_write_force_png_filter = filter;
  stbi_write_png_compression_level = level;
  int len = 0;
  unsigned char* png =
      stbi_write_png_to_mem(image.rgb.data(), image.width * 3, image.width, image.height, 3, &len);
  if (png == nullptr) throw std::runtime_error("stb_image_write failed");
  std::vector<std::uint8_t> out(png, png + len);
  STBIW_FREE(png);
  return out;
}
}  // namespace old_png

namespace {

using namespace fasp::render;

// Process CPU time [s] (all threads): meaningful even when the machine is shared.
double ProcessCpu() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// A video frame at time t_s: the road ahead coloured by friction with the ego vehicle and
// arrows, the friction envelopes ahead, and live speed / acceleration traces.
Figure BuildFrame(double t_s) {
  Figure f(1280, 720, FigureOptions{});
  const double ego_m = 20.0 + 18.0 * t_s;
  // Header bar and text.
  f.Rect(PixelRect{0, 0, 1280, 34}, Color::Hex(0xF2F2F2));
  char buf[160];
  std::snprintf(buf, sizeof buf, "t = %.2f s    s = %.1f m    v = %.1f m/s    mode: tail    risk 10 %%", t_s,
                ego_m, 18.0 - t_s);
  f.Text(12, 17, buf, TextStyle{.size_px = 16.0f, .v_align = VAlign::kMiddle, .bold = true});
  f.Text(1268, 17, "AEB · seed 42 · run 7",
         TextStyle{.size_px = 14.0f, .h_align = HAlign::kRight, .v_align = VAlign::kMiddle});

  // Road strip: 200 quads of true friction ahead, lane markings, the vehicle to scale.
  Axes& road = f.AddAxes(PixelRect{6, 40, 1274, 210});
  std::vector<double> edges(201);
  std::vector<Color> colors(200);
  for (int i = 0; i <= 200; ++i) edges[i] = ego_m - 10.0 + 0.5 * i;
  for (int i = 0; i < 200; ++i) {
    const double s = edges[i];
    const double mu = 0.75 - 0.45 / (1.0 + std::exp(-(s - 80.0) / 4.0)) + 0.04 * std::sin(0.7 * s);
    colors[i] = FrictionColor(mu);
  }
  road.SetXLimits(edges.front(), edges.back()).SetYLimits(-4.0, 4.0).SetGrid(false, false);
  road.ColorStrip(edges, colors, -3.5, 3.5);
  road.HLine(0.0, LineStyle{.color = palette::kWhite, .width_px = 2.0f, .dash = Dash::kDashed});
  road.HLine(-3.5, LineStyle{.color = palette::kAxis, .width_px = 2.0f});
  road.HLine(3.5, LineStyle{.color = palette::kAxis, .width_px = 2.0f});
  road.Rect(ego_m - 4.5, -2.65, ego_m, -0.85,
            ShapeStyle{.fill = palette::kOrange, .stroke = palette::kBlack, .stroke_width_px = 1.5f});
  const double wx[] = {ego_m - 1.2, ego_m - 0.5, ego_m - 0.5, ego_m - 1.2};
  const double wy[] = {-2.45, -2.3, -1.2, -1.05};
  road.Polygon(wx, wy, ShapeStyle{.fill = Color::Hex(0x333333), .stroke = Color{0, 0, 0, 0}});
  road.ArrowPx(ego_m, -1.75, 90.0f, 0.0f,
               ArrowStyle{.color = palette::kBlue, .width_px = 3.0f, .label = "speed"});
  road.ArrowPx(ego_m - 2.25, -1.75, -60.0f, 0.0f,
               ArrowStyle{.color = palette::kRed, .width_px = 3.0f, .label = "braking force"});
  road.VLine(
      ego_m + 62.0,
      LineStyle{.color = palette::kRed, .width_px = 2.0f, .dash = Dash::kDashDot, .label = "stop target"});
  road.SetXLabel("position s [m]")
      .SetYLabel("lateral [m]")
      .Legend(LegendOptions{.corner = Corner::kUpperRight, .columns = 3});
  for (int k = 0; k < 8; ++k) {
    std::snprintf(buf, sizeof buf, "μ %.2f", 0.3 + 0.05 * k);
    road.Text(ego_m + 5.0 + 11.0 * k, 2.6, buf,
              TextStyle{.size_px = 12.0f, .color = palette::kWhite, .h_align = HAlign::kCenter});
  }

  // Friction ahead (envelopes, bound) and the two live traces.
  auto cells = f.Subplots(1, 3, GridSpec{.area = PixelRect{6, 216, 1274, 714}});
  std::vector<double> s(2000), lo(2000), hi(2000), mu(2000), mb(2000);
  for (int i = 0; i < 2000; ++i) {
    s[i] = ego_m + 0.05 * i;
    const double m = 0.75 - 0.45 / (1.0 + std::exp(-(s[i] - 80.0) / 4.0));
    lo[i] = m - 0.12;
    hi[i] = m + 0.12;
    mu[i] = m + 0.04 * std::sin(0.7 * s[i]);
    mb[i] = m - 0.08;
  }
  cells[0]->Band(s, lo, hi, FillStyle{.color = palette::kGrey.WithAlpha(0.45), .label = "envelopes"});
  cells[0]->Line(s, mu, LineStyle{.color = palette::kBlack, .width_px = 1.5f, .label = "true μ"});
  cells[0]->Line(s, mb, LineStyle{.color = palette::kRed, .dash = Dash::kDashed, .label = "bound"});
  cells[0]->SetXLabel("position s [m]").SetYLabel("friction μ [−]").SetTitle("friction ahead").Legend();
  std::vector<double> t(2000), v(2000), a(2000), c(2000), vmax(2000);
  for (int i = 0; i < 2000; ++i) {
    t[i] = t_s * i / 1999.0;
    v[i] = 18.0 - t[i] + 0.2 * std::sin(5.0 * t[i]);
    vmax[i] = v[i] + 1.5;
    a[i] = -1.0 - 0.3 * std::sin(3.0 * t[i]);
    c[i] = -1.1 - 0.3 * std::sin(3.0 * t[i] + 0.3);
  }
  cells[1]->Line(t, v, LineStyle{.color = palette::kBlue, .label = "speed"});
  cells[1]->Line(t, vmax, LineStyle{.color = palette::kGreen, .dash = Dash::kDashed, .label = "V_max"});
  cells[1]->SetXLabel("time t [s]").SetYLabel("speed v [m/s]").SetTitle("speed").Legend();
  cells[2]->Line(t, c, LineStyle{.color = palette::kPurple, .dash = Dash::kDashed, .label = "command"});
  cells[2]->Line(t, a, LineStyle{.color = palette::kBlue, .label = "actual"});
  cells[2]->SetXLabel("time t [s]").SetYLabel("accel. a [m/s²]").SetTitle("acceleration").Legend();
  return f;
}

void BM_RenderFrame1280x720(benchmark::State& state) {
  Renderer renderer;
  // Encoder 0: libdeflate at its default level (PngOptions{}, figures); 1: what the video
  // frames are written with (FrameOptions::png_options, the run-length deflate).
  PngOptions png = state.range(1) == 0 ? PngOptions{} : FrameOptions{}.png_options;
  png.filter = static_cast<int>(state.range(0));
  std::vector<double> total, render, layout, draw, raster, readback, encode;
  std::vector<double> total_cpu, raster_cpu, readback_cpu, encode_cpu;
  std::size_t bytes = 0;
  int vertices = 0;
  double t_s = 3.0;
  {  // warm-up: llvmpipe compiles its shaders on the first frame
    Figure f = BuildFrame(t_s);
    EncodePng(renderer.Render(f), png);
  }
  for (auto _ : state) {
    state.PauseTiming();
    Figure f = BuildFrame(t_s);  // building the Figure from logs is not rendering
    t_s += 1.0 / 30.0;
    state.ResumeTiming();
    const double c0 = ProcessCpu();
    const auto t0 = std::chrono::steady_clock::now();
    Image img = renderer.Render(f);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = ProcessCpu();
    std::vector<std::uint8_t> out = EncodePng(img, png);
    const auto t2 = std::chrono::steady_clock::now();
    const double c2 = ProcessCpu();
    total_cpu.push_back(c2 - c0);
    encode_cpu.push_back(c2 - c1);
    benchmark::DoNotOptimize(out.data());
    const RenderTimings& tm = renderer.last_timings();
    layout.push_back(tm.layout_s);
    draw.push_back(tm.draw_s);
    raster.push_back(tm.raster_s);
    readback.push_back(tm.readback_s);
    raster_cpu.push_back(tm.raster_cpu_s);
    readback_cpu.push_back(tm.readback_cpu_s);
    encode.push_back(std::chrono::duration<double>(t2 - t1).count());
    render.push_back(std::chrono::duration<double>(t1 - t0).count());
    total.push_back(std::chrono::duration<double>(t2 - t0).count());
    bytes = out.size();
    vertices = tm.vertices;
  }
  state.counters["median_total_ms"] = Median(total) * 1e3;
  state.counters["median_render_ms"] = Median(render) * 1e3;
  state.counters["median_layout_ms"] = Median(layout) * 1e3;
  state.counters["median_draw_ms"] = Median(draw) * 1e3;
  state.counters["median_raster_ms"] = Median(raster) * 1e3;
  state.counters["median_readback_ms"] = Median(readback) * 1e3;
  state.counters["median_encode_ms"] = Median(encode) * 1e3;
  // Fastest frame: the closest this run gets to an idle machine when the cores are shared.
  state.counters["min_total_ms"] = *std::min_element(total.begin(), total.end()) * 1e3;
  state.counters["cpu_total_ms"] = Median(total_cpu) * 1e3;
  state.counters["cpu_raster_ms"] = Median(raster_cpu) * 1e3;
  state.counters["cpu_readback_ms"] = Median(readback_cpu) * 1e3;
  state.counters["cpu_encode_ms"] = Median(encode_cpu) * 1e3;
  state.counters["png_kB"] = static_cast<double>(bytes) / 1024.0;
  state.counters["vertices"] = vertices;
}
// Arguments: the forced PNG filter (0 none, 1 sub, 2 up; 2 is the default) and the encoder
// (0 libdeflate level 2, 1 the video frames' run-length deflate).
BENCHMARK(BM_RenderFrame1280x720)
    ->ArgNames({"filter", "encoder"})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Args({1, 0})
    ->Args({0, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

std::filesystem::path BenchDir(const std::string& name) {
  const auto d =
      std::filesystem::temp_directory_path() / ("fasp_render_bench_" + std::to_string(::getpid())) / name;
  std::filesystem::create_directories(d);
  return d;
}

// Render + encode + write of a frame sequence, old and new code interleaved in blocks of 10
// frames (old sequential, new sequential, new pipelined, new pipelined with the run-length
// deflate of the video frames, repeat) so that load from other processes on a shared machine
// hits all four alike. Per-frame wall time = from the start of the render to the return of
// the write (sequential) or of Submit (pipelined: that includes waiting for the previous
// frame's encode); a pipelined block's final drain is added to its last frame.
void BM_FrameSequence(benchmark::State& state) {
  Renderer renderer;
  std::vector<Figure> frames;
  for (int k = 0; k < 30; ++k) frames.push_back(BuildFrame(3.0 + k / 30.0));
  {  // warm-up: llvmpipe compiles its shaders on the first frame
    Image img = renderer.Render(frames[0]);
    EncodePng(img);
    old_png::OldEncodePng(img);
  }
  const auto dir = BenchDir("seq");
  AsyncPngWriter writer;
  AsyncPngWriter fast_writer(PngOptions{.filter = 2, .run_length = true});  // = FrameOptions::png_options
  constexpr int kVariants = 4;
  std::vector<double> wall[kVariants], cpu[kVariants];
  std::size_t i = 0;
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    for (int variant = 0; variant < kVariants; ++variant) {
      for (int k = 0; k < 10; ++k, ++i) {
        const double c0 = ProcessCpu();
        const auto t0 = Clock::now();
        Figure& f = frames[i % frames.size()];
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05zu.png", i % 100);
        const auto path = dir / name;
        if (variant == 0) {
          Image img = renderer.Render(f);
          fasp::render::WriteFileAtomic(path, old_png::OldEncodePng(img));
        } else if (variant == 1) {
          WritePng(path, renderer.Render(f));
        } else {
          AsyncPngWriter& w = variant == 2 ? writer : fast_writer;
          w.Submit(path, renderer.Render(f));
          if (k == 9) w.Finish();
        }
        wall[variant].push_back(std::chrono::duration<double>(Clock::now() - t0).count());
        cpu[variant].push_back(ProcessCpu() - c0);
      }
    }
  }
  const char* names[kVariants] = {"old", "new", "pipelined", "pipelined_rle"};
  for (int v = 0; v < kVariants; ++v) {
    state.counters[std::string(names[v]) + "_median_ms"] = Median(wall[v]) * 1e3;
    state.counters[std::string(names[v]) + "_min_ms"] =
        *std::min_element(wall[v].begin(), wall[v].end()) * 1e3;
    state.counters[std::string(names[v]) + "_cpu_ms"] = Median(cpu[v]) * 1e3;
  }
  state.counters["pipelined_rle_over_old"] = Median(wall[3]) / Median(wall[0]);
  std::filesystem::remove_all(dir.parent_path());
}
BENCHMARK(BM_FrameSequence)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(10);

// PNG encoding alone of one rendered frame: 0 old (stb + zlib 1), 1..12 new at libdeflate level
// L, 13 new with the run-length deflate (PngOptions::run_length), 14 stb + zlib 1 with zlib's
// own run-length strategy Z_RLE (the library alternative to 13); all filter "up".
void BM_PngEncode(benchmark::State& state) {
  Renderer renderer;
  Figure f = BuildFrame(3.0);
  const Image img = renderer.Render(f);
  const int arg = static_cast<int>(state.range(0));
  const bool old = arg == 0 || arg == 14;
  const int strategy = arg == 14 ? Z_RLE : Z_DEFAULT_STRATEGY;
  const PngOptions png{.deflate_level = std::clamp(arg, 1, 12), .run_length = arg == 13};
  if (DecodePng(EncodePng(img, png)).rgb != img.rgb ||
      DecodePng(old_png::OldEncodePng(img, 2, 1, strategy)).rgb != img.rgb) {
    state.SkipWithError("PNG round trip differs");
    return;
  }
  std::vector<double> t, cpu;
  std::size_t bytes = 0;
  for (auto _ : state) {
    const double c0 = ProcessCpu();
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::uint8_t> out = old ? old_png::OldEncodePng(img, 2, 1, strategy) : EncodePng(img, png);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(ProcessCpu() - c0);
    bytes = out.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["median_encode_ms"] = Median(t) * 1e3;
  state.counters["cpu_encode_ms"] = Median(cpu) * 1e3;
  state.counters["png_kB"] = static_cast<double>(bytes) / 1024.0;
  state.SetLabel(arg == 14   ? "stb+zlib 1 Z_RLE"
                 : old       ? "old stb+zlib 1"
                 : arg == 13 ? "run-length"
                             : "libdeflate " + std::to_string(arg));
}
BENCHMARK(BM_PngEncode)
    ->ArgName("encoder")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Arg(6)
    ->Arg(13)
    ->Arg(14)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// H.264 encoding of 60 rendered frames with ffmpeg, per x264 preset.
void BM_Mp4(benchmark::State& state) {
  static const char* presets[] = {"ultrafast", "veryfast", "medium"};
  const std::string preset = presets[state.range(0)];
  if (!FfmpegAvailable()) {
    state.SkipWithError("ffmpeg is not installed");
    return;
  }
  const auto dir = BenchDir("mp4_" + preset);
  {
    Renderer renderer;
    for (int k = 0; k < 60; ++k) {
      Figure f = BuildFrame(3.0 + k / 30.0);
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", k);
      WritePng(dir / name, renderer.Render(f));
    }
  }
  for (auto _ : state) EncodeMp4(dir, 60, dir / "v.mp4", Mp4Options{.fps = 30.0, .preset = preset});
  state.counters["mp4_kB"] = static_cast<double>(std::filesystem::file_size(dir / "v.mp4")) / 1024.0;
  state.SetLabel(preset);
  std::filesystem::remove_all(dir.parent_path());
}
BENCHMARK(BM_Mp4)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

// WriteRunFrames on a real run: per-frame wall and CPU over the whole sequence.
void BM_RunFrames(benchmark::State& state) {
  using namespace fasp;
  sim::Scenario sc = sim::LoadScenarioFile(std::filesystem::path(FASP_SOURCE_DIR) / "assets" / "scenarios" /
                                           "acc_snow_ice.toml")
                         .base;
  sc.solver = "fast";
  gp::FrictionField field(sc.friction);
  sim::ClosedLoop loop(sc, field);
  const sim::RunLog log = loop.Run(7, 0, sim::RunOptions{});
  const scene::RunFrameSource source(log, sc);
  const auto dir = BenchDir("run");
  render::FrameOptions fo;
  fo.fps = 30.0;
  fo.jobs = static_cast<int>(state.range(0));
  std::vector<double> wall, cpu;
  int frames = 0;
  for (auto _ : state) {
    const double c0 = ProcessCpu();
    const auto t0 = std::chrono::steady_clock::now();
    frames = render::WriteRunFrames(source, dir, fo);
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    wall.push_back(w / frames);
    cpu.push_back((ProcessCpu() - c0) / frames);
  }
  state.counters["frames"] = frames;
  state.counters["wall_per_frame_ms"] = Median(wall) * 1e3;
  state.counters["cpu_per_frame_ms"] = Median(cpu) * 1e3;
  std::filesystem::remove_all(dir.parent_path());
}
BENCHMARK(BM_RunFrames)
    ->ArgName("jobs")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
