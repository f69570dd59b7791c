// RGB → yuv420p (render/yuv420_internal.h) against the BT.709 equations evaluated in double
// precision, pixel by pixel and per 2×2 block, the primaries' textbook values, and the
// black padding of odd sizes.
#include "render/yuv420_internal.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

namespace {

using fasp::render::internal::RgbToYuv420Bt709;

// The BT.709 limited-range equations, rounded to nearest.
void Reference(double R, double G, double B, double* y, double* cb, double* cr) {
  const double Kr = 0.2126, Kb = 0.0722, Kg = 1.0 - Kr - Kb;
  const double l = Kr * R + Kg * G + Kb * B;
  *y = 16.0 + 219.0 * l / 255.0;
  *cb = 128.0 + 224.0 * (B - l) / (1.8556 * 255.0);
  *cr = 128.0 + 224.0 * (R - l) / (1.5748 * 255.0);
}

}  // namespace

TEST_CASE("yuv420p of pure colours has BT.709's limited-range values") {
  struct Case {
    std::uint8_t r, g, b;
    int y, cb, cr;
  };
  // Y = 16 + 219 l, Cb = 128 + 112 (B − l)/(1 − Kb), Cr = 128 + 112 (R − l)/(1 − Kr).
  const Case cases[] = {{0, 0, 0, 16, 128, 128},     {255, 255, 255, 235, 128, 128},
                        {255, 0, 0, 63, 102, 240},   {0, 255, 0, 173, 42, 26},
                        {0, 0, 255, 32, 240, 118}};
  for (const Case& c : cases) {
    std::vector<std::uint8_t> rgb;
    for (int i = 0; i < 4 * 2; ++i) rgb.insert(rgb.end(), {c.r, c.g, c.b});
    std::vector<std::uint8_t> out;
    RgbToYuv420Bt709(rgb.data(), 4, 2, out);
    REQUIRE(out.size() == 8 + 2 + 2);
    for (int i = 0; i < 8; ++i) CHECK(int(out[i]) == c.y);
    CHECK(int(out[8]) == c.cb);
    CHECK(int(out[10]) == c.cr);
  }
}

TEST_CASE("yuv420p of a random frame is within rounding of the double-precision equations") {
  const int w = 37, h = 23;  // odd: padded to 38 × 24
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  std::srand(7);
  for (auto& v : rgb) v = static_cast<std::uint8_t>(std::rand() % 256);
  std::vector<std::uint8_t> out;
  RgbToYuv420Bt709(rgb.data(), w, h, out);
  const int W = 38, H = 24;
  REQUIRE(out.size() == static_cast<std::size_t>(W * H + 2 * (W / 2) * (H / 2)));
  auto px = [&](int r, int c, int k) -> double {
    return (r < h && c < w) ? rgb[(static_cast<std::size_t>(r) * w + c) * 3 + k] : 0.0;  // padding: black
  };
  double worst = 0.0;
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      double y, cb, cr;
      Reference(px(r, c, 0), px(r, c, 1), px(r, c, 2), &y, &cb, &cr);
      if (r >= h || c >= w) y = 16.0;
      worst = std::max(worst, std::fabs(out[static_cast<std::size_t>(r) * W + c] - y));
    }
  }
  CHECK(worst <= 0.51);  // rounding, and the 2^-16 fixed-point coefficients (< 0.01)
  double worst_c = 0.0;
  const std::uint8_t* cbp = out.data() + W * H;
  const std::uint8_t* crp = cbp + (W / 2) * (H / 2);
  for (int r = 0; r < H / 2; ++r) {
    for (int c = 0; c < W / 2; ++c) {
      double R = 0, G = 0, B = 0;
      for (int dr = 0; dr < 2; ++dr)
        for (int dc = 0; dc < 2; ++dc) {
          R += px(2 * r + dr, 2 * c + dc, 0) / 4.0;
          G += px(2 * r + dr, 2 * c + dc, 1) / 4.0;
          B += px(2 * r + dr, 2 * c + dc, 2) / 4.0;
        }
      double y, cb, cr;
      Reference(R, G, B, &y, &cb, &cr);
      worst_c = std::max({worst_c, std::fabs(cbp[r * (W / 2) + c] - cb), std::fabs(crp[r * (W / 2) + c] - cr)});
    }
  }
  CHECK(worst_c <= 0.51);
  // The padded bottom row and right column are black in luma.
  for (int c = 0; c < W; ++c) CHECK(int(out[static_cast<std::size_t>(h) * W + c]) == 16);
  for (int r = 0; r < H; ++r) CHECK(int(out[static_cast<std::size_t>(r) * W + w]) == 16);
}
