// Per-run video frames one PNG per frame of simulated
// time, rendered in parallel (one OSMesa context per worker thread), byte-identical for
// any job count. Frames are drawn from scene data (scene::FrameSource, e.g.
// scene::RunFrameSource over a run log).
#pragma once

#include <filesystem>

#include "render/figure.h"
#include "render/image.h"
#include "scene/scene.h"

namespace fasp::render {

struct FrameOptions {
  int width_px = 1280;
  int height_px = 720;
  /// Frames per second of simulated time.
  double fps = 30.0;
  /// Worker threads; <= 0 means all cores.
  int jobs = 0;
  /// Write the PNG frames into the folder (false: only the video).
  bool png = true;
  /// How the PNG frames are encoded. Assumption: the run-length deflate with the "up"
  /// filter — much less encoding CPU than libdeflate level 2 on our frames for somewhat more
  /// bytes (bench/render_bench.cpp, BM_PngEncode; docs/build_and_speed_notes.md), to keep a
  /// frame within its time budget.
  PngOptions png_options{.filter = 2, .run_length = true};
  /// Also stream the frames, in order, into this H.264 MP4 (render/video_mp4.h, x264
  /// preset and CRF of Mp4Options); "" = no video. The bytes of the PNGs do not change.
  std::filesystem::path video;
};

/// Writes dir/frame_00000.png ... for the whole run (and the video); returns the number of
/// frames. Byte-identical PNGs, and the same video stream, for any job count.
/// Each frame: the road ahead coloured by true friction with the GP envelopes, ego (and
/// lead) drawn to scale with speed and force arrows, the current MPC prediction and tail
/// bound, live traces of speed and acceleration so far, and a header with time, position,
/// speed, mode and risk. The log behind `frames` was recorded with plans.
int WriteRunFrames(const scene::FrameSource& frames, const std::filesystem::path& dir,
                   const FrameOptions& options);

/// The figure of one frame (what WriteRunFrames renders), for benchmarks and tests.
Figure FrameFigure(const scene::FrameScene& scene, const FrameOptions& options);

}  // namespace fasp::render
