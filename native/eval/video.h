// The evaluation's skeleton video: prediction green over truth red, frames
// drawn by draw/, encoded by ffmpeg with the piece's audio.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace a2b::eval {

// The first `seconds` of keypoints [T × 100] (96 Hz) at 24 fps, 960 × 540, to
// `path` (through a temporary renamed into place); throws Error when ffmpeg fails.
void write_skeleton_video(const std::string& path, const std::vector<float>& pred, const std::vector<float>& truth,
                          int64_t T, const std::string& audio, double seconds);

}  // namespace a2b::eval
