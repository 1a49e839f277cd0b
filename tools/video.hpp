// Videos of recorded episodes: each frame drawn by the ray caster (tools/renderer.hpp) and piped
// as raw RGB to ffmpeg, which encodes H.264 MP4 (yuv420p, plays in browsers) or a GIF with a
// palette computed from the whole clip.
#pragma once

#include <string>

#include "tools/replay.hpp"

namespace safehands::tools {

struct VideoOptions {
  int width = 480, height = 320;
  int every = 2;  // draw every k-th control step
};

// Writes `path` (.mp4 or .gif; the extension picks the encoder), played back in real time. Throws,
// naming the file, when the extension is neither, ffmpeg is missing or fails; the file is written
// to a temporary name and renamed, so a failure leaves no partial video.
// Returns the number of frames written.
int write_video(const std::string& path, const Model& model, const Replay& replay, const VideoOptions& options);

}  // namespace safehands::tools
