// Decoding, downmix, resampling, loudness and bad input, on files written
// here with libsndfile (and a few made byte by byte).
#include <gtest/gtest.h>
#include <sndfile.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "audio/audio.h"
#include "common/error.h"
#include "common/npy.h"

namespace fs = std::filesystem;

namespace {

class AudioFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("a2b_audio_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, int format, int rate, int channels,
                    const std::vector<float>& interleaved) {
    const std::string path = (dir_ / name).string();
    SF_INFO info{};
    info.samplerate = rate;
    info.channels = channels;
    info.format = format;
    SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
    EXPECT_NE(f, nullptr) << sf_strerror(nullptr);
    if (!f) return path;
    sf_writef_float(f, interleaved.data(), interleaved.size() / channels);
    sf_close(f);
    return path;
  }

  static std::vector<float> tone(int rate, double seconds, int channels, double hz = 440, double amp = 0.5) {
    const int64_t n = static_cast<int64_t>(rate * seconds);
    std::vector<float> x(n * channels);
    for (int64_t i = 0; i < n; ++i)
      for (int c = 0; c < channels; ++c) x[i * channels + c] = static_cast<float>(amp * std::sin(2 * M_PI * hz * i / rate));
    return x;
  }

  static std::string message_of(const std::string& path) {
    try {
      a2b::load_audio(path);
    } catch (const a2b::InvalidInput& e) {
      return e.what();
    }
    return "(no error)";
  }

  fs::path dir_;
};

