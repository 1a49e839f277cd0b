#include "tools/video.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "tools/renderer.hpp"
#include "tools/scene_view.hpp"

namespace safehands::tools {

namespace {

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

int write_video(const std::string& path, const Model& m, const Replay& r, const VideoOptions& o) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".mp4" && ext != ".gif") throw std::invalid_argument(path + ": a video must end in .mp4 or .gif");
  if (o.every < 1) throw std::invalid_argument("--every must be at least 1");
  if (r.frames == 0) throw std::invalid_argument(path + ": the recording has no frames");
  // H.264 with yuv420p needs even sizes
  const int width = o.width & ~1, height = o.height & ~1;
  const double fps = r.control_hz / o.every;
  const std::string tmp = path + ".partial" + ext;
  const std::string encoder =
      ext == ".mp4" ? "-c:v libx264 -pix_fmt yuv420p -preset medium -crf 23 -movflags +faststart"
                    : "-vf \"split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse=dither=bayer:bayer_scale=4\" "
                      "-loop 0";
  const std::string command = "ffmpeg -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " + std::to_string(width) +
                              "x" + std::to_string(height) + " -r " + std::to_string(fps) + " -i - " + encoder + " " +
                              quoted(tmp);
  FILE* pipe = popen(command.c_str(), "w");
  if (!pipe) throw std::runtime_error(path + ": cannot start ffmpeg (is the ffmpeg package installed?)");
  // one camera for the whole clip, fitted to the first frame, so the view does not jump
  const Camera camera = fit_camera(m, replay_frame(m, r, 0), scene_view_direction(task_from_name(r.task)), 40);
  int written = 0;
  bool ok = true;
  for (int f = 0; f < r.frames && ok; f += o.every, ++written) {
    const Image image = render(m, replay_frame(m, r, f), camera, width, height);
    ok = std::fwrite(image.rgb.data(), 1, image.rgb.size(), pipe) == image.rgb.size();
  }
  const int status = pclose(pipe);
  if (!ok || status != 0) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(path + ": ffmpeg failed (exit status " + std::to_string(status) +
                             "; is the ffmpeg package installed?)");
  }
  std::filesystem::rename(tmp, path);
  return written;
}

}  // namespace safehands::tools
