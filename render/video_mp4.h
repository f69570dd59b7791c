// H.264 MP4 videos of frame sequences (issue 15 §3): the frames frame_00000.png ...
// written by WriteRunFrames, assembled by the ffmpeg program (Debian package `ffmpeg`,
// libx264) into yuv420p H.264 in an MP4 container with the index at the front (plays in a
// browser's <video> while loading). Written atomically: `<out>.tmp-<pid>`, then rename.
// No paper equations.
#pragma once

#include <filesystem>
#include <string>

namespace fasp::render {

struct Mp4Options {
  /// Frames per second of the video (the frames' simulated-time rate). (0, 240].
  double fps = 30.0;
  /// x264 constant rate factor (0 lossless .. 51 worst). Assumption: 23, x264's default,
  /// visually clean for flat-colour plots. 0..51.
  int crf = 23;
  /// x264 preset. Assumption: "veryfast" — ~4× faster than the default "medium" on our
  /// plot frames at a slightly larger file (bench/render_bench.cpp, BM_Mp4), which keeps
  /// `fasp paper` quick. One of x264's preset names.
  std::string preset = "veryfast";
};

/// True when an `ffmpeg` executable is on PATH.
bool FfmpegAvailable();

/// Encodes frames_dir/frame_00000.png .. frame_<count-1>.png into `out`. Throws
/// RenderError when ffmpeg is not installed, std::invalid_argument for bad options or a
/// missing frame (naming it), std::runtime_error with ffmpeg's own message when it fails.
/// No partial `out` is left behind on failure.
void EncodeMp4(const std::filesystem::path& frames_dir, int count, const std::filesystem::path& out,
               const Mp4Options& options = {});

}  // namespace fasp::render
