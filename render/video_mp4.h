// H.264 MP4 videos of frame sequences: frames streamed from memory while they
// render (Mp4Writer, what WriteRunFrames uses) or the PNGs frame_00000.png ... on disk
// (EncodeMp4), assembled by the ffmpeg program (Debian package `ffmpeg`,
// libx264) into yuv420p H.264 in an MP4 container with the index at the front (plays in a
// browser's <video> while loading). Written atomically: `<out>.tmp-<pid>`, then rename.
// No paper equations.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "render/image.h"

namespace fasp::render {

struct Mp4Options {
  /// Frames per second of the video (the frames' simulated-time rate). (0, 240].
  double fps = 30.0;
  /// x264 constant rate factor (0 lossless .. 51 worst). Assumption: 20 — with the
  /// ultrafast preset below, the report's videos are closer to their PNGs (RGB PSNR) than
  /// "veryfast" at x264's default 23 (docs/build_and_speed_notes.md). 0..51.
  int crf = 20;
  /// x264 preset. Assumption: "ultrafast" — much less encoder CPU than "veryfast" on our
  /// plot frames for larger files, since x264 is a large part of the CPU of `fasp paper`'s
  /// frames stage (docs/build_and_speed_notes.md). One of x264's preset names.
  std::string preset = "ultrafast";
};

/// True when an `ffmpeg` executable is on PATH.
bool FfmpegAvailable();

/// Streams frames straight from memory into ffmpeg (raw yuv420p on its stdin, converted here
/// with the BT.709 matrix: no PNG decoding, no swscale conversion in ffmpeg)
/// and writes the MP4 atomically on Finish. Frames must be written in order, all of the
/// size given at construction. One writer per video; not thread-safe.
class Mp4Writer {
 public:
  /// Starts ffmpeg writing `<out>.tmp-<pid>`. Throws like EncodeMp4 (RenderError without
  /// ffmpeg, std::invalid_argument for bad options, sizes or a missing folder).
  Mp4Writer(const std::filesystem::path& out, int width, int height, const Mp4Options& options = {});
  /// Abandons an unfinished video: ffmpeg is stopped and the temporary removed.
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  /// Appends one frame (RGB, width × height). Throws std::invalid_argument for another size,
  /// std::runtime_error with ffmpeg's message if it has failed.
  void Write(const Image& frame);
  /// Closes the stream, waits for ffmpeg and renames the file into place; returns the
  /// number of frames written. Throws std::runtime_error with ffmpeg's message on failure.
  int Finish();

 private:
  void Abort();
  std::filesystem::path out_, tmp_, log_;
  int width_ = 0, height_ = 0;
  int fd_ = -1;  // write end of ffmpeg's stdin
  int pid_ = -1;
  int frames_ = 0;
  std::vector<std::uint8_t> yuv_;  // the frame converted to yuv420p (allocated once)
};

/// Encodes frames_dir/frame_00000.png .. frame_<count-1>.png into `out`. Throws
/// RenderError when ffmpeg is not installed, std::invalid_argument for bad options or a
/// missing frame (naming it), std::runtime_error with ffmpeg's own message when it fails.
/// No partial `out` is left behind on failure.
void EncodeMp4(const std::filesystem::path& frames_dir, int count, const std::filesystem::path& out,
               const Mp4Options& options = {});

}  // namespace fasp::render
