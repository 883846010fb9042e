// Limits on what a2b reads, checked before anything is allocated from a size
// that a file declares (docs/limits.md lists each with its message and where it
// is enforced). A file beyond one is refused with one sentence naming the file
// and the limit; no limit is meant to stop a real recording, model, take, score
// or rig, only to keep a few bytes of header from asking for gigabytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace a2b::limits {

constexpr uint64_t kMiB = uint64_t(1) << 20;

// --- Audio (native/audio) -------------------------------------------------
// A 32-channel file is already an unusual multitrack export; the downmix keeps
// one energy accumulator per channel.
constexpr int kMaxChannels = 32;
// Below 4 kHz (2 kHz of bandwidth) little of the MFCC's 20 Hz-7.6 kHz filters
// is left; 768 kHz is the highest rate audio interfaces record.
constexpr double kMinSampleRate = 4000;
constexpr double kMaxSampleRate = 768000;
// 4 hours: the mono 44.1 kHz floats alone are 2.5 GB.
constexpr double kMaxAudioSeconds = 4 * 3600;
// The decoded buffer is sized from the header's frame count only up to this
// many frames per byte of file: no real codec at a usable bitrate packs more
// (Opus at 6 kbit/s: 64; FLAC of music: about 1), so a tiny file that declares
// hours cannot reserve gigabytes. Beyond it the buffer grows as frames are
// actually decoded (FLAC of pure silence can exceed it and still loads).
constexpr int64_t kTrustedFramesPerByte = 64;

// --- Model files (native/model) -------------------------------------------
// The largest network a2b accepts (hidden 4096) is 280 MB of weights.
constexpr uint64_t kMaxModelFileBytes = 512 * kMiB;
// An a2b model's header is about 3 KB (12 tensors and the metadata); parsing
// JSON takes about ten times its length in memory.
constexpr uint64_t kMaxSafetensorsHeaderBytes = 4 * kMiB;
// a2b's tensors have one or two dimensions.
constexpr size_t kMaxTensorRank = 8;
// LSTM width: the packed network holds the weights twice; 4096 is 20 times
// the paper's 200.
constexpr int64_t kMaxHidden = 4096;

// --- JSON documents (rigs, bone maps, take sidecars, OpenPose frames) -----
// a2b's own documents nest at most 6 levels; the JSON library's printing and
// comparison recurse once per level.
constexpr int kMaxJsonDepth = 64;
// The shipped rigs are 25 KB, bone maps 2 KB, sidecars 1 KB, and an OpenPose
// frame of 64 people with face and hands 400 KB; a dataset index holds about
// 150 bytes per sequence (64 MB: 400,000 sequences). Parsed JSON takes about
// ten times its text in memory.
constexpr uint64_t kMaxRigBytes = 4 * kMiB;
constexpr uint64_t kMaxBoneMapBytes = 1 * kMiB;
constexpr uint64_t kMaxSidecarBytes = 1 * kMiB;
constexpr uint64_t kMaxOpenPoseFrameBytes = 4 * kMiB;
constexpr uint64_t kMaxDatasetIndexBytes = 64 * kMiB;
// Each person of a frame becomes 600 bytes from as little as "{}," (3 bytes).
constexpr size_t kMaxPeoplePerFrame = 256;
// Frames of one take are numbered by their file names, and every number up to
// the highest gets a slot (about 660 bytes): 1,000,000 frames are 11.6 hours
// at 24 fps, 4.6 hours at 60 fps.
constexpr int64_t kMaxTakeFrames = 1'000'000;
// An OpenPose point further than this many image widths (heights) from the
// image's origin drops its frame ("absurd_coordinates"): no detector puts one there.
constexpr float kMaxCoordinateImageMultiple = 10;
// Rig arrays: the shipped rigs have 51 bones, 61 shapes and 2 props; IK and
// export cost grow with every bone and shape.
constexpr size_t kMaxRigBones = 1024;
constexpr size_t kMaxRigShapes = 4096;
constexpr size_t kMaxRigProps = 64;
constexpr size_t kMaxBoneMapPrefixes = 64;

// --- MIDI (native/synth) ----------------------------------------------------
// A solo piano piece is 10-200 KB; the largest MIDI files of real music are a
// few MB.
constexpr uint64_t kMaxMidiBytes = 16 * kMiB;
// Note, controller and tempo events kept (40 bytes each): 4 million is a
// four-hour piece at 275 events per second.
constexpr size_t kMaxMidiEvents = 4'000'000;
// A score is rendered to audio and performed at 24 fps: the audio limit.
constexpr double kMaxScoreSeconds = kMaxAudioSeconds;

// --- .npy arrays (native/common/npy) --------------------------------------
constexpr uint64_t kMaxNpyHeaderBytes = 1 * kMiB;
constexpr size_t kMaxNpyRank = 8;

}  // namespace a2b::limits

namespace a2b {

// Reads the whole file at `path` when it is a regular file of at most
// `max_bytes`. Otherwise returns false with `why` set to what is wrong, for the
// caller to throw as its own error: "cannot open the rig file", or "is 5000000
// bytes; a2b reads rig files of at most 4194304 bytes". `what` names the kind
// of file ("rig", "MIDI").
bool read_whole_file(const std::string& path, uint64_t max_bytes, const char* what, std::string& out,
                     std::string& why);

// Why a JSON text is refused before it is parsed, or "" when it is within the
// limits: longer than `max_bytes`, or arrays and objects nested deeper than
// limits::kMaxJsonDepth. Strings are skipped; the text need not be valid JSON
// (the parser judges that).
std::string json_limit_breach(const std::string& text, uint64_t max_bytes, const char* what);

}  // namespace a2b
