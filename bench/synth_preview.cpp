// Draws frames of a take (OpenPose JSON from a2b synth) as PNG contact sheet,
// for looking at the synthetic performer:
//   build/synth_preview TAKE_DIR OUT.png [FIRST_FRAME] [STEP]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "draw/plot.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: synth_preview TAKE_DIR OUT.png [FIRST] [STEP]\n");
    return 2;
  }
  const int first = argc > 3 ? std::atoi(argv[3]) : 0, step = argc > 4 ? std::atoi(argv[4]) : 12;
  a2b::draw::Canvas cv(4 * 480, 2 * 270, 0xFFFFFF);
  for (int i = 0; i < 8; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/pose/frame_%012d_keypoints.json", first + i * step);
    std::ifstream in(std::string(argv[1]) + name);
    if (!in) break;
    std::stringstream ss;
    ss << in.rdbuf();
    const auto j = nlohmann::json::parse(ss.str());
    for (const auto& p : j["people"]) {
      std::vector<float> xy(100);
      const auto& pose = p["pose_keypoints_2d"];
      const auto& r = p["hand_right_keypoints_2d"];
      const auto& l = p["hand_left_keypoints_2d"];
      for (int k = 0; k < 8; ++k) xy[2 * k] = pose[3 * k], xy[2 * k + 1] = pose[3 * k + 1];
      for (int k = 0; k < 21; ++k) {
        xy[2 * (8 + k)] = r[3 * k], xy[2 * (8 + k) + 1] = r[3 * k + 1];
        xy[2 * (29 + k)] = l[3 * k], xy[2 * (29 + k) + 1] = l[3 * k + 1];
      }
      const int ox = (i % 4) * 480, oy = (i / 4) * 270;
      for (auto& v : xy) v *= 0.25f;
      for (int k = 0; k < 50; ++k) xy[2 * k] += ox, xy[2 * k + 1] += oy;
      a2b::draw::draw_skeleton(cv, xy.data(), 1.0, 0x008800, 1);
    }
  }
  cv.write_png(argv[2]);
  return 0;
}
