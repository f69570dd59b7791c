// H.264 MP4 through the ffmpeg program (see video_mp4.h). ffmpeg runs through posix_spawnp
// with an argument vector (no shell, so any path is safe), stdin from /dev/null, its
// messages into a temporary log that is quoted when it fails.
#include "render/video_mp4.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "render/render_error.h"

extern char** environ;

namespace fasp::render {

namespace {

namespace fs = std::filesystem;

/// Runs argv[0] (searched on PATH) with stdin from /dev/null and stdout+stderr into
/// `log`. Returns the exit status, or -1 when it could not be started (errno_out set).
int Spawn(const std::vector<std::string>& args, const fs::path& log, int* errno_out) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    *errno_out = rc;
    return -1;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      *errno_out = errno;
      return -1;
    }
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

}  // namespace

bool FfmpegAvailable() {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    const fs::path p = fs::path(dir) / "ffmpeg";
    if (::access(p.c_str(), X_OK) == 0) return true;
  }
  return false;
}

void EncodeMp4(const fs::path& frames_dir, int count, const fs::path& out, const Mp4Options& options) {
  if (!(options.fps > 0.0) || options.fps > 240.0) {
    throw std::invalid_argument("Mp4Options.fps = " + std::to_string(options.fps) + "; allowed (0, 240]");
  }
  if (options.crf < 0 || options.crf > 51) {
    throw std::invalid_argument("Mp4Options.crf = " + std::to_string(options.crf) + "; allowed 0..51");
  }
  static const char* kPresets[] = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                   "medium",    "slow",      "slower",   "veryslow"};
  bool preset_ok = false;
  for (const char* p : kPresets) preset_ok = preset_ok || options.preset == p;
  if (!preset_ok) {
    throw std::invalid_argument("Mp4Options.preset = \"" + options.preset +
                                "\"; allowed ultrafast, superfast, veryfast, faster, fast, medium, slow, "
                                "slower, veryslow");
  }
  if (count < 1) throw std::invalid_argument("EncodeMp4: count = " + std::to_string(count) + "; need >= 1 frame");
  for (int k = 0; k < count; ++k) {
    const fs::path f = frames_dir / FrameName(k);
    if (!fs::is_regular_file(f)) throw std::invalid_argument("EncodeMp4: missing frame " + f.string());
  }
  if (!FfmpegAvailable()) {
    throw RenderError("cannot write " + out.string() +
                      ": the ffmpeg program is not installed (Debian: apt-get install ffmpeg; "
                      "scripts/install-deps.sh)");
  }
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw std::invalid_argument(out.string() + ": folder " + dir.string() + " does not exist");
  const std::string pid = std::to_string(::getpid());
  const fs::path tmp = dir / (out.filename().string() + ".tmp-" + pid);
  const fs::path log = dir / (out.filename().string() + ".log-" + pid);
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.17g", options.fps);
  const std::vector<std::string> args = {
      "ffmpeg", "-nostdin", "-hide_banner", "-loglevel", "error", "-y",
      "-framerate", fps, "-start_number", "0", "-i", (frames_dir / "frame_%05d.png").string(),
      "-frames:v", std::to_string(count),
      // yuv420p needs even sizes; pad an odd edge by one pixel.
      "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", options.preset,
      "-crf", std::to_string(options.crf), "-pix_fmt", "yuv420p", "-r", fps,
      "-movflags", "+faststart", "-map_metadata", "-1", "-f", "mp4", tmp.string()};
  int err = 0;
  const int rc = Spawn(args, log, &err);
  std::string message = ReadAll(log);
  std::error_code ec;
  fs::remove(log, ec);
  if (rc != 0) {
    fs::remove(tmp, ec);
    if (rc < 0) throw RenderError("cannot start ffmpeg: " + std::system_category().message(err));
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

}  // namespace fasp::render
