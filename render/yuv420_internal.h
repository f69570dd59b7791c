// RGB → Y'CbCr 4:2:0 (BT.709 matrix, limited "TV" range, 8 bit) for the video writer
// (video_mp4.h): Mp4Writer hands ffmpeg planar yuv420p instead of rgb24, so ffmpeg's swscale
// conversion (a large share of a frame's encoding CPU; docs/build_and_speed_notes.md) and half
// of the pipe traffic go. Fixed-point, deterministic. No paper equations.
//   Y  = 16  + 219 (0.2126 R + 0.7152 G + 0.0722 B) / 255
//   Cb = 128 + 224 (B − Y₁) / (1.8556 · 255),  Cr = 128 + 224 (R − Y₁) / (1.5748 · 255)
// with Y₁ the unscaled luma, chroma from the mean of each 2×2 block (ITU-R BT.709-6 Table
// 3). An odd width or height is padded to even with black (Y 16, Cb = Cr = 128), as ffmpeg's
// "pad" filter would.
#pragma once

#include <cstdint>
#include <vector>

namespace fasp::render::internal {

/// Even-padded size of a w × h frame's planes.
inline int EvenUp(int n) {
  return n + (n & 1);
}

/// Converts rgb (w × h × 3, top row first) into out: the Y plane (W × H), then Cb and Cr
/// ((W/2) × (H/2) each), W, H = EvenUp(w), EvenUp(h); out is resized.
void RgbToYuv420Bt709(const std::uint8_t* rgb, int w, int h, std::vector<std::uint8_t>& out);

}  // namespace fasp::render::internal
