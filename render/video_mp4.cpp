// H.264 MP4 through the ffmpeg program (see video_mp4.h). ffmpeg runs through posix_spawnp
// with an argument vector (no shell, so any path is safe), its messages into a temporary
// log that is quoted when it fails; stdin is /dev/null (EncodeMp4) or a pipe carrying raw
// yuv420p frames (Mp4Writer converts each RGB frame, render/yuv420_internal.h), written with SIGPIPE blocked
// in the writing thread so a dead ffmpeg is an error message, not a killed process.
#include "render/video_mp4.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <unistd.h>

#include "render/render_error.h"
#include "render/yuv420_internal.h"

extern char** environ;

namespace fasp::render {

namespace {

namespace fs = std::filesystem;

/// Starts argv[0] (searched on PATH) with stdout+stderr into `log` and stdin from
/// /dev/null, or from a new pipe whose write end is returned in *stdin_fd. Returns the
/// pid, or -1 with *errno_out set.
pid_t Spawn(const std::vector<std::string>& args, const fs::path& log, int* stdin_fd, int* errno_out) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int fds[2] = {-1, -1};
  if (stdin_fd != nullptr && ::pipe2(fds, O_CLOEXEC) != 0) {
    *errno_out = errno;
    return -1;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (stdin_fd != nullptr) {
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);  // dup2 clears close-on-exec on fd 0
  } else {
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  }
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (stdin_fd != nullptr) ::close(fds[0]);
  if (rc != 0) {
    if (stdin_fd != nullptr) ::close(fds[1]);
    *errno_out = rc;
    return -1;
  }
  if (stdin_fd != nullptr) *stdin_fd = fds[1];
  return pid;
}

/// Waits for pid; its exit status, or 128 + signal.
int Wait(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string FrameName(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05d.png", k);
  return name;
}

std::string FpsText(double fps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", fps);
  return buf;
}

void ValidateOptions(const Mp4Options& options) {
  if (!(options.fps > 0.0) || options.fps > 240.0) {
    throw std::invalid_argument("Mp4Options.fps = " + std::to_string(options.fps) + "; allowed (0, 240]");
  }
  if (options.crf < 0 || options.crf > 51) {
    throw std::invalid_argument("Mp4Options.crf = " + std::to_string(options.crf) + "; allowed 0..51");
  }
  static const char* kPresets[] = {"ultrafast", "superfast", "veryfast", "faster",  "fast",
                                   "medium",    "slow",      "slower",   "veryslow"};
  bool preset_ok = false;
  for (const char* p : kPresets) preset_ok = preset_ok || options.preset == p;
  if (!preset_ok) {
    throw std::invalid_argument("Mp4Options.preset = \"" + options.preset +
                                "\"; allowed ultrafast, superfast, veryfast, faster, fast, medium, slow, "
                                "slower, veryslow");
  }
}

/// The temporary and log names beside `out`; checks its folder and that ffmpeg exists.
void Prepare(const fs::path& out, fs::path* tmp, fs::path* log) {
  if (!FfmpegAvailable()) {
    throw RenderError("cannot write " + out.string() +
                      ": the ffmpeg program is not installed (Debian: apt-get install ffmpeg; "
                      "scripts/install-deps.sh)");
  }
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(dir))
    throw std::invalid_argument(out.string() + ": folder " + dir.string() + " does not exist");
  const std::string pid = std::to_string(::getpid());
  *tmp = dir / (out.filename().string() + ".tmp-" + pid);
  *log = dir / (out.filename().string() + ".log-" + pid);
}

/// The encoder half of the command line: H.264 (x264) in yuv420p at `fps`, tagged BT.709
/// limited range (what Mp4Writer's conversion produces and what EncodeMp4's scale filter is
/// told to produce: browsers assume BT.709 for untagged HD video anyway), MP4 with the index
/// up front, no metadata, into `tmp`. `filter`: the -vf chain, or empty for none.
void AppendEncoderArgs(std::vector<std::string>& args, const Mp4Options& o, const fs::path& tmp,
                       const std::string& filter) {
  if (!filter.empty()) {
    args.push_back("-vf");
    args.push_back(filter);
  }
  const std::vector<std::string> tail = {"-c:v",
                                         "libx264",
                                         "-preset",
                                         o.preset,
                                         "-crf",
                                         std::to_string(o.crf),
                                         "-pix_fmt",
                                         "yuv420p",
                                         "-colorspace",
                                         "bt709",
                                         "-color_primaries",
                                         "bt709",
                                         "-color_trc",
                                         "bt709",
                                         "-color_range",
                                         "tv",
                                         "-r",
                                         FpsText(o.fps),
                                         "-movflags",
                                         "+faststart",
                                         "-map_metadata",
                                         "-1",
                                         "-f",
                                         "mp4",
                                         tmp.string()};
  args.insert(args.end(), tail.begin(), tail.end());
}

/// After ffmpeg exited with `rc`: rename tmp to out, or throw with ffmpeg's message.
void Conclude(int rc, const fs::path& tmp, const fs::path& log, const fs::path& out) {
  const std::string message = ReadAll(log);
  std::error_code ec;
  fs::remove(log, ec);
  if (rc != 0) {
    fs::remove(tmp, ec);
    throw std::runtime_error("ffmpeg failed (exit " + std::to_string(rc) + ") writing " + out.string() +
                             (message.empty() ? std::string() : ": " + message));
  }
  fs::rename(tmp, out, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + out.string() + ": " + why);
  }
}

}  // namespace

