#include "eval/video.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "common/error.h"
#include "draw/plot.h"

namespace a2b::eval {

namespace {

// `text` in single quotes for /bin/sh (the CLI's io_guard has the same rule; eval may not use cli/).
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

void write_skeleton_video(const std::string& path, const std::vector<float>& pred, const std::vector<float>& truth,
                          int64_t T, const std::string& audio, double seconds) {
  const int W = 960, H = 540;
  const int frames = static_cast<int>(std::min<double>(seconds, T / 96.0) * 24);
  const std::string tmp = path + ".tmp.mp4";
  char duration[32];
  std::snprintf(duration, sizeof duration, "%.2f", frames / 24.0);
  std::string cmd = "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s 960x540 -r 24 -i - ";
  if (!audio.empty()) cmd += "-i " + quoted(audio) + " -c:a aac -b:a 64k ";
  cmd += std::string("-t ") + duration + " -c:v libx264 -preset veryfast -crf 32 -pix_fmt yuv420p " + quoted(tmp);
  FILE* pipe = popen(cmd.c_str(), "w");
  if (!pipe) throw Error("cannot start ffmpeg for " + path);
  for (int k = 0; k < frames; ++k) {
    draw::Canvas cv(W, H, 0xFFFFFF);
    const int64_t s = std::min<int64_t>(T - 1, k * 4);
    draw::draw_skeleton(cv, truth.data() + s * 100, 0.5, 0xD02020, 2);
    draw::draw_skeleton(cv, pred.data() + s * 100, 0.5, 0x10A010, 2);
    cv.text(10, 10, "GREEN PREDICTION  RED TRUTH", 0x000000, 2);
    std::fwrite(cv.rgb.data(), 1, cv.rgb.size(), pipe);
  }
  if (pclose(pipe) != 0) throw Error("ffmpeg failed writing " + tmp);
  std::filesystem::rename(tmp, path);
}

}  // namespace a2b::eval
