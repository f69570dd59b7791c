// RGB → yuv420p (render/yuv420_internal.h) against the BT.709 equations evaluated in double
// precision, pixel by pixel and per 2×2 block, the primaries' textbook values, and the
// black padding of odd sizes.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "render/yuv420_internal.h"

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
  const Case cases[] = {{0, 0, 0, 16, 128, 128},
                        {255, 255, 255, 235, 128, 128},
                        {255, 0, 0, 63, 102, 240},
                        {0, 255, 0, 173, 42, 26},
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
      worst_c =
          std::max({worst_c, std::fabs(cbp[r * (W / 2) + c] - cb), std::fabs(crp[r * (W / 2) + c] - cr)});
    }
  }
  CHECK(worst_c <= 0.51);
  // The padded bottom row and right column are black in luma.
  for (int c = 0; c < W; ++c) CHECK(int(out[static_cast<std::size_t>(h) * W + c]) == 16);
  for (int r = 0; r < H; ++r) CHECK(int(out[static_cast<std::size_t>(r) * W + w]) == 16);
}

TEST_CASE("yuv420p equals the fixed-point formula evaluated pixel by pixel, at every size parity") {
  // The one-pass conversion against the plain definition: each luma sample from its pixel,
  // each chroma sample from its 2×2 sum, padding black; coefficients × 2^16 rounded.
  auto fixed = [](double c) { return static_cast<int>(c * 65536.0 + (c >= 0.0 ? 0.5 : -0.5)); };
  const double kr = 0.2126, kb = 0.0722, kg = 1.0 - kr - kb;
  const double sb = 224.0 / 255.0 / (2.0 * (1.0 - kb)), sr = 224.0 / 255.0 / (2.0 * (1.0 - kr));
  const int yr = fixed(219.0 / 255.0 * kr), yg = fixed(219.0 / 255.0 * kg), yb = fixed(219.0 / 255.0 * kb);
  const int br = fixed(-sb * kr), bg = fixed(-sb * kg), bb = fixed(sb * (1.0 - kb));
  const int rr = fixed(sr * (1.0 - kr)), rg = fixed(-sr * kg), rb = fixed(-sr * kb);
  auto clamp8 = [](int v) { return v < 0 ? 0 : (v > 255 ? 255 : v); };
  std::srand(11);
  for (auto [w, h] : {std::pair{1280, 720}, {37, 23}, {36, 23}, {37, 24}, {1, 1}, {2, 1}, {1, 2}, {3, 5}}) {
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
    for (auto& v : rgb) v = static_cast<std::uint8_t>(std::rand() % 256);
    std::vector<std::uint8_t> out;
    RgbToYuv420Bt709(rgb.data(), w, h, out);
    const int W = w + (w & 1), H = h + (h & 1);
    REQUIRE(out.size() == static_cast<std::size_t>(W * H + 2 * (W / 2) * (H / 2)));
    auto px = [&](int r, int c, int k) -> int {
      return (r < h && c < w) ? rgb[(static_cast<std::size_t>(r) * w + c) * 3 + k] : 0;
    };
    long mismatches = 0;
    for (int r = 0; r < H; ++r) {
      for (int c = 0; c < W; ++c) {
        const int y = (r < h && c < w)
                          ? ((yr * px(r, c, 0) + yg * px(r, c, 1) + yb * px(r, c, 2) + 32768) >> 16) + 16
                          : 16;
        mismatches += out[static_cast<std::size_t>(r) * W + c] != y;
      }
    }
    const std::uint8_t* cbp = out.data() + static_cast<std::size_t>(W) * H;
    const std::uint8_t* crp = cbp + (W / 2) * (H / 2);
    for (int r = 0; r < H / 2; ++r) {
      for (int c = 0; c < W / 2; ++c) {
        int R = 0, G = 0, B = 0;
        for (int d = 0; d < 4; ++d) {
          R += px(2 * r + d / 2, 2 * c + d % 2, 0);
          G += px(2 * r + d / 2, 2 * c + d % 2, 1);
          B += px(2 * r + d / 2, 2 * c + d % 2, 2);
        }
        const std::size_t i = static_cast<std::size_t>(r) * (W / 2) + c;
        mismatches += cbp[i] != clamp8(((br * R + bg * G + bb * B + (32768 << 2)) >> 18) + 128);
        mismatches += crp[i] != clamp8(((rr * R + rg * G + rb * B + (32768 << 2)) >> 18) + 128);
      }
    }
    INFO(w << " x " << h);
    CHECK(mismatches == 0);
  }
}
