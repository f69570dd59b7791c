// H.264 MP4 from a frame sequence (render/video_mp4.h): ffprobe, independently of us,
// reads the expected codec, frame count, size and duration; bad input is refused with the
// offending value and leaves no partial file. Without ffmpeg or ffprobe on PATH a test that
// needs them prints "SKIPPED: ..." and returns; CTest reports it as skipped
// (SKIP_REGULAR_EXPRESSION in tests/render/CMakeLists.txt), never as passed.
#include "render/video_mp4.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "gp/friction_field.h"
#include "render/image.h"
#include "render/video_frames.h"
#include "scene/builders.h"
#include "sim/run/closed_loop.h"
#include "sim/scenario/scenario.h"
#include "tests/support/files.h"

namespace fs = std::filesystem;
using namespace fasp::render;

using fasp::testing::TempDir;

namespace {

bool OnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (std::size_t at = 0; at <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', at), dirs.size());
    const std::string dir = end > at ? dirs.substr(at, end - at) : ".";
    if (::access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
    at = end + 1;
  }
  return false;
}

/// True when both ffmpeg and ffprobe can run; otherwise prints the skip marker.
bool HaveFfmpegAndFfprobe() {
  if (FfmpegAvailable() && OnPath("ffprobe")) return true;
  std::printf("SKIPPED: ffmpeg or ffprobe is not on PATH (Debian package ffmpeg)\n");
  return false;
}

// Frames with a moving bar (so the encoder has motion to code).
void WriteFrames(const fs::path& dir, int count, int w, int h) {
  for (int k = 0; k < count; ++k) {
    Image img{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3, 255)};
    for (int y = 0; y < h; ++y) {
      for (int x = (k * 7) % w; x < std::min(w, (k * 7) % w + 20); ++x) {
        std::uint8_t* p = img.rgb.data() + 3 * (static_cast<std::size_t>(y) * w + x);
        p[0] = 30;
        p[1] = 90;
        p[2] = 200;
      }
    }
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", k);
    WritePng(dir / name, img);
  }
}

// ffprobe's key=value lines for the first video stream (frames counted by decoding).
std::vector<char> FileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

Image Bar(int w, int h, int k) {
  Image img{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3, 255)};
  for (int y = h / 4; y < h / 2; ++y) {
    for (int x = (k * 5) % w; x < std::min(w, (k * 5) % w + 16); ++x)
      img.rgb[3 * (static_cast<std::size_t>(y) * w + x)] = 0;
  }
  return img;
}

std::map<std::string, std::string> Probe(const fs::path& mp4) {
  const std::string cmd =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,width,height,nb_read_frames,duration,pix_fmt,r_frame_rate "
      "-of default=noprint_wrappers=1 '" +
      mp4.string() + "' 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  std::map<std::string, std::string> kv;
  REQUIRE(p);
  char line[512];
  while (std::fgets(line, sizeof line, p.get())) {
    std::string s(line);
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    const auto eq = s.find('=');
    if (eq != std::string::npos) kv[s.substr(0, eq)] = s.substr(eq + 1);
  }
  return kv;
}

}  // namespace

TEST_CASE("an MP4 of a frame sequence decodes with the expected frame count, size and duration") {
  if (!HaveFfmpegAndFfprobe()) return;
  const TempDir dir("seq");
  WriteFrames(dir, 45, 1280, 720);
  const fs::path mp4 = dir / "video.mp4";
  EncodeMp4(dir, 45, mp4, Mp4Options{.fps = 15.0});
  REQUIRE(fs::is_regular_file(mp4));
  for (const auto& e : fs::directory_iterator(dir)) {
    CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);  // no temporary left
  }
  const auto kv = Probe(mp4);
  CHECK(kv.at("codec_name") == "h264");
  CHECK(kv.at("pix_fmt") == "yuv420p");
  CHECK(kv.at("width") == "1280");
  CHECK(kv.at("height") == "720");
  CHECK(kv.at("nb_read_frames") == "45");
  CHECK(kv.at("r_frame_rate") == "15/1");
  CHECK(std::stod(kv.at("duration")) == Approx(3.0).margin(0.5 / 15.0));

  // Fewer frames than on disk: only the first `count` are encoded.
  EncodeMp4(dir, 10, dir / "short.mp4", Mp4Options{.fps = 30.0});
  const auto k2 = Probe(dir / "short.mp4");
  CHECK(k2.at("nb_read_frames") == "10");
  CHECK(std::stod(k2.at("duration")) == Approx(10.0 / 30.0).margin(0.5 / 30.0));
}

