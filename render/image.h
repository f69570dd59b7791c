// An 8-bit RGB image (rows top to bottom) and its PNG encoding/decoding: a small PNG writer
// (IHDR, one IDAT, IEND; a fixed row filter) whose zlib stream and CRCs come from libdeflate,
// stb_image to decode; atomic file writes (`<name>.tmp-<pid>` then rename). On our frames
// libdeflate is not faster than zlib's compress2 at level 1 (bench/render_bench.cpp,
// BM_PngEncode: level 2 about as fast, level 1 slower) but gives smaller files and,
// unlike stb_image_write, needs no process-global options, so frames encode concurrently.
// Video frames use PngOptions::run_length instead (our run-length deflate, much
// less CPU than libdeflate level 2 for more bytes; docs/build_and_speed_notes.md). No paper
// equations.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace fasp::render {

struct Image {
  int width = 0;
  int height = 0;
  /// width × height × 3 bytes, row-major, top row first.
  std::vector<std::uint8_t> rgb;

  const std::uint8_t* Pixel(int x, int y) const {
    return rgb.data() + 3 * (static_cast<std::size_t>(y) * width + x);
  }
};

struct PngOptions {
  /// libdeflate compression level (0 = stored, 12 = smallest). Default 2: the fastest level
  /// on our frames, faster than 1 (bench/render_bench.cpp, BM_PngEncode). 0..12.
  int deflate_level = 2;
  /// PNG filter forced on every row: 0 none, 1 sub, 2 up, 3 average, 4 Paeth; -1 chooses
  /// per row the filter with the smallest sum of |signed bytes| (slower). Default "up" (2),
  /// measured smallest-for-speed on figures (bench/render_bench.cpp).
  int filter = 2;
  /// true: compress with our run-length deflate (render/run_length_deflate_internal.h:
  /// matches one pixel back only, dynamic Huffman codes) instead of libdeflate, and
  /// deflate_level is not used. Several times faster on plot frames for larger files
  /// (bench/render_bench.cpp, BM_PngEncode); what video frames use (FrameOptions::png_options).
  bool run_length = false;
};

/// PNG bytes of the image. Deterministic: the same image and options give the same bytes
/// on any thread (no time stamps or text chunks). Thread-safe. Throws
/// std::invalid_argument for an empty/inconsistent image or bad options.
std::vector<std::uint8_t> EncodePng(const Image& image, const PngOptions& options = {});

/// Writes bytes to `path` atomically: `<path>.tmp-<pid>` then rename. Throws
/// std::runtime_error naming the path on any I/O failure (the temporary is removed).
void WriteFileAtomic(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes);

/// EncodePng + WriteFileAtomic.
void WritePng(const std::filesystem::path& path, const Image& image, const PngOptions& options = {});

/// Decodes PNG bytes to RGB (alpha dropped). Throws std::runtime_error with stb's reason.
Image DecodePng(const std::vector<std::uint8_t>& bytes);
/// Reads and decodes a PNG file. Throws std::runtime_error naming the path.
Image ReadPng(const std::filesystem::path& path);

}  // namespace fasp::render