TEST_F(AudioFiles, EveryFormatDecodesToTheSameSignal) {
  const std::vector<float> x = tone(44100, 1.0, 2);
  const struct {
    const char* name;
    int format;
    double tolerance;
  } cases[] = {
      {"pcm16.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 1e-3},
      {"float.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 1e-6},
      {"pcm24.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_24, 1e-5},
      {"pcm16.aiff", SF_FORMAT_AIFF | SF_FORMAT_PCM_16, 1e-3},
      {"vorbis.ogg", SF_FORMAT_OGG | SF_FORMAT_VORBIS, 0.1},
      {"opus.opus", SF_FORMAT_OGG | SF_FORMAT_OPUS, 0.2},
      {"mpeg.mp3", SF_FORMAT_MPEG | SF_FORMAT_MPEG_LAYER_III, 0.2},
  };
  for (const auto& c : cases) {
    // Opus only runs at 48 kHz (and 8/12/16/24); it resamples back to 44.1.
    const int rate = (c.format & SF_FORMAT_SUBMASK) == SF_FORMAT_OPUS ? 48000 : 44100;
    const std::string path = write(c.name, c.format, rate, 2, tone(rate, 1.0, 2));
    const a2b::Audio audio = a2b::load_audio(path);
    EXPECT_EQ(audio.sample_rate, 44100) << c.name;
    EXPECT_NEAR(double(audio.samples.size()), 44100.0, 2000.0) << c.name;  // codecs pad a little
    // Loudness normalised to RMS 0.1, the mono mix of identical channels.
    double energy = 0;
    for (float v : audio.samples) energy += double(v) * v;
    EXPECT_NEAR(std::sqrt(energy / audio.samples.size()), 0.1, 0.1 * c.tolerance + 1e-4) << c.name;
    EXPECT_NEAR(audio.gain, 0.1 / (0.5 / std::sqrt(2.0)), 0.02 * (1 + c.tolerance * 10)) << c.name;
  }
  (void)x;
}

TEST_F(AudioFiles, DownmixIsTheMeanOfTheChannels) {
  std::vector<float> x(2 * 44100);
  for (int i = 0; i < 44100; ++i) {
    x[2 * i] = 0.4f * std::sin(2 * M_PI * 440 * i / 44100);
    x[2 * i + 1] = 0.2f * std::sin(2 * M_PI * 440 * i / 44100);
  }
  const a2b::Audio audio = a2b::load_audio(write("lr.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 44100, 2, x));
  EXPECT_NEAR(audio.source_rms, 0.3 / std::sqrt(2.0), 1e-4);
}

TEST_F(AudioFiles, ResamplesEveryRateTo44100) {
  for (int rate : {16000, 22050, 44100, 48000, 96000}) {
    const a2b::Audio audio = a2b::load_audio(
        write("r" + std::to_string(rate) + ".wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, rate, 1, tone(rate, 2.0, 1)));
    EXPECT_NEAR(double(audio.samples.size()), 88200.0, 2.0) << rate;
    EXPECT_NEAR(audio.source_rms, 0.5 / std::sqrt(2.0), 2e-3) << rate;
  }
}

TEST_F(AudioFiles, SilenceIsNotAnErrorButWarns) {
  const a2b::Audio audio = a2b::load_audio(write("silence.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 44100, 1,
                                                 std::vector<float>(44100, 0.f)));
  EXPECT_EQ(audio.gain, 1.0);
  ASSERT_EQ(audio.warnings.size(), 1u);
  EXPECT_NE(audio.warnings[0].find("silent"), std::string::npos);
}

TEST_F(AudioFiles, PhaseOppositionWarns) {
  std::vector<float> x = tone(44100, 1.0, 2);
  for (size_t i = 1; i < x.size(); i += 2) x[i] = -x[i];
  const a2b::Audio audio = a2b::load_audio(write("opposed.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 44100, 2, x));
  ASSERT_FALSE(audio.warnings.empty());
  EXPECT_NE(audio.warnings[0].find("phase opposition"), std::string::npos);
}

TEST_F(AudioFiles, MissingEmptyAndGarbageFilesNameTheFile) {
  const std::string missing = (dir_ / "missing.wav").string();
  EXPECT_EQ(message_of(missing), missing + ": no such file");
  const std::string empty = (dir_ / "empty.wav").string();
  std::ofstream(empty).close();
  EXPECT_EQ(message_of(empty), empty + ": file is empty (0 bytes)");
  const std::string garbage = (dir_ / "garbage.wav").string();
  std::ofstream(garbage) << "this is not a RIFF file, only text pretending to be one";
  EXPECT_EQ(message_of(garbage).rfind(garbage + ": not an audio file a2b can read", 0), 0u) << message_of(garbage);
}

TEST_F(AudioFiles, TruncatedWavIsRefused) {
  const std::string path = write("full.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 44100, 1, tone(44100, 1.0, 1));
  fs::resize_file(path, fs::file_size(path) / 2);
  EXPECT_NE(message_of(path).find("file is truncated"), std::string::npos) << message_of(path);
}

TEST_F(AudioFiles, NonFiniteSamplesAreRefusedWithTheirTime) {
  std::vector<float> x = tone(44100, 1.0, 1);
  x[22050] = std::numeric_limits<float>::quiet_NaN();
  const std::string path = write("nan.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 44100, 1, x);
  EXPECT_EQ(message_of(path), path + ": contains a non-finite sample (NaN or Inf) at 0.500 s");
  x[22050] = std::numeric_limits<float>::infinity();
  write("nan.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 44100, 1, x);
  EXPECT_EQ(message_of(path), path + ": contains a non-finite sample (NaN or Inf) at 0.500 s");
}

// A canonical 44-byte WAV header with any channel count and rate, so that
// values libsndfile would never write can be fed to the reader.
std::string wav_header(int channels, uint32_t rate, uint32_t data_bytes) {
  auto u32 = [](uint32_t v) { return std::string{char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; };
  auto u16 = [](uint16_t v) { return std::string{char(v), char(v >> 8)}; };
  const uint16_t block = static_cast<uint16_t>(channels * 2);
  return "RIFF" + u32(36 + data_bytes) + "WAVEfmt " + u32(16) + u16(1) + u16(static_cast<uint16_t>(channels)) +
         u32(rate) + u32(rate * block) + u16(block) + u16(16) + "data" + u32(data_bytes);
}

TEST_F(AudioFiles, ChannelAndRateBoundsAreCheckedFromTheHeader) {
  auto make = [&](const std::string& name, int channels, uint32_t rate) {
    const std::string path = (dir_ / name).string();
    const uint32_t bytes = 4096u * std::max(channels, 1) * 2;
    std::ofstream(path, std::ios::binary) << wav_header(channels, rate, bytes) << std::string(bytes, '\0');
    return path;
  };
  const std::string many = make("many.wav", 40, 44100);
  EXPECT_EQ(message_of(many), many + ": has 40 channels; a2b reads at most 32");
  const std::string zero = make("zero.wav", 0, 44100);
  EXPECT_NE(message_of(zero).find(zero + ": "), std::string::npos);
  EXPECT_EQ(message_of(zero).find("(no error)"), std::string::npos);
  const std::string slow = make("slow.wav", 1, 1);
  EXPECT_NE(message_of(slow).find("sample rate 1 Hz is outside"), std::string::npos) << message_of(slow);
  const std::string fast = make("fast.wav", 1, 50000000);
  EXPECT_NE(message_of(fast).find("sample rate 50000000 Hz is outside"), std::string::npos) << message_of(fast);
}

TEST_F(AudioFiles, ProbeReportsTheHeader) {
  const std::string path = write("probe.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 48000, 2, tone(48000, 1.5, 2));
  const a2b::AudioInfo info = a2b::probe_audio(path);
  EXPECT_EQ(info.sample_rate, 48000);
  EXPECT_EQ(info.channels, 2);
  EXPECT_EQ(info.frames, 72000);
  EXPECT_NEAR(info.seconds(), 1.5, 1e-9);
  EXPECT_NE(info.format.find("FLAC"), std::string::npos);
}

TEST_F(AudioFiles, NpyRoundTripAndNoPartialFile) {
  const std::string path = (dir_ / "x.npy").string();
  const std::vector<float> values = {1, 2, 3, 4, 5, 6};
  a2b::write_npy(path, values.data(), {2, 3});
  const a2b::NpyArray back = a2b::read_npy(path);
  EXPECT_EQ(back.shape, (std::vector<size_t>{2, 3}));
  EXPECT_EQ(back.data, values);
  // An unwritable destination throws before anything exists under its name.
  EXPECT_THROW(a2b::write_npy((dir_ / "no" / "such" / "x.npy").string(), values.data(), {6}), a2b::InvalidInput);
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

}  // namespace

// A file that is not audio says why, even while other threads open good files
// (libsndfile's reason is process-wide and every open resets it: a batch bake
// once reported "No Error." for its broken input).
TEST_F(AudioFiles, ABrokenFileSaysWhyWhileOtherThreadsOpenGoodOnes) {
  const std::string good = write("good.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 44100, 1, tone(44100, 0.05, 1));
  const std::string broken = (dir_ / "broken.flac").string();
  std::ofstream(broken) << std::string(4096, 'x');
  std::atomic<bool> done{false};
  std::vector<std::thread> openers;
  for (int t = 0; t < 3; ++t)
    openers.emplace_back([&] {
      while (!done) a2b::load_audio(good);
    });
  int wrong = 0;
  for (int i = 0; i < 300; ++i) wrong += message_of(broken).find("No Error") != std::string::npos;
  done = true;
  for (std::thread& t : openers) t.join();
  EXPECT_EQ(wrong, 0) << message_of(broken);
}