TEST_CASE("an odd-sized frame sequence is padded to even dimensions for yuv420p") {
  if (!HaveFfmpegAndFfprobe()) return;
  const TempDir dir("odd");
  WriteFrames(dir, 4, 321, 181);
  EncodeMp4(dir, 4, dir / "odd.mp4", Mp4Options{.fps = 4.0});
  const auto kv = Probe(dir / "odd.mp4");
  CHECK(kv.at("width") == "322");
  CHECK(kv.at("height") == "182");
  CHECK(kv.at("nb_read_frames") == "4");
}

TEST_CASE("bad video input is refused with the offending value and leaves no file") {
  const TempDir dir("bad");
  WriteFrames(dir, 3, 64, 36);
  CHECK_THROWS_WITH(EncodeMp4(dir, 5, dir / "v.mp4"), Catch::Contains("frame_00003.png"));
  CHECK_THROWS_WITH(EncodeMp4(dir, 3, dir / "v.mp4", Mp4Options{.fps = 0.0}), Catch::Contains("fps"));
  CHECK_THROWS_WITH(EncodeMp4(dir, 3, dir / "v.mp4", Mp4Options{.crf = 60}), Catch::Contains("crf = 60"));
  CHECK_THROWS_WITH(EncodeMp4(dir, 3, dir / "v.mp4", Mp4Options{.preset = "warp"}), Catch::Contains("warp"));
  CHECK_THROWS_AS(EncodeMp4(dir, 0, dir / "v.mp4"), std::invalid_argument);
  CHECK_THROWS_AS(EncodeMp4(dir, 3, dir / "no_such_folder" / "v.mp4"), std::invalid_argument);
  CHECK_FALSE(fs::exists(dir / "v.mp4"));
}

TEST_CASE("frames streamed from memory make the same kind of MP4, with the count written") {
  if (!HaveFfmpegAndFfprobe()) return;
  const TempDir dir("stream");
  {
    Mp4Writer w(dir / "s.mp4", 640, 360, Mp4Options{.fps = 20.0});
    for (int k = 0; k < 30; ++k) w.Write(Bar(640, 360, k));
    CHECK_THROWS_AS(w.Write(Bar(320, 180, 0)), std::invalid_argument);  // another size
    CHECK(w.Finish() == 30);
  }
  const auto kv = Probe(dir / "s.mp4");
  CHECK(kv.at("codec_name") == "h264");
  CHECK(kv.at("width") == "640");
  CHECK(kv.at("height") == "360");
  CHECK(kv.at("nb_read_frames") == "30");
  CHECK(std::stod(kv.at("duration")) == Approx(1.5).margin(0.5 / 20.0));
  // No frames: an error, and no file.
  {
    Mp4Writer w(dir / "empty.mp4", 64, 36);
    CHECK_THROWS_AS(w.Finish(), std::invalid_argument);
  }
  // Abandoned (destroyed before Finish): no file, no temporary.
  {
    Mp4Writer w(dir / "abandoned.mp4", 64, 36);
    w.Write(Bar(64, 36, 0));
  }
  for (const auto& e : fs::directory_iterator(dir)) CHECK(e.path().filename() == "s.mp4");
  CHECK_THROWS_AS(Mp4Writer(dir / "x.mp4", 1, 36), std::invalid_argument);
}

TEST_CASE("a run's video from WriteRunFrames has one frame per PNG and the same bytes for any job count") {
  if (!HaveFfmpegAndFfprobe()) return;
  using namespace fasp;
  sim::ScenarioSet set =
      sim::LoadScenarioFile(fs::path(FASP_SOURCE_DIR) / "assets" / "scenarios" / "aeb_damp_asphalt.toml");
  sim::Scenario sc = set.base;
  sc.solver = "fast";
  gp::FrictionField field(sc.friction);
  sim::ClosedLoop loop(sc, field);
  const sim::RunLog log = loop.Run(7, 0, sim::RunOptions{});
  const TempDir dir("run");
  FrameOptions fo;
  fo.fps = 4.0;
  fo.jobs = 1;
  fo.video = dir / "j1.mp4";
  const int n1 = WriteRunFrames(scene::RunFrameSource(log, sc), dir / "png", fo);  // PNGs and video
  fo.jobs = 3;
  fo.png = false;
  fo.video = dir / "j3.mp4";
  const int n3 = WriteRunFrames(scene::RunFrameSource(log, sc), dir / "unused", fo);  // video only
  CHECK(n1 == n3);
  CHECK_FALSE(fs::exists(dir / "unused"));
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(dir / "png")) pngs += e.path().extension() == ".png";
  CHECK(pngs == n1);
  const auto kv = Probe(dir / "j1.mp4");
  CHECK(kv.at("nb_read_frames") == std::to_string(n1));
  CHECK(kv.at("width") == "1280");
  CHECK(kv.at("height") == "720");
  CHECK(std::stod(kv.at("duration")) == Approx(n1 / 4.0).margin(0.5 / 4.0));
  CHECK(FileBytes(dir / "j1.mp4") == FileBytes(dir / "j3.mp4"));
}
