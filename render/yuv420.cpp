// RGB → yuv420p, BT.709 limited range (see yuv420_internal.h).
#include <cmath>

#include "render/yuv420_internal.h"

namespace fasp::render::internal {
namespace {

// Coefficients × 2^16, rounded (luma scaled by 219/255, chroma by 224/255).
constexpr int kShift = 16;
constexpr int Fixed(double c) {
  return static_cast<int>(c * 65536.0 + (c >= 0.0 ? 0.5 : -0.5));
}
constexpr double kKr = 0.2126, kKb = 0.0722, kKg = 1.0 - kKr - kKb;
constexpr int kYr = Fixed(219.0 / 255.0 * kKr), kYg = Fixed(219.0 / 255.0 * kKg),
              kYb = Fixed(219.0 / 255.0 * kKb);
constexpr double kCbScale = 224.0 / 255.0 / (2.0 * (1.0 - kKb));
constexpr double kCrScale = 224.0 / 255.0 / (2.0 * (1.0 - kKr));
constexpr int kCbr = Fixed(-kCbScale * kKr), kCbg = Fixed(-kCbScale * kKg),
              kCbb = Fixed(kCbScale * (1.0 - kKb));
constexpr int kCrr = Fixed(kCrScale * (1.0 - kKr)), kCrg = Fixed(-kCrScale * kKg),
              kCrb = Fixed(-kCrScale * kKb);
constexpr int kHalf = 1 << (kShift - 1);

inline std::uint8_t Clamp8(int v) {
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

}  // namespace

void RgbToYuv420Bt709(const std::uint8_t* rgb, int w, int h, std::vector<std::uint8_t>& out) {
  const int W = EvenUp(w), H = EvenUp(h);
  const std::size_t luma = static_cast<std::size_t>(W) * H;
  const std::size_t chroma = static_cast<std::size_t>(W / 2) * (H / 2);
  out.resize(luma + 2 * chroma);
  std::uint8_t* y_plane = out.data();
  std::uint8_t* cb_plane = y_plane + luma;
  std::uint8_t* cr_plane = cb_plane + chroma;
  auto Y = [](int r, int g, int b) {
    return static_cast<std::uint8_t>(((kYr * r + kYg * g + kYb * b + kHalf) >> kShift) + 16);
  };
  // Chroma from a 2×2 sum (a padded pixel counts as black, R = G = B = 0): shift two more bits.
  auto Cb = [](int R, int G, int B) {
    return Clamp8(((kCbr * R + kCbg * G + kCbb * B + (kHalf << 2)) >> (kShift + 2)) + 128);
  };
  auto Cr = [](int R, int G, int B) {
    return Clamp8(((kCrr * R + kCrg * G + kCrb * B + (kHalf << 2)) >> (kShift + 2)) + 128);
  };
  // One pass over each pair of rows: both luma rows and their chroma row (the frame is read
  // once; a frame of 1280×720 does not fit the caches between two passes). Padding black.
  const int full_pairs = w / 2;  // 2×2 blocks with every pixel inside the frame, per row pair
  for (int r2 = 0; r2 < H / 2; ++r2) {
    const int r0 = 2 * r2, r1 = r0 + 1;
    const std::uint8_t* p0 = rgb + static_cast<std::size_t>(r0) * w * 3;
    const std::uint8_t* p1 = r1 < h ? p0 + static_cast<std::size_t>(w) * 3 : nullptr;
    std::uint8_t* y0 = y_plane + static_cast<std::size_t>(r0) * W;
    std::uint8_t* y1 = y0 + W;
    std::uint8_t* cb = cb_plane + static_cast<std::size_t>(r2) * (W / 2);
    std::uint8_t* cr = cr_plane + static_cast<std::size_t>(r2) * (W / 2);
    if (p1 != nullptr) {
      for (int c2 = 0; c2 < full_pairs; ++c2) {
        const std::uint8_t* a = p0 + 6 * c2;
        const std::uint8_t* b = p1 + 6 * c2;
        y0[2 * c2] = Y(a[0], a[1], a[2]);
        y0[2 * c2 + 1] = Y(a[3], a[4], a[5]);
        y1[2 * c2] = Y(b[0], b[1], b[2]);
        y1[2 * c2 + 1] = Y(b[3], b[4], b[5]);
        const int R = a[0] + a[3] + b[0] + b[3], G = a[1] + a[4] + b[1] + b[4], B = a[2] + a[5] + b[2] + b[5];
        cb[c2] = Cb(R, G, B);
        cr[c2] = Cr(R, G, B);
      }
      if (W > w) {  // odd width: the last block has one column inside
        const std::uint8_t* a = p0 + 3 * (w - 1);
        const std::uint8_t* b = p1 + 3 * (w - 1);
        y0[w - 1] = Y(a[0], a[1], a[2]);
        y1[w - 1] = Y(b[0], b[1], b[2]);
        y0[w] = 16;
        y1[w] = 16;
        cb[full_pairs] = Cb(a[0] + b[0], a[1] + b[1], a[2] + b[2]);
        cr[full_pairs] = Cr(a[0] + b[0], a[1] + b[1], a[2] + b[2]);
      }
    } else {  // odd height: the last row pair has one row inside
      for (int c = 0; c < w; ++c) y0[c] = Y(p0[3 * c], p0[3 * c + 1], p0[3 * c + 2]);
      if (W > w) y0[w] = 16;
      for (int c = 0; c < W; ++c) y1[c] = 16;
      for (int c2 = 0; c2 < W / 2; ++c2) {
        const std::uint8_t* a = p0 + 6 * c2;
        int R = a[0], G = a[1], B = a[2];
        if (2 * c2 + 1 < w) R += a[3], G += a[4], B += a[5];
        cb[c2] = Cb(R, G, B);
        cr[c2] = Cr(R, G, B);
      }
    }
  }
}

}  // namespace fasp::render::internal
