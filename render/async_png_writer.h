// Pipelined PNG output for frame sequences: encodes and writes one PNG on its
// own thread while the caller renders the next frame. The bytes of each file are those of
// WritePng(path, image, options) — the pipeline changes when a frame is encoded, never
// what is written. No paper equations.
#pragma once

#include <condition_variable>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "render/image.h"

namespace fasp::render {

class AsyncPngWriter {
 public:
  explicit AsyncPngWriter(const PngOptions& options = {});
  /// Waits for the frame in flight; an error it raised is dropped (call Finish to see it).
  ~AsyncPngWriter();
  AsyncPngWriter(const AsyncPngWriter&) = delete;
  AsyncPngWriter& operator=(const AsyncPngWriter&) = delete;

  /// Waits until the previous frame is written, rethrows its error if it failed, then hands
  /// this frame to the encoder thread and returns (frame k encodes while k+1 renders).
  /// Validates the image and options first (std::invalid_argument, as EncodePng).
  void Submit(std::filesystem::path path, Image image);
  /// Waits until every submitted frame is written; rethrows the first error.
  void Finish();

 private:
  void Loop();
  void WaitIdleLocked(std::unique_lock<std::mutex>& lock);

  PngOptions options_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<std::filesystem::path> path_;  // the frame in flight (set = busy)
  Image image_;
  std::exception_ptr error_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace fasp::render
