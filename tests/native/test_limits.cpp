// The limits of native/common/limits.h (docs/limits.md): each one refuses a
// file beyond it with its own sentence, before anything is allocated from the
// size the file declares. Files are built in memory (or as sparse files) from
// a few bytes of header, the way an attacker or a broken exporter would.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "audio/audio.h"
#include "common/error.h"
#include "common/limits.h"
#include "common/npy.h"
#include "dataset/ingest.h"
#include "model/safetensors.h"
#include "rig/rig.h"
#include "synth/score.h"
#include "train/dataset.h"

using namespace a2b;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The message of the a2b::Error that `f` throws; "" when it throws none.
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_REFUSED(call, text)                                                          \
  do {                                                                                      \
    const std::string m = message_of([&] { call; });                                        \
    EXPECT_NE(m.find(text), std::string::npos) << "message: \"" << m << "\"\nexpected: " << (text); \
  } while (0)

std::string root() {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind("/tests/"));
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("a2b_test_limits_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

void write_file(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A file of `size` bytes that takes no disk space (all zeros).
void write_sparse(const fs::path& p, uint64_t size) {
  std::ofstream(p, std::ios::binary).close();
  fs::resize_file(p, size);
}

std::string le(uint64_t v, int bytes) {
  std::string s;
  for (int i = 0; i < bytes; ++i) s += char((v >> (8 * i)) & 0xFF);
  return s;
}
std::string be(uint64_t v, int bytes) {
  std::string s;
  for (int i = bytes - 1; i >= 0; --i) s += char((v >> (8 * i)) & 0xFF);
  return s;
}

std::string nested(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

// --- audio ---------------------------------------------------------------

// A 16-bit PCM WAV of `frames` zero frames.
std::string wav(int channels, int rate, int frames) {
  const uint32_t data = uint32_t(frames) * channels * 2;
  return "RIFF" + le(36 + data, 4) + "WAVEfmt " + le(16, 4) + le(1, 2) + le(channels, 2) + le(rate, 4) +
         le(uint64_t(rate) * channels * 2, 4) + le(channels * 2, 2) + le(16, 2) + "data" + le(data, 4) +
         std::string(data, '\0');
}

// A FLAC file of nothing but its STREAMINFO, declaring `samples` samples of
// 16-bit mono at `rate`: a few bytes that claim hours.
std::string flac_header(int rate, uint64_t samples) {
  std::string s = "fLaC";
  s += char(0x80), s += be(34, 3);         // last metadata block: STREAMINFO, 34 bytes
  s += be(4096, 2) + be(4096, 2);          // block sizes
  s += be(0, 3) + be(0, 3);                // frame sizes unknown
  s += be((uint64_t(rate) << 44) | (uint64_t(0) << 41) | (uint64_t(15) << 36) | samples, 8);
  return s + std::string(16, '\0');        // MD5 unknown
}

Audio load(const std::string& bytes, const AudioOptions& o = {}) {
  return load_audio_from_memory(bytes.data(), bytes.size(), "x.wav", o);
}

}  // namespace

TEST(Limits, AudioChannelsAndSampleRate) {
  EXPECT_NO_THROW(load(wav(32, 44100, 100)));
  EXPECT_REFUSED(load(wav(33, 44100, 100)), "x.wav: has 33 channels; a2b reads at most 32");
  EXPECT_REFUSED(load(wav(1, 3999, 100)), "x.wav: sample rate 3999 Hz is outside the supported range 4000-768000 Hz");
  EXPECT_REFUSED(load(wav(1, 768001, 100)), "sample rate 768001 Hz is outside the supported range");
}

TEST(Limits, AudioDurationFromTheHeaderBeforeDecoding) {
  // Five hours declared in 42 bytes.
  EXPECT_REFUSED(load(flac_header(44100, 5ull * 3600 * 44100)),
                 "x.wav: is 18000 s long; a2b reads at most 14400 s (4.0 hours)");
  AudioOptions o;
  o.limits.max_seconds = 1;
  EXPECT_REFUSED(load(wav(1, 8000, 16000), o), "x.wav: is 2 s long; a2b reads at most 1 s");
}

TEST(Limits, AudioHourDeclaredByATinyFileIsTruncatedNotAllocated) {
  // One hour within the limit, no audio at all: the buffer is sized from the
  // file's 42 bytes (limits::kTrustedFramesPerByte), and the read finds nothing.
  EXPECT_REFUSED(load(flac_header(44100, 3600ull * 44100)),
                 "x.wav: file is truncated (header declares 158760000 frames, 0 could be read)");
}

// --- model files -----------------------------------------------------------

namespace {

std::string safetensors(const std::string& header, const std::string& data) {
  return le(header.size(), 8) + header + data;
}

std::string parse_error(const std::string& bytes) {
  return message_of([&] { parse_safetensors(bytes, "m.safetensors"); });
}

}  // namespace

TEST(Limits, ModelFileSizeIsRefusedBeforeReading) {
  const fs::path p = scratch("huge.safetensors");
  write_sparse(p, limits::kMaxModelFileBytes + 1);
  EXPECT_REFUSED(read_safetensors(p.string()),
                 ": is 536870913 bytes; a2b reads model files of at most 536870912 bytes");
}

TEST(Limits, SafetensorsHeaderLengthAgainstLimitAndFile) {
  EXPECT_NE(parse_error(le(5 << 20, 8) + "{}").find(
                "m.safetensors: is not a safetensors file a2b reads (header length 5242880, expected 1 to 4194304 bytes)"),
            std::string::npos);
  EXPECT_NE(parse_error(le(1000, 8) + "{}").find(
                "m.safetensors: is truncated: the header needs 1000 bytes but the file has 2 after the length"),
            std::string::npos);
}

TEST(Limits, TensorRankAndShapeAgainstTheData) {
  const std::string rank9 = R"({"t":{"dtype":"F32","shape":[1,1,1,1,1,1,1,1,1],"data_offsets":[0,4]}})";
  EXPECT_NE(parse_error(safetensors(rank9, std::string(4, '\0')))
                .find("m.safetensors: tensor 't' has 9 dimensions; a2b reads at most 8"),
            std::string::npos);
  // A trillion values declared over 8 bytes: refused as the product is formed.
  const std::string big = R"({"t":{"dtype":"F32","shape":[1000000,1000000],"data_offsets":[0,8]}})";
  EXPECT_NE(parse_error(safetensors(big, std::string(8, '\0')))
                .find("m.safetensors: tensor 't' has shape [1000000,1000000], more values than the 8 bytes of data hold"),
            std::string::npos);
  // Dimensions whose product overflows 64 bits, hidden behind a zero.
  const std::string overflow =
      R"({"t":{"dtype":"F32","shape":[4294967296,4294967296,0],"data_offsets":[0,0]}})";
  EXPECT_NE(parse_error(safetensors(overflow, "")).find("more values than the 0 bytes of data hold"), std::string::npos);
}

TEST(Limits, SafetensorsHeaderAndFeatureMetadataDepth) {
  const std::string deep = R"({"__metadata__":{"a":"b"},"x":)" + nested(65) + "}";
  EXPECT_NE(parse_error(safetensors(deep, "")).find("m.safetensors: the header nests arrays and objects more than 64 levels deep"),
            std::string::npos);
  // Brackets inside strings do not count.
  const std::string in_string = R"({"__metadata__":{"a":")" + std::string(100, '[') + R"("}})";
  EXPECT_EQ(parse_error(safetensors(in_string, "")), "");
}

// --- rigs and bone maps ------------------------------------------------------

namespace {

json shipped_rig() {
  std::ifstream in(root() + "/rigs/pianist.json");
  return json::parse(in);
}

std::string rig_error(const std::string& text) {
  return message_of([&] { rig::parse_rig(text, "r.json"); });
}

std::string map_error(const std::string& text) {
  return message_of([&] { rig::parse_bone_map(text, "m.json"); });
}

}  // namespace

TEST(Limits, RigSizeAndDepth) {
  EXPECT_NE(rig_error(std::string(limits::kMaxRigBytes + 1, ' '))
                .find("r.json: the rig is 4194305 bytes of JSON; a2b reads at most 4194304"),
            std::string::npos);
  EXPECT_NE(rig_error(nested(65)).find("r.json: the rig nests arrays and objects more than 64 levels deep"),
            std::string::npos);
  const std::string at_limit = rig_error(nested(64));  // 64 levels are parsed, then refused as no rig
  EXPECT_TRUE(!at_limit.empty() && at_limit.find("levels deep") == std::string::npos) << at_limit;
  const fs::path p = scratch("huge_rig.json");
  write_sparse(p, limits::kMaxRigBytes + 1);
  EXPECT_REFUSED(rig::load_rig(p.string()), ": is 4194305 bytes; a2b reads rig files of at most 4194304 bytes");
}

TEST(Limits, RigArrays) {
  json j = shipped_rig();
  j["bones"] = json::array();
  for (int i = 0; i < 1025; ++i) j["bones"].push_back(json::object());
  EXPECT_NE(rig_error(j.dump()).find("r.json: bones has 1025 entries; a2b reads at most 1024"), std::string::npos);

  j = shipped_rig();
  while (j["mesh"].size() <= limits::kMaxRigShapes) j["mesh"].push_back(j["mesh"][0]);
  EXPECT_NE(rig_error(j.dump()).find("r.json: mesh has 4097 entries; a2b reads at most 4096"), std::string::npos);

  j = shipped_rig();
  json& shapes = j["props"][0]["shapes"];
  while (shapes.size() + j["mesh"].size() <= limits::kMaxRigShapes) shapes.push_back(shapes[0]);
  EXPECT_NE(rig_error(j.dump()).find("r.json: the mesh and the props have more than 4096 shapes"), std::string::npos);

  j = shipped_rig();
  while (j["props"].size() <= limits::kMaxRigProps) j["props"].push_back(j["props"][0]);
  EXPECT_NE(rig_error(j.dump()).find("r.json: props has 65 entries; a2b reads at most 64"), std::string::npos);
}

TEST(Limits, RigWholeNumbersAreRangeCheckedBeforeConversion) {
  json j = shipped_rig();
  j["format_version"] = 1e300;  // converted to int, this was undefined behaviour
  EXPECT_NE(rig_error(j.dump()).find("r.json: format_version must be a whole number in [0, 1073741824], found 1e+300"),
            std::string::npos);
  j = shipped_rig();
  j["keyboard"]["lowest_midi"] = -5;  // indexed a 12-entry table at -5
  EXPECT_NE(rig_error(j.dump()).find("r.json: keyboard.lowest_midi must be a whole number in [0, 127], found -5"),
            std::string::npos);
  j["keyboard"]["lowest_midi"] = 100;
  EXPECT_NE(rig_error(j.dump()).find("keyboard.lowest_midi + keyboard.keys must be at most 128"), std::string::npos);
  j["keyboard"]["lowest_midi"] = 21;
  j["keyboard"]["keys"] = 88.5;
  EXPECT_NE(rig_error(j.dump()).find("keyboard.keys must be a whole number in [1, 128], found 88.5"), std::string::npos);
}

TEST(Limits, BoneMapSizeDepthAndArrays) {
  std::ifstream in(root() + "/rigs/maps/mixamo.json");
  json j = json::parse(in);
  EXPECT_EQ(map_error(j.dump()), "");
  EXPECT_NE(map_error(std::string(limits::kMaxBoneMapBytes + 1, ' '))
                .find("m.json: the bone map is 1048577 bytes of JSON; a2b reads at most 1048576"),
            std::string::npos);
  EXPECT_NE(map_error(nested(65)).find("m.json: the bone map nests arrays and objects more than 64 levels deep"),
            std::string::npos);
  for (int i = 0; i < 65; ++i) j["prefixes"].push_back("p" + std::to_string(i));
  EXPECT_NE(map_error(j.dump()).find("m.json: prefixes has"), std::string::npos);
  j = json::parse(std::ifstream(root() + "/rigs/maps/mixamo.json"));
  for (int i = 0; i < 1025; ++i) j["bones"]["extra" + std::to_string(i)] = nullptr;
  EXPECT_NE(map_error(j.dump()).find("m.json: bones has"), std::string::npos);
}

// --- takes: sidecars and OpenPose frames ----------------------------------------

namespace {

const char* kSidecar = R"({"image_width": 1920, "image_height": 1080, "fps": 24, "audio": "audio.wav"})";

std::string sidecar_error(const std::string& text) {
  return message_of([&] { dataset::parse_sidecar(text, "take"); });
}

std::string frame_why(const std::string& text) {
  std::vector<dataset::Detection> people;
  std::string why;
  EXPECT_FALSE(dataset::parse_openpose(text, people, why));
  return why;
}

}  // namespace

TEST(Limits, SidecarSizeDepthAndNumbers) {
  EXPECT_EQ(sidecar_error(kSidecar), "");
  EXPECT_NE(sidecar_error(std::string(limits::kMaxSidecarBytes + 1, ' '))
                .find("take/take.json: the sidecar is 1048577 bytes of JSON; a2b reads at most 1048576"),
            std::string::npos);
  EXPECT_NE(sidecar_error(nested(65)).find("take/take.json: the sidecar nests arrays and objects more than 64"),
            std::string::npos);
  // Converted to int, 1e300 was undefined behaviour.
  json j = json::parse(kSidecar);
  j["image_width"] = 1e300;
  EXPECT_NE(sidecar_error(j.dump()).find("take/take.json: image size 1e+300x1080 or fps 24 is out of range (16-65536 pixels, 1-1000 fps)"),
            std::string::npos);
  j = json::parse(kSidecar);
  j["keypoints"] = 7;  // was a json::type_error, not an a2b error
  EXPECT_NE(sidecar_error(j.dump()).find("take/take.json: the sidecar's \"keypoints\" is not a string"), std::string::npos);
}

TEST(Limits, OpenPoseFrameSizeDepthAndPeople) {
  EXPECT_EQ(frame_why(std::string(limits::kMaxOpenPoseFrameBytes + 1, ' ')),
            "the frame is 4194305 bytes of JSON; a2b reads at most 4194304");
  EXPECT_EQ(frame_why("{\"people\":" + nested(65) + "}"), "the frame nests arrays and objects more than 64 levels deep");
  std::string people = "{\"people\":[{}";
  for (size_t i = 1; i <= limits::kMaxPeoplePerFrame; ++i) people += ",{}";
  EXPECT_EQ(frame_why(people + "]}"), "the frame has 257 people; a2b reads at most 256");
  std::string huge = "{\"people\":[{\"pose_keypoints_2d\":[1e300";
  for (int i = 1; i < 75; ++i) huge += ",1";
  EXPECT_EQ(frame_why(huge + "]}]}"), "pose_keypoints_2d holds a value beyond float range");
}

TEST(Limits, TakeFrameNumbersBeforeTheirSlotsAreAllocated) {
  const fs::path take = scratch("take");
  fs::create_directories(take / "pose");
  write_file(take / "take.json", kSidecar);
  write_file(take / "pose" / "frame_000001000000_keypoints.json", "{\"people\":[]}");
  EXPECT_REFUSED(dataset::reference_pose(take.string()),
                 "/pose: frame numbers reach 1000000; a2b reads at most 1000000 frames per take");
}

TEST(Limits, DatasetIndexSizeIsRefusedBeforeReading) {
  const fs::path dir = scratch("dataset");
  fs::create_directories(dir);
  write_sparse(dir / "index.json", limits::kMaxDatasetIndexBytes + 1);
  EXPECT_REFUSED(train::read_dataset(dir.string()),
                 "index.json: is 67108865 bytes; a2b reads dataset index files of at most 67108864 bytes");
  write_file(dir / "index.json", nested(65));
  EXPECT_REFUSED(train::read_dataset(dir.string()), "index.json: the dataset index nests arrays and objects more than 64");
}

// --- MIDI ----------------------------------------------------------------------

namespace {

std::string midi_header(int tracks, int division) {
  return "MThd" + be(6, 4) + be(1, 2) + be(tracks, 2) + be(division, 2);
}
std::string track(const std::string& events) { return "MTrk" + be(events.size(), 4) + events; }
const std::string kEnd("\x00\xFF\x2F\x00", 4);

std::string midi_error(const std::string& bytes) {
  return message_of([&] { synth::parse_midi(bytes, "s.mid", synth::Instrument::piano); });
}

}  // namespace

TEST(Limits, MidiFileSize) {
  EXPECT_NE(midi_error(std::string(limits::kMaxMidiBytes + 1, '\0'))
                .find("s.mid: is 16777217 bytes; a2b reads MIDI files of at most 16777216 bytes"),
            std::string::npos);
  const fs::path p = scratch("huge.mid");
  write_sparse(p, limits::kMaxMidiBytes + 1);
  EXPECT_REFUSED(synth::read_midi(p.string(), synth::Instrument::piano),
                 ": is 16777217 bytes; a2b reads MIDI files of at most 16777216 bytes");
}

TEST(Limits, MidiTrackCountAgainstTheBytesThatFollow) {
  EXPECT_NE(midi_error(midi_header(1000, 480) + track(kEnd))
                .find("s.mid: the MIDI file is truncated (the header declares 1000 tracks, but only 12 bytes follow it)"),
            std::string::npos);
}

TEST(Limits, MidiEventCount) {
  // Note-ons by running status, 3 bytes each, one more than the limit.
  std::string events = std::string("\x00\x90\x3C\x40", 4);
  events.reserve(3 * limits::kMaxMidiEvents + 16);
  for (size_t i = 0; i <= limits::kMaxMidiEvents; ++i) events += std::string("\x00\x3C\x40", 3);
  EXPECT_NE(midi_error(midi_header(1, 480) + track(events + kEnd))
                .find("s.mid: has more than 4000000 note, controller and tempo events; a2b reads at most that many"),
            std::string::npos);
}

TEST(Limits, MidiScoreDuration) {
  // One note held for 2^28 − 1 quarter notes of 16.7 s each.
  const std::string events = std::string("\x00\xFF\x51\x03\xFF\xFF\xFF", 7) + std::string("\x00\x90\x3C\x40", 4) +
                             std::string("\xFF\xFF\xFF\x7F\x80\x3C\x00", 7) + kEnd;
  const std::string m = midi_error(midi_header(1, 1) + track(events));
  EXPECT_EQ(m.find("s.mid: the score lasts "), 0u) << m;
  EXPECT_NE(m.find(" s; a2b performs at most 14400 s (4.0 hours)"), std::string::npos) << m;
}

// --- .npy ------------------------------------------------------------------------

namespace {

std::string npy(const std::string& header, const std::string& data) {
  return "\x93NUMPY" + std::string("\x02\x00", 2) + le(header.size(), 4) + header + data;
}

std::string npy_error(const std::string& bytes) {
  return message_of([&] { parse_npy(bytes, "k.npy"); });
}

}  // namespace

TEST(Limits, NpyHeaderRankAndShapeAgainstTheData) {
  EXPECT_EQ(npy_error("\x93NUMPY" + std::string("\x02\x00", 2) + le(2 << 20, 4)),
            "k.npy: .npy header is 2097152 bytes; a2b reads at most 1048576");
  EXPECT_EQ(npy_error(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (1,1,1,1,1,1,1,1,1), }", "    ")),
            "k.npy: .npy array has more than 8 dimensions; a2b reads at most that many");
  EXPECT_EQ(npy_error(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (1000000, 1000000), }", "")),
            "k.npy: .npy shape (1000000, 1000000) needs more than the 0 bytes of data the file holds");
  EXPECT_EQ(npy_error(npy("{'descr': '<f8', 'fortran_order': False, 'shape': (), }", "1234")),
            "k.npy: .npy data is truncated");
  const fs::path p = scratch("k.npy");
  write_file(p, npy("{'descr': '<f4', 'fortran_order': False, 'shape': (3000000000,), }", ""));
  EXPECT_EQ(message_of([&] { read_npy(p.string()); }),
            p.string() + ": .npy shape (3000000000,) needs more than the 0 bytes of data the file holds");
}

TEST(Limits, NpyLongHeaderIsParsedWithoutRecursion) {
  // std::regex recursed once per character here and overflowed the stack.
  const std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::string(1000000, ' ') + "2,), }";
  const NpyArray a = parse_npy(npy(header, std::string(8, '\0')), "k.npy");
  ASSERT_EQ(a.shape, std::vector<size_t>{2});
  EXPECT_EQ(a.data, std::vector<float>(2, 0.0f));
}

// --- the helpers ---------------------------------------------------------------

TEST(Limits, JsonBreachCountsNestingOutsideStringsOnly) {
  EXPECT_EQ(json_limit_breach(nested(64), 1000, "doc"), "");
  EXPECT_EQ(json_limit_breach(nested(65), 1000, "doc"), "the doc nests arrays and objects more than 64 levels deep");
  EXPECT_EQ(json_limit_breach("[\"" + std::string(100, '{') + "\\\"" + std::string(100, '[') + "\"]", 1000, "doc"), "");
  EXPECT_EQ(json_limit_breach("[]", 1, "doc"), "the doc is 2 bytes of JSON; a2b reads at most 1");
}
