// Pipelined PNG output (see async_png_writer.h).
#include "render/async_png_writer.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace fasp::render {

AsyncPngWriter::AsyncPngWriter(const PngOptions& options) : options_(options) {
  // Validate the options now (EncodePng would only report them on the worker thread).
  if (options_.deflate_level < 0 || options_.deflate_level > 12 || options_.filter < -1 ||
      options_.filter > 4) {
    EncodePng(Image{1, 1, {0, 0, 0}}, options_);  // throws std::invalid_argument naming the field
  }
  thread_ = std::thread([this] { Loop(); });
}

AsyncPngWriter::~AsyncPngWriter() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    WaitIdleLocked(lock);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void AsyncPngWriter::WaitIdleLocked(std::unique_lock<std::mutex>& lock) {
  cv_.wait(lock, [this] { return !path_.has_value(); });
}

void AsyncPngWriter::Submit(std::filesystem::path path, Image image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    EncodePng(image, options_);  // throws std::invalid_argument with the sizes
  }
  std::unique_lock<std::mutex> lock(mutex_);
  WaitIdleLocked(lock);
  if (error_) {
    std::exception_ptr e = std::exchange(error_, nullptr);
    std::rethrow_exception(e);
  }
  path_ = std::move(path);
  image_ = std::move(image);
  lock.unlock();
  cv_.notify_all();
}

void AsyncPngWriter::Finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  WaitIdleLocked(lock);
  if (error_) {
    std::exception_ptr e = std::exchange(error_, nullptr);
    std::rethrow_exception(e);
  }
}

void AsyncPngWriter::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || path_.has_value(); });
    if (!path_) return;  // stop_ with nothing in flight
    const std::filesystem::path path = *path_;
    Image image = std::move(image_);
    lock.unlock();
    std::exception_ptr error;
    try {
      WritePng(path, image, options_);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error && !error_) error_ = error;
    path_.reset();
    cv_.notify_all();
  }
}

}  // namespace fasp::render
