// The PNG writer (render/image.h, libdeflate) and the pipelined writer
// (render/async_png_writer.h): every filter round-trips through an independent decoder
// (stb_image), every chunk's CRC-32 matches a bitwise reference, output is the same on
// any thread, and the pipeline writes exactly WritePng's bytes and reports its errors.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "render/async_png_writer.h"
#include "render/image.h"
#include "tests/support/files.h"

namespace fs = std::filesystem;
using namespace fasp::render;

using fasp::testing::TempDir;

namespace {

// A test image with flat areas, gradients and noise (exercises every filter's branches).
Image TestImage(int w, int h, int variant) {
  Image img{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  std::uint32_t x = 12345u + 977u * static_cast<std::uint32_t>(variant);
  for (int y = 0; y < h; ++y) {
    for (int i = 0; i < w; ++i) {
      std::uint8_t* p = img.rgb.data() + 3 * (static_cast<std::size_t>(y) * w + i);
      x = x * 1664525u + 1013904223u;
      if (i < w / 3) {
        p[0] = p[1] = p[2] = 255;  // flat white
      } else if (i < 2 * w / 3) {
        p[0] = static_cast<std::uint8_t>(i + variant);
        p[1] = static_cast<std::uint8_t>(y * 2);
        p[2] = static_cast<std::uint8_t>(i + y);
      } else {
        p[0] = static_cast<std::uint8_t>(x >> 24);
        p[1] = static_cast<std::uint8_t>(x >> 16);
        p[2] = static_cast<std::uint8_t>(x >> 8);
      }
    }
  }
  return img;
}

// Bitwise CRC-32 (ISO 3309, polynomial 0xEDB88320), independent of libdeflate's.
std::uint32_t ReferenceCrc32(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t U32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

std::vector<std::uint8_t> PngBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("every PNG filter and level round-trips losslessly through stb_image") {
  const Image img = TestImage(97, 41, 1);  // odd sizes: partial rows, filter edges
  for (int filter = -1; filter <= 4; ++filter) {
    for (int level : {0, 1, 6, 12}) {
      INFO("filter " << filter << ", level " << level);
      const std::vector<std::uint8_t> png =
          EncodePng(img, PngOptions{.deflate_level = level, .filter = filter});
      const Image back = DecodePng(png);
      CHECK(back.width == 97);
      CHECK(back.height == 41);
      CHECK(back.rgb == img.rgb);
    }
  }
}

TEST_CASE("the run-length deflate round-trips through stb_image for every filter, size and content") {
  // Sizes: 1×1 (shorter than one match distance), odd widths, a wide image with runs far
  // longer than the 258-byte maximum match; contents: the mixed test image, flat colour,
  // a two-colour stripe (runs ending at every offset), pure noise (no matches at all).
  std::vector<Image> images = {TestImage(1, 1, 0), TestImage(2, 3, 1), TestImage(97, 41, 2),
                               TestImage(1280, 40, 3)};
  Image flat{300, 7, std::vector<std::uint8_t>(300 * 7 * 3, 200)};
  images.push_back(flat);
  Image stripes{257, 5, std::vector<std::uint8_t>(257 * 5 * 3)};
  for (std::size_t i = 0; i < stripes.rgb.size(); ++i) stripes.rgb[i] = (i / 3) % 7 < 4 ? 10 : 240;
  images.push_back(stripes);
  Image noise{64, 64, std::vector<std::uint8_t>(64 * 64 * 3)};
  std::uint32_t x = 99;
  for (auto& b : noise.rgb) b = static_cast<std::uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
  images.push_back(noise);
  for (const Image& img : images) {
    for (int filter = -1; filter <= 4; ++filter) {
      INFO(img.width << "x" << img.height << ", filter " << filter);
      const std::vector<std::uint8_t> png = EncodePng(img, PngOptions{.filter = filter, .run_length = true});
      const Image back = DecodePng(png);
      CHECK(back.width == img.width);
      CHECK(back.height == img.height);
      CHECK(back.rgb == img.rgb);
    }
  }
  // Flat colour compresses by far more than 10× (matches of 258 bytes); noise stays within
  // the fixed codes' worst case (9 bits per byte) plus the container.
  const std::size_t flat_raw = flat.rgb.size() + flat.height;
  CHECK(EncodePng(flat, PngOptions{.run_length = true}).size() * 10 < flat_raw);
  CHECK(EncodePng(noise, PngOptions{.filter = 0, .run_length = true}).size() <=
        (noise.rgb.size() + 64) * 9 / 8 + 64);
  // Deterministic and independent of libdeflate's level.
  const Image mixed = TestImage(320, 30, 5);
  CHECK(EncodePng(mixed, PngOptions{.deflate_level = 1, .run_length = true}) ==
        EncodePng(mixed, PngOptions{.deflate_level = 9, .run_length = true}));
}

TEST_CASE("PNG chunks are well formed: signature, IHDR fields, CRC-32 of every chunk, IEND last") {
  const std::vector<std::uint8_t> png = EncodePng(TestImage(64, 20, 2));
  const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  REQUIRE(png.size() > 8 + 25 + 12);
  CHECK(std::equal(sig, sig + 8, png.begin()));
  std::size_t at = 8;
  std::vector<std::string> types;
  while (at + 12 <= png.size()) {
    const std::uint32_t len = U32(png.data() + at);
    REQUIRE(at + 12 + len <= png.size());
    types.emplace_back(reinterpret_cast<const char*>(png.data() + at + 4), 4);
    CHECK(U32(png.data() + at + 8 + len) == ReferenceCrc32(png.data() + at + 4, len + 4));
    if (types.back() == "IHDR") {
      REQUIRE(len == 13);
      CHECK(U32(png.data() + at + 8) == 64);
      CHECK(U32(png.data() + at + 12) == 20);
      CHECK(png[at + 16] == 8);  // bit depth
      CHECK(png[at + 17] == 2);  // colour type RGB
    }
    at += 12 + len;
  }
  CHECK(at == png.size());
  REQUIRE(types.size() == 3);
  CHECK(types[0] == "IHDR");
  CHECK(types[1] == "IDAT");
  CHECK(types[2] == "IEND");
}

TEST_CASE("PNG bytes are the same on every thread and for repeated encodes") {
  const Image img = TestImage(1280, 72, 3);
  const std::vector<std::uint8_t> here = EncodePng(img);
  CHECK(EncodePng(img) == here);
  std::vector<std::vector<std::uint8_t>> out(3);
  std::vector<std::thread> threads;
  for (int k = 0; k < 3; ++k) threads.emplace_back([&, k] { out[k] = EncodePng(img); });
  for (auto& t : threads) t.join();
  for (const auto& o : out) CHECK(o == here);
  // A different image gives different bytes (the encoder reads its input).
  CHECK(EncodePng(TestImage(1280, 72, 4)) != here);
}

TEST_CASE("PNG options outside their ranges are refused with the field name") {
  const Image img = TestImage(4, 4, 0);
  CHECK_THROWS_WITH(EncodePng(img, PngOptions{.deflate_level = 13}), Catch::Contains("deflate_level = 13"));
  CHECK_THROWS_WITH(EncodePng(img, PngOptions{.filter = 5}), Catch::Contains("filter = 5"));
  CHECK_THROWS_AS(AsyncPngWriter(PngOptions{.deflate_level = -1}), std::invalid_argument);
}

TEST_CASE("the pipelined writer writes exactly WritePng's bytes, in any order of completion") {
  const TempDir dir("async");
  {
    AsyncPngWriter w;
    for (int k = 0; k < 6; ++k) w.Submit(dir / ("a" + std::to_string(k) + ".png"), TestImage(200, 50, k));
    w.Finish();
  }
  for (int k = 0; k < 6; ++k) {
    WritePng(dir / ("b" + std::to_string(k) + ".png"), TestImage(200, 50, k));
    CHECK(PngBytes(dir / ("a" + std::to_string(k) + ".png")) ==
          PngBytes(dir / ("b" + std::to_string(k) + ".png")));
  }
}

TEST_CASE("the pipelined writer reports a failed write on the next call") {
  const TempDir dir("async_err");
  AsyncPngWriter w;
  w.Submit(dir / "missing" / "x.png", TestImage(8, 8, 0));  // folder does not exist
  CHECK_THROWS_AS(w.Finish(), std::runtime_error);
  // The writer stays usable after reporting the error.
  w.Submit(dir / "ok.png", TestImage(8, 8, 0));
  CHECK_NOTHROW(w.Finish());
  CHECK(DecodePng(PngBytes(dir / "ok.png")).rgb == TestImage(8, 8, 0).rgb);
  CHECK_THROWS_AS(w.Submit(dir / "bad.png", Image{}), std::invalid_argument);
}
