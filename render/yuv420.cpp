// RGB → yuv420p, BT.709 limited range (see yuv420_internal.h).
#include "render/yuv420_internal.h"

#include <cmath>

namespace fasp::render::internal {
namespace {

// Coefficients × 2^16, rounded (luma scaled by 219/255, chroma by 224/255).
constexpr int kShift = 16;
constexpr int Fixed(double c) { return static_cast<int>(c * 65536.0 + (c >= 0.0 ? 0.5 : -0.5)); }
constexpr double kKr = 0.2126, kKb = 0.0722, kKg = 1.0 - kKr - kKb;
constexpr int kYr = Fixed(219.0 / 255.0 * kKr), kYg = Fixed(219.0 / 255.0 * kKg), kYb = Fixed(219.0 / 255.0 * kKb);
constexpr double kCbScale = 224.0 / 255.0 / (2.0 * (1.0 - kKb));
constexpr double kCrScale = 224.0 / 255.0 / (2.0 * (1.0 - kKr));
constexpr int kCbr = Fixed(-kCbScale * kKr), kCbg = Fixed(-kCbScale * kKg), kCbb = Fixed(kCbScale * (1.0 - kKb));
constexpr int kCrr = Fixed(kCrScale * (1.0 - kKr)), kCrg = Fixed(-kCrScale * kKg), kCrb = Fixed(-kCrScale * kKb);
constexpr int kHalf = 1 << (kShift - 1);

inline std::uint8_t Clamp8(int v) { return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v)); }

}  // namespace

void RgbToYuv420Bt709(const std::uint8_t* rgb, int w, int h, std::vector<std::uint8_t>& out) {
  const int W = EvenUp(w), H = EvenUp(h);
  const std::size_t luma = static_cast<std::size_t>(W) * H;
  const std::size_t chroma = static_cast<std::size_t>(W / 2) * (H / 2);
  out.resize(luma + 2 * chroma);
  std::uint8_t* y_plane = out.data();
  std::uint8_t* cb_plane = y_plane + luma;
  std::uint8_t* cr_plane = cb_plane + chroma;
  // Luma, row by row; padding black.
  for (int r = 0; r < H; ++r) {
    std::uint8_t* yrow = y_plane + static_cast<std::size_t>(r) * W;
    if (r >= h) {
      for (int c = 0; c < W; ++c) yrow[c] = 16;
      continue;
    }
    const std::uint8_t* p = rgb + static_cast<std::size_t>(r) * w * 3;
    for (int c = 0; c < w; ++c, p += 3) {
      yrow[c] = static_cast<std::uint8_t>(((kYr * p[0] + kYg * p[1] + kYb * p[2] + kHalf) >> kShift) + 16);
    }
    if (W > w) yrow[w] = 16;
  }
  // Chroma from the 2×2 sums (a padded pixel counts as black, R = G = B = 0).
  for (int r2 = 0; r2 < H / 2; ++r2) {
    const int r0 = 2 * r2, r1 = 2 * r2 + 1;
    const std::uint8_t* p0 = rgb + static_cast<std::size_t>(r0) * w * 3;
    const std::uint8_t* p1 = r1 < h ? rgb + static_cast<std::size_t>(r1) * w * 3 : nullptr;
    std::uint8_t* cb = cb_plane + static_cast<std::size_t>(r2) * (W / 2);
    std::uint8_t* cr = cr_plane + static_cast<std::size_t>(r2) * (W / 2);
    for (int c2 = 0; c2 < W / 2; ++c2) {
      const int c0 = 2 * c2, c1 = 2 * c2 + 1;
      int R = p0[3 * c0], G = p0[3 * c0 + 1], B = p0[3 * c0 + 2];
      if (c1 < w) R += p0[3 * c1], G += p0[3 * c1 + 1], B += p0[3 * c1 + 2];
      if (p1) {
        R += p1[3 * c0], G += p1[3 * c0 + 1], B += p1[3 * c0 + 2];
        if (c1 < w) R += p1[3 * c1], G += p1[3 * c1 + 1], B += p1[3 * c1 + 2];
      }
      // Sums of four: shift two more bits.
      cb[c2] = Clamp8(((kCbr * R + kCbg * G + kCbb * B + (kHalf << 2)) >> (kShift + 2)) + 128);
      cr[c2] = Clamp8(((kCrr * R + kCrg * G + kCrb * B + (kHalf << 2)) >> (kShift + 2)) + 128);
    }
  }
}

}  // namespace fasp::render::internal