bool FfmpegAvailable() {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir.assign(1, '.');  // (not = ".": GCC 12 warns -Wrestrict falsely there, PR 105329)
    const fs::path p = fs::path(dir) / "ffmpeg";
    if (::access(p.c_str(), X_OK) == 0) return true;
  }
  return false;
}

void EncodeMp4(const fs::path& frames_dir, int count, const fs::path& out, const Mp4Options& options) {
  ValidateOptions(options);
  if (count < 1)
    throw std::invalid_argument("EncodeMp4: count = " + std::to_string(count) + "; need >= 1 frame");
  for (int k = 0; k < count; ++k) {
    const fs::path f = frames_dir / FrameName(k);
    if (!fs::is_regular_file(f)) throw std::invalid_argument("EncodeMp4: missing frame " + f.string());
  }
  fs::path tmp, log;
  Prepare(out, &tmp, &log);
  std::vector<std::string> args = {"ffmpeg",
                                   "-nostdin",
                                   "-hide_banner",
                                   "-loglevel",
                                   "error",
                                   "-y",
                                   "-framerate",
                                   FpsText(options.fps),
                                   "-start_number",
                                   "0",
                                   "-i",
                                   (frames_dir / "frame_%05d.png").string(),
                                   "-frames:v",
                                   std::to_string(count)};
  // yuv420p needs even sizes: pad an odd edge by one (black) pixel, then convert with the
  // BT.709 matrix the output is tagged with.
  AppendEncoderArgs(args, options, tmp,
                    "pad=ceil(iw/2)*2:ceil(ih/2)*2,scale=out_color_matrix=bt709:out_range=tv");
  int err = 0;
  const pid_t pid = Spawn(args, log, nullptr, &err);
  if (pid < 0) throw RenderError("cannot start ffmpeg: " + std::system_category().message(err));
  Conclude(Wait(pid), tmp, log, out);
}

Mp4Writer::Mp4Writer(const fs::path& out, int width, int height, const Mp4Options& options)
    : out_(out), width_(width), height_(height) {
  ValidateOptions(options);
  if (width < 2 || height < 2 || width > 8192 || height > 8192) {
    throw std::invalid_argument("Mp4Writer: size " + std::to_string(width) + "x" + std::to_string(height) +
                                " outside 2x2 .. 8192x8192");
  }
  Prepare(out, &tmp_, &log_);
  std::vector<std::string> args = {
      "ffmpeg",
      "-hide_banner",
      "-loglevel",
      "error",
      "-y",
      "-f",
      "rawvideo",
      "-pix_fmt",
      "yuv420p",
      "-video_size",
      std::to_string(internal::EvenUp(width)) + "x" + std::to_string(internal::EvenUp(height)),
      "-framerate",
      FpsText(options.fps),
      "-i",
      "pipe:0"};
  AppendEncoderArgs(args, options, tmp_, "");
  int err = 0;
  pid_ = Spawn(args, log_, &fd_, &err);
  if (pid_ < 0) throw RenderError("cannot start ffmpeg: " + std::system_category().message(err));
}

Mp4Writer::~Mp4Writer() {
  if (pid_ >= 0) Abort();
}

void Mp4Writer::Abort() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (pid_ >= 0) {
    ::kill(pid_, SIGTERM);
    Wait(pid_);
  }
  pid_ = -1;
  std::error_code ec;
  fs::remove(tmp_, ec);
  fs::remove(log_, ec);
}

void Mp4Writer::Write(const Image& frame) {
  if (pid_ < 0) throw std::logic_error("Mp4Writer::Write after Finish");
  if (frame.width != width_ || frame.height != height_ ||
      frame.rgb.size() != static_cast<std::size_t>(width_) * height_ * 3) {
    throw std::invalid_argument("Mp4Writer: frame " + std::to_string(frame.width) + "x" +
                                std::to_string(frame.height) + ", the video is " + std::to_string(width_) +
                                "x" + std::to_string(height_));
  }
  // SIGPIPE blocked in this thread only: a dead ffmpeg gives EPIPE, cleared below.
  sigset_t pipe_set, old_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_set);
  internal::RgbToYuv420Bt709(frame.rgb.data(), width_, height_, yuv_);
  const std::uint8_t* p = yuv_.data();
  std::size_t left = yuv_.size();
  int write_errno = 0;
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      write_errno = errno;
      break;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (write_errno == EPIPE) {
    const timespec zero{0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);  // consume the pending SIGPIPE
  }
  pthread_sigmask(SIG_SETMASK, &old_set, nullptr);
  if (write_errno != 0) {
    ::close(fd_);
    fd_ = -1;
    const int rc = Wait(pid_);
    pid_ = -1;
    const std::string message = ReadAll(log_);
    std::error_code ec;
    fs::remove(tmp_, ec);
    fs::remove(log_, ec);
    throw std::runtime_error("ffmpeg stopped reading frames for " + out_.string() + " (exit " +
                             std::to_string(rc) + ", " + std::strerror(write_errno) + ")" +
                             (message.empty() ? "" : ": " + message));
  }
  ++frames_;
}

int Mp4Writer::Finish() {
  if (pid_ < 0) throw std::logic_error("Mp4Writer::Finish called twice");
  ::close(fd_);
  fd_ = -1;
  const int rc = Wait(pid_);
  pid_ = -1;
  if (frames_ == 0 && rc == 0) {
    std::error_code ec;
    fs::remove(tmp_, ec);
    fs::remove(log_, ec);
    throw std::invalid_argument("Mp4Writer: no frames written for " + out_.string());
  }
  Conclude(rc, tmp_, log_, out_);
  return frames_;
}

}  // namespace fasp::render
