// H.264 MP4 from a frame sequence (render/video_mp4.h): ffprobe, independently of us,
// reads the expected codec, frame count, size and duration; bad input is refused with the
// offending value and leaves no partial file.
#include "render/video_mp4.h"

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "render/image.h"

namespace fs = std::filesystem;
using namespace fasp::render;

namespace {

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("fasp_mp4_test_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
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
std::map<std::string, std::string> Probe(const fs::path& mp4) {
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                          "stream=codec_name,width,height,nb_read_frames,duration,pix_fmt,r_frame_rate "
                          "-of default=noprint_wrappers=1 '" + mp4.string() + "' 2>&1";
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
  REQUIRE(FfmpegAvailable());  // a dependency (scripts/install-deps.sh): its absence is a failure
  const fs::path dir = TempDir("seq");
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
  fs::remove_all(dir.parent_path());
}

TEST_CASE("an odd-sized frame sequence is padded to even dimensions for yuv420p") {
  REQUIRE(FfmpegAvailable());
  const fs::path dir = TempDir("odd");
  WriteFrames(dir, 4, 321, 181);
  EncodeMp4(dir, 4, dir / "odd.mp4", Mp4Options{.fps = 4.0});
  const auto kv = Probe(dir / "odd.mp4");
  CHECK(kv.at("width") == "322");
  CHECK(kv.at("height") == "182");
  CHECK(kv.at("nb_read_frames") == "4");
  fs::remove_all(dir.parent_path());
}

TEST_CASE("bad video input is refused with the offending value and leaves no file") {
  const fs::path dir = TempDir("bad");
  WriteFrames(dir, 3, 64, 36);
  CHECK_THROWS_WITH(EncodeMp4(dir, 5, dir / "v.mp4"), Catch::Contains("frame_00003.png"));
  CHECK_THROWS_WITH(EncodeMp4(dir, 3, dir / "v.mp4", Mp4Options{.fps = 0.0}), Catch::Contains("fps"));
  CHECK_THROWS_WITH(EncodeMp4(dir, 3, dir / "v.mp4", Mp4Options{.crf = 60}), Catch::Contains("crf = 60"));
  CHECK_THROWS_WITH(EncodeMp4(dir, 3, dir / "v.mp4", Mp4Options{.preset = "warp"}), Catch::Contains("warp"));
  CHECK_THROWS_AS(EncodeMp4(dir, 0, dir / "v.mp4"), std::invalid_argument);
  CHECK_THROWS_AS(EncodeMp4(dir, 3, dir / "no_such_folder" / "v.mp4"), std::invalid_argument);
  CHECK_FALSE(fs::exists(dir / "v.mp4"));
  fs::remove_all(dir.parent_path());
}
