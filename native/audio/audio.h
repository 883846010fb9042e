// Audio input, the first stage of DESIGN.md's data flow: decode any recording
// libsndfile reads (WAV, FLAC, Ogg Vorbis/Opus, MP3, AIFF), downmix to mono by
// the mean, resample to 44.1 kHz with libsamplerate and normalise the
// whole-file RMS to a fixed target. Files are read in blocks, so memory is the
// mono 44.1 kHz result (176 kB per second) plus a few blocks.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/limits.h"

namespace a2b {

// Limits checked from the header, before anything is allocated; the defaults
// and their reasons are in common/limits.h (docs/limits.md).
struct AudioLimits {
  int max_channels = limits::kMaxChannels;
  double min_sample_rate = limits::kMinSampleRate;  // Hz
  double max_sample_rate = limits::kMaxSampleRate;  // Hz
  double max_seconds = limits::kMaxAudioSeconds;
};

struct AudioOptions {
  double sample_rate = 44100;  // Hz, the rate every later stage assumes
  // Loudness target: whole-file RMS of the mono signal, 0.1 = -20 dBFS.
  double target_rms = 0.1;
  // Below this RMS a recording counts as silent and is left unscaled (with a
  // warning), so noise is never blown up into "music". -100 dBFS.
  double silence_rms = 1e-5;
  // Hz that the resampler must pass untouched: the MFCC's top filter edge.
  // The cheapest libsamplerate converter whose passband covers it is used
  // (see resampler_for), since the best one runs at 1.3 M samples/s here and
  // would spend minutes on an hour of 48 kHz audio for bands the features
  // never look at.
  double passband_hz = 7600;
  AudioLimits limits;
};

struct AudioInfo {
  std::string path;
  std::string format;   // "WAV (Microsoft)", "FLAC (Free Lossless Audio Codec)" …
  std::string subtype;  // "Signed 16 bit PCM" …
  int sample_rate = 0;
  int channels = 0;
  int64_t frames = 0;  // per channel
  double seconds() const { return sample_rate > 0 ? double(frames) / sample_rate : 0.0; }
};

struct Audio {
  std::vector<float> samples;  // mono, at options.sample_rate, loudness-normalised
  double sample_rate = 0;
  double source_rms = 0;  // RMS of the mono mix before normalisation
  double gain = 1;        // factor applied to reach target_rms
  AudioInfo info;
  std::vector<std::string> warnings;  // e.g. silence, channels in phase opposition
};

// Reads the header only. Throws InvalidInput naming the file when it is missing,
// empty, not audio, or outside `limits`.
AudioInfo probe_audio(const std::string& path, const AudioLimits& limits = {});

// Decodes, downmixes, resamples and normalises. Throws InvalidInput naming the
// file for everything probe_audio refuses and for truncated data or NaN/Inf
// samples.
Audio load_audio(const std::string& path, const AudioOptions& options = {});

// The same for a file held in memory (libsndfile's virtual I/O); `name`
// stands for the file in messages.
Audio load_audio_from_memory(const void* data, size_t size, const std::string& name,
                             const AudioOptions& options = {});

// Band-limited resampling of a mono signal with libsamplerate, flat up to
// passband_hz.
std::vector<float> resample(const float* samples, int64_t count, double from_rate, double to_rate,
                            double passband_hz = 7600);

// The libsamplerate converter used between two rates: SRC_SINC_FASTEST when
// its passband (80 % of the lower Nyquist) covers passband_hz, else
// SRC_SINC_MEDIUM_QUALITY (90 %), else SRC_SINC_BEST_QUALITY (97 %).
int resampler_for(double from_rate, double to_rate, double passband_hz);

// Scales `samples` in place so that their RMS is `target_rms`, unless their
// RMS is below `silence_rms` or already within 1e-6 of the target. Returns
// the gain applied (1 when silent or already normalised).
double normalize_loudness(std::vector<float>& samples, double target_rms, double silence_rms,
                          double* rms_out = nullptr);

// Root mean square of the samples (0 for none).
double rms_of(const std::vector<float>& samples);

// The second half of normalize_loudness, for a caller that knows the RMS.
double apply_loudness_gain(std::vector<float>& samples, double target_rms, double silence_rms, double rms);

// The name of a libsamplerate converter, recorded with the features.
const char* resampler_name(int converter);

}  // namespace a2b
