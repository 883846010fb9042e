#include "audio/audio.h"

#include <samplerate.h>
#include <sndfile.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <regex>

#include "common/error.h"
#include "common/huge_pages.h"
#include "common/limits.h"
#include "common/open_error.h"

namespace a2b {
namespace {

constexpr int64_t kBlockFrames = 1 << 16;

std::string format_name(int format) {
  SF_FORMAT_INFO info{};
  info.format = format;
  if (sf_command(nullptr, SFC_GET_FORMAT_INFO, &info, sizeof info) != 0 || !info.name) return "unknown";
  return info.name;
}

struct SndfileCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};
using SndfilePtr = std::unique_ptr<SNDFILE, SndfileCloser>;

// A file in memory, read by libsndfile through its virtual I/O.
struct MemoryFile {
  const unsigned char* data;
  sf_count_t size, pos;
};

sf_count_t memory_length(void* user) { return static_cast<MemoryFile*>(user)->size; }

sf_count_t memory_seek(sf_count_t offset, int whence, void* user) {
  auto* m = static_cast<MemoryFile*>(user);
  const sf_count_t base = whence == SEEK_CUR ? m->pos : whence == SEEK_END ? m->size : 0;
  if (offset < -base) return -1;  // before the start; past the end is allowed, as lseek allows it
  m->pos = base + offset;
  return m->pos;
}

sf_count_t memory_read(void* out, sf_count_t count, void* user) {
  auto* m = static_cast<MemoryFile*>(user);
  const sf_count_t n = std::max<sf_count_t>(0, std::min(count, m->size - m->pos));
  if (n > 0) std::memcpy(out, m->data + m->pos, static_cast<size_t>(n));
  m->pos += n;
  return n;
}

sf_count_t memory_write(const void*, sf_count_t, void*) { return 0; }  // read only

sf_count_t memory_tell(void* user) { return static_cast<MemoryFile*>(user)->pos; }

// The container or codec that the first bytes of a file libsndfile refused
// name, when a2b knows it cannot decode it ("" otherwise), so that the
// message says what the file is rather than libsndfile's "Malformed chunk".
std::string unsupported_codec(const unsigned char* head, size_t n) {
  auto at = [&](size_t offset, const char* magic, size_t length) {
    return n >= offset + length && std::memcmp(head + offset, magic, length) == 0;
  };
  if (at(4, "ftyp", 4)) return "an MP4/M4A container (AAC or ALAC audio)";
  if (at(0, "\x30\x26\xB2\x75\x8E\x66\xCF\x11", 8)) return "a Windows Media (ASF/WMA) file";
  if (at(0, "wvpk", 4)) return "WavPack";
  if (at(0, "MAC ", 4)) return "Monkey's Audio (APE)";
  if (at(0, "RIFF", 4) && at(8, "WAVE", 4) && at(12, "fmt ", 4) && n >= 22) {
    const unsigned tag = head[20] | unsigned(head[21]) << 8;
    // Format tags libsndfile decodes in WAV: PCM, ADPCM (MS, IMA), IEEE float,
    // A-law, µ-law, GSM 6.10, G.721, MPEG Layer 3, WAVE_FORMAT_EXTENSIBLE.
    for (unsigned known : {0x0001u, 0x0002u, 0x0003u, 0x0006u, 0x0007u, 0x0011u, 0x0031u, 0x0040u, 0x0055u, 0xFFFEu})
      if (tag == known) return "";
    const char* name = tag == 0x00FF || tag == 0x1610 ? " (AAC)" : tag == 0x0161 || tag == 0x0162 ? " (WMA)"
                       : tag == 0x2000                 ? " (AC-3)" : tag == 0x2001 ? " (DTS)" : "";
    char what[96];
    std::snprintf(what, sizeof what, "a WAV file with codec tag 0x%04X%s", tag, name);
    return what;
  }
  return "";
}

[[noreturn]] void not_audio(const std::string& name, const unsigned char* head, size_t n, const std::string& why) {
  const std::string codec = unsupported_codec(head, n);
  if (!codec.empty())
    throw InvalidInput(name + ": is " + codec + ", which a2b cannot decode; convert it to PCM WAV or FLAC first "
                       "(for example: ffmpeg -i IN OUT.flac)");
  throw InvalidInput(name + ": not an audio file a2b can read (libsndfile: " + why + ")");
}

// libsndfile keeps a failed open's reason in one process-wide error that every
// open resets: a batch bake opening files on several threads read another
// thread's "No Error." in place of its own. Opens are therefore serialised,
// the reason copied while the lock is held (`why`, when the open failed).
std::mutex sndfile_open_mutex;

template <class Open>
SndfilePtr open_serialised(Open open, std::string& why) {
  std::lock_guard<std::mutex> lock(sndfile_open_mutex);
  SndfilePtr file(open());
  if (!file) why = sf_strerror(nullptr);
  return file;
}

SndfilePtr open_path(const std::string& path, SF_INFO& sfinfo, int64_t& bytes) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0)
    throw InvalidInput(path + ": " + open_error(errno));
  if (S_ISDIR(st.st_mode)) throw InvalidInput(path + ": is a folder, expected an audio file");
  // A pipe, /dev/stdin or /dev/zero has no size and no end a decoder can seek to.
  if (const std::string why = not_a_file(path); !why.empty()) throw InvalidInput(path + ": " + why);
  if (st.st_size == 0) throw InvalidInput(path + ": file is empty (0 bytes)");
  bytes = st.st_size;
  sfinfo = SF_INFO{};
  std::string why;
  SndfilePtr file = open_serialised([&] { return sf_open(path.c_str(), SFM_READ, &sfinfo); }, why);
  if (!file) {
    unsigned char head[64] = {0};
    size_t n = 0;
    if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
      n = std::fread(head, 1, sizeof head, f);
      std::fclose(f);
    }
    not_audio(path, head, n, why);
  }
  return file;
}

SndfilePtr open_memory(MemoryFile& memory, const std::string& name, SF_INFO& sfinfo) {
  if (memory.size == 0) throw InvalidInput(name + ": file is empty (0 bytes)");
  static SF_VIRTUAL_IO io = {memory_length, memory_seek, memory_read, memory_write, memory_tell};
  sfinfo = SF_INFO{};
  std::string why;
  SndfilePtr file = open_serialised([&] { return sf_open_virtual(&io, SFM_READ, &sfinfo, &memory); }, why);
  if (!file) not_audio(name, memory.data, static_cast<size_t>(std::min<sf_count_t>(memory.size, 64)), why);
  return file;
}

[[noreturn]] void too_long(const std::string& path, double seconds, const AudioLimits& limits) {
  char msg[160];
  std::snprintf(msg, sizeof msg, ": is %.0f s long; a2b reads at most %.0f s (%.1f hours)", seconds, limits.max_seconds,
                limits.max_seconds / 3600);
  throw InvalidInput(path + msg);
}

// A file written to a pipe cannot go back to fill in its length: a FLAC's
// STREAMINFO then says 0 samples, which libsndfile reports as SF_COUNT_MAX.
// Such a file is measured by decoding it to the end (stopping at the duration
// limit) and rewound, so that everything after sees its true length.
void measure_unknown_length(SNDFILE* file, SF_INFO& sfinfo, const std::string& path, const AudioLimits& limits) {
  if (sfinfo.frames != SF_COUNT_MAX || sfinfo.channels <= 0 || sfinfo.channels > limits.max_channels ||
      sfinfo.samplerate < limits.min_sample_rate || sfinfo.samplerate > limits.max_sample_rate)
    return;  // a known length, or a header check_header refuses anyway
  const int64_t most = static_cast<int64_t>(limits.max_seconds * sfinfo.samplerate);
  std::vector<float> block(kBlockFrames * sfinfo.channels);
  int64_t frames = 0;
  for (sf_count_t got; (got = sf_readf_float(file, block.data(), kBlockFrames)) > 0;) {
    frames += got;
    if (frames > most) {
      char msg[160];
      std::snprintf(msg, sizeof msg, ": is longer than %.0f s (its header gives no length; it was read up to the "
                    "limit); a2b reads at most %.1f hours", limits.max_seconds, limits.max_seconds / 3600);
      throw InvalidInput(path + msg);
    }
  }
  if (sf_seek(file, 0, SEEK_SET) != 0) throw InvalidInput(path + ": cannot rewind the stream (" + sf_strerror(file) + ")");
  sfinfo.frames = frames;
}

// The header's channels, rate and length against `limits`, before any buffer
// is sized from them.
void check_header(const SF_INFO& sfinfo, const std::string& path, const AudioLimits& limits) {
  if (sfinfo.channels <= 0)
    throw InvalidInput(path + ": header declares " + std::to_string(sfinfo.channels) + " channels");
  if (sfinfo.channels > limits.max_channels)
    throw InvalidInput(path + ": has " + std::to_string(sfinfo.channels) +
                       " channels; a2b reads at most " + std::to_string(limits.max_channels));
  if (sfinfo.samplerate < limits.min_sample_rate || sfinfo.samplerate > limits.max_sample_rate)
    throw InvalidInput(path + ": sample rate " + std::to_string(sfinfo.samplerate) +
                       " Hz is outside the supported range " +
                       std::to_string(int(limits.min_sample_rate)) + "-" +
                       std::to_string(int(limits.max_sample_rate)) + " Hz");
  if (sfinfo.frames <= 0) throw InvalidInput(path + ": holds no audio samples");
  const double seconds = double(sfinfo.frames) / sfinfo.samplerate;
  if (seconds > limits.max_seconds) too_long(path, seconds, limits);
}

AudioInfo info_of(const SF_INFO& sfinfo, const std::string& path) {
  AudioInfo info;
  info.path = path;
  info.format = format_name(sfinfo.format & SF_FORMAT_TYPEMASK);
  info.subtype = format_name(sfinfo.format & SF_FORMAT_SUBMASK);
  info.sample_rate = sfinfo.samplerate;
  info.channels = sfinfo.channels;
  info.frames = sfinfo.frames;
  return info;
}

// libsndfile accepts a WAV or AIFF whose data chunk is cut short and reads what
// is there; its log says so ("data : 88200 (should be 49956)", for AIFF
// indented: " SSND : 192008 (should be 59920)"). RF64 and W64 declare their
// sizes elsewhere, and the log compares only the whole file's ("Riff size :
// 192106 (should be 59992)", "riff : 192104 (should be 60000)"). a2b refuses
// such a file rather than bake a performance that silently stops early. A
// size of 0xFFFFFFFF is no size: a WAV written to a pipe, read to its end.
void check_not_truncated(SNDFILE* file, const SF_INFO& sfinfo, const std::string& path) {
  char log[8192] = {0};
  sf_command(file, SFC_GET_LOG_INFO, log, sizeof log);
  constexpr long long kStreamed = 0xFFFFFFFFll;
  static const std::regex chunk(R"((?:^|\n) *(data|SSND) *: *(\d+) *\(should be (\d+)\))");
  static const std::regex container(R"((?:^|\n) *(riff|Riff size) *: *(\d+) *\(should be (\d+)\))");
  const int type = sfinfo.format & SF_FORMAT_TYPEMASK;
  std::cmatch m;
  if (std::regex_search(log, m, chunk)) {
    const long long declared = std::stoll(m[2]), present = std::stoll(m[3]);
    if (present < declared && declared != kStreamed)
      throw InvalidInput(path + ": file is truncated (header declares " + std::to_string(declared) +
                         " bytes of audio, " + std::to_string(present) + " are present)");
  } else if ((type == SF_FORMAT_RF64 || type == SF_FORMAT_W64) && std::regex_search(log, m, container)) {
    const long long declared = std::stoll(m[2]), present = std::stoll(m[3]);
    if (present < declared && declared != kStreamed)
      throw InvalidInput(path + ": file is truncated (header declares " + std::to_string(declared) +
                         " bytes, " + std::to_string(present) + " are present)");
  }
}

// Streams mono blocks through libsamplerate into `out`.
class MonoResampler {
 public:
  MonoResampler(double from, double to, double passband_hz, std::vector<float>& out)
      : ratio_(to / from), out_(out) {
    if (from == to) return;
    int err = 0;
    state_ = src_new(resampler_for(from, to, passband_hz), 1, &err);
    if (!state_) throw Error(std::string("libsamplerate: ") + src_strerror(err));
  }
  ~MonoResampler() {
    if (state_) src_delete(state_);
  }
  void push(const float* in, int64_t count, bool last) {
    if (!state_) {
      out_.insert(out_.end(), in, in + count);
      return;
    }
    SRC_DATA data{};
    data.src_ratio = ratio_;
    data.end_of_input = last ? 1 : 0;
    buffer_.resize(static_cast<size_t>(count * ratio_) + 4096);
    data.data_in = in;
    data.input_frames = count;
    for (;;) {
      data.data_out = buffer_.data();
      data.output_frames = static_cast<long>(buffer_.size());
      if (int err = src_process(state_, &data))
        throw Error(std::string("libsamplerate: ") + src_strerror(err));
      out_.insert(out_.end(), buffer_.data(), buffer_.data() + data.output_frames_gen);
      data.data_in += data.input_frames_used;
      data.input_frames -= data.input_frames_used;
      if (data.input_frames == 0 && (!last || data.output_frames_gen == 0)) break;
    }
  }

 private:
  double ratio_;
  std::vector<float>& out_;
  SRC_STATE* state_ = nullptr;
  std::vector<float> buffer_;
};

// Index of the first NaN or Inf in x[0..n), or -1. v·0 is NaN exactly for
// non-finite v, so one vectorised sum checks a whole block.
__attribute__((target_clones("arch=x86-64-v3", "default"))) int64_t first_non_finite(const float* x, int64_t n) {
  float probe = 0;
#pragma omp simd reduction(+ : probe)
  for (int64_t i = 0; i < n; ++i) probe += x[i] * 0.0f;
  if (probe == 0) return -1;
  for (int64_t i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return i;
  return -1;
}

// mono[i] = scale · (mean of the channels of frame i); accumulates each
// channel's and the mix's energy (for the phase-opposition warning and the
// loudness). Inlined into a vectorised kernel per sample type below.
template <typename Sample>
__attribute__((always_inline)) inline void downmix_body(const Sample* __restrict in, int64_t frames, int channels,
                                                        float scale, float* __restrict mono,
                                                        double* channel_energy, double* mix_energy) {
  // The mix's energy in double: it gives the loudness, which must be exact
  // enough that normalising the result again is a no-op.
  double mix = 0;
  if (channels == 1) {
#pragma omp simd reduction(+ : mix)
    for (int64_t i = 0; i < frames; ++i) {
      mono[i] = scale * static_cast<float>(in[i]);
      mix += double(mono[i]) * mono[i];
    }
    channel_energy[0] += mix;
  } else if (channels == 2) {
    float left = 0, right = 0;
#pragma omp simd reduction(+ : mix, left, right)
    for (int64_t i = 0; i < frames; ++i) {
      const float l = scale * static_cast<float>(in[2 * i]), r = scale * static_cast<float>(in[2 * i + 1]);
      mono[i] = 0.5f * (l + r);
      left += l * l;
      right += r * r;
      mix += double(mono[i]) * mono[i];
    }
    channel_energy[0] += left;
    channel_energy[1] += right;
  } else {
    const float inv = scale / channels;
    for (int64_t i = 0; i < frames; ++i) {
      float sum = 0;
      for (int c = 0; c < channels; ++c) {
        const float v = static_cast<float>(in[i * channels + c]);
        sum += v;
        channel_energy[c] += double(scale * v) * (scale * v);
      }
      mono[i] = sum * inv;
      mix += double(mono[i]) * mono[i];
    }
  }
  *mix_energy += mix;
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void downmix(const float* in, int64_t frames, int channels,
                                                                          float* mono, double* channel_energy,
                                                                          double* mix_energy) {
  downmix_body(in, frames, channels, 1.0f, mono, channel_energy, mix_energy);
}

// 16-bit PCM is read as integers (cheaper than libsndfile's conversion) and
// scaled by 1/32768, exactly as libsndfile's float read does.
__attribute__((target_clones("arch=x86-64-v3", "default"))) void downmix(const int16_t* in, int64_t frames,
                                                                          int channels, float* mono,
                                                                          double* channel_energy,
                                                                          double* mix_energy) {
  downmix_body(in, frames, channels, 1.0f / 32768.0f, mono, channel_energy, mix_energy);
}

// Checks the header, then decodes, downmixes, resamples and normalises an
// open file of `file_bytes` bytes; `path` names it in messages.
Audio decode(SNDFILE* file, SF_INFO& sfinfo, const std::string& path, int64_t file_bytes,
             const AudioOptions& options) {
  measure_unknown_length(file, sfinfo, path, options.limits);
  check_header(sfinfo, path, options.limits);
  check_not_truncated(file, sfinfo, path);
  Audio audio;
  audio.info = info_of(sfinfo, path);
  audio.sample_rate = options.sample_rate;
  const int channels = sfinfo.channels;
  const double ratio = options.sample_rate / sfinfo.samplerate;
  // The header's frame count sizes the buffer only as far as the file's size
  // makes it plausible (limits::kTrustedFramesPerByte); past that it grows
  // with what is decoded.
  const int64_t trusted_frames =
      std::min<int64_t>(sfinfo.frames, file_bytes * limits::kTrustedFramesPerByte + kBlockFrames);
  // An hour of audio is 600 MB.
  reserve_in_huge_pages(audio.samples, static_cast<size_t>(trusted_frames * ratio) + 1024);

  MonoResampler resampler(sfinfo.samplerate, options.sample_rate, options.passband_hz, audio.samples);
  const bool pcm16 = (sfinfo.format & SF_FORMAT_SUBMASK) == SF_FORMAT_PCM_16;
  const bool resampling = sfinfo.samplerate != options.sample_rate;
  // Without resampling the mix goes straight into the result: room for the
  // trusted frames now, for more when a read needs it.
  if (!resampling) audio.samples.resize(static_cast<size_t>(trusted_frames));
  std::vector<float> block(pcm16 ? 0 : kBlockFrames * channels), mono(kBlockFrames);
  std::vector<int16_t> block16(pcm16 ? kBlockFrames * channels : 0);
  std::vector<double> channel_energy(channels, 0.0);
  double mix_energy = 0.0;
  int64_t frames_read = 0;
  for (;;) {
    // Never more than the header declares: the duration limit was checked on it.
    const int64_t want = std::min<int64_t>(kBlockFrames, sfinfo.frames - frames_read);
    if (!resampling && static_cast<int64_t>(audio.samples.size()) < frames_read + want)
      audio.samples.resize(static_cast<size_t>(
          std::min<int64_t>(sfinfo.frames, std::max<int64_t>(2 * audio.samples.size(), frames_read + want))));
    const int64_t got = want == 0 ? 0
                        : pcm16   ? sf_readf_short(file, block16.data(), want)
                                  : sf_readf_float(file, block.data(), want);
    if (got < 0) throw InvalidInput(path + ": read error (" + sf_strerror(file) + ")");
    // Without resampling the mix goes straight into the result.
    float* mix = resampling ? mono.data() : audio.samples.data() + frames_read;
    if (pcm16) {
      downmix(block16.data(), got, channels, mix, channel_energy.data(), &mix_energy);
    } else {
      const int64_t bad = first_non_finite(block.data(), got * channels);
      if (bad >= 0) {
        char at[64];
        std::snprintf(at, sizeof at, "%.3f s", double(frames_read + bad / channels) / sfinfo.samplerate);
        throw InvalidInput(path + ": contains a non-finite sample (NaN or Inf) at " + at);
      }
      downmix(block.data(), got, channels, mix, channel_energy.data(), &mix_energy);
    }
    frames_read += got;
    const bool last = got < want || want == 0;
    if (resampling) resampler.push(mono.data(), got, last);
    if (last) break;
  }
  if (frames_read < sfinfo.frames)
    throw InvalidInput(path + ": file is truncated (header declares " + std::to_string(sfinfo.frames) +
                       " frames, " + std::to_string(frames_read) + " could be read)");
  if (frames_read == 0) throw InvalidInput(path + ": holds no audio samples");

  // A stereo file whose channels cancel in the mix reads as near silence: say
  // so, rather than pass silence off as music.
  double loudest_channel = 0;
  for (double e : channel_energy) loudest_channel = std::max(loudest_channel, e);
  if (channels > 1 && loudest_channel > 0 && mix_energy < 1e-3 * loudest_channel)
    audio.warnings.push_back(path +
                             ": the channels cancel when mixed to mono (phase opposition?); "
                             "the features see near silence");

  // Measured in double, so that normalising the result again (as _a2b.mfcc
  // does by default) finds the target and leaves every bit as it is: without
  // resampling the downmix has summed exactly these samples; after it, the
  // 44.1 kHz signal is measured again.
  audio.source_rms = resampling ? rms_of(audio.samples) : std::sqrt(mix_energy / double(frames_read));
  audio.gain = apply_loudness_gain(audio.samples, options.target_rms, options.silence_rms, audio.source_rms);
  if (audio.source_rms < options.silence_rms)
    audio.warnings.push_back(path + ": is silent (RMS below -100 dBFS); features are computed unscaled");
  return audio;
}

}  // namespace

int resampler_for(double from_rate, double to_rate, double passband_hz) {
  const double lower_nyquist = 0.5 * std::min(from_rate, to_rate);
  if (passband_hz <= 0.80 * lower_nyquist) return SRC_SINC_FASTEST;
  if (passband_hz <= 0.90 * lower_nyquist) return SRC_SINC_MEDIUM_QUALITY;
  return SRC_SINC_BEST_QUALITY;
}

const char* resampler_name(int converter) { return src_get_name(converter); }

AudioInfo probe_audio(const std::string& path, const AudioLimits& limits) {
  SF_INFO sfinfo;
  int64_t bytes = 0;
  SndfilePtr file = open_path(path, sfinfo, bytes);
  measure_unknown_length(file.get(), sfinfo, path, limits);
  check_header(sfinfo, path, limits);
  check_not_truncated(file.get(), sfinfo, path);  // `a2b info` refuses what `a2b features` would
  return info_of(sfinfo, path);
}

Audio load_audio(const std::string& path, const AudioOptions& options) {
  SF_INFO sfinfo;
  int64_t bytes = 0;
  SndfilePtr file = open_path(path, sfinfo, bytes);
  return decode(file.get(), sfinfo, path, bytes, options);
}

Audio load_audio_from_memory(const void* data, size_t size, const std::string& name, const AudioOptions& options) {
  MemoryFile memory{static_cast<const unsigned char*>(data), static_cast<sf_count_t>(size), 0};
  SF_INFO sfinfo;
  SndfilePtr file = open_memory(memory, name, sfinfo);
  return decode(file.get(), sfinfo, name, static_cast<int64_t>(size), options);
}

std::vector<float> resample(const float* samples, int64_t count, double from_rate, double to_rate,
                            double passband_hz) {
  if (!(from_rate > 0) || !(to_rate > 0) || to_rate / from_rate > 256 || from_rate / to_rate > 256)
    throw InvalidInput("cannot resample from " + std::to_string(from_rate) + " Hz to " +
                       std::to_string(to_rate) + " Hz");
  std::vector<float> out;
  out.reserve(static_cast<size_t>(count * to_rate / from_rate) + 1024);
  MonoResampler resampler(from_rate, to_rate, passband_hz, out);
  resampler.push(samples, count, true);
  return out;
}

double rms_of(const std::vector<float>& samples) {
  double energy = 0;
  const float* x = samples.data();
  const size_t n = samples.size();
#pragma omp simd reduction(+ : energy)
  for (size_t i = 0; i < n; ++i) energy += double(x[i]) * x[i];
  return n == 0 ? 0.0 : std::sqrt(energy / n);
}

double apply_loudness_gain(std::vector<float>& samples, double target_rms, double silence_rms, double rms) {
  if (rms < silence_rms) return 1.0;
  const double gain = target_rms / rms;
  // Normalising normalised audio changes nothing, not even the last bit.
  if (std::abs(gain - 1.0) < 1e-6) return 1.0;
  const float g = static_cast<float>(gain);
  float* y = samples.data();
  const size_t n = samples.size();
#pragma omp simd
  for (size_t i = 0; i < n; ++i) y[i] *= g;
  return gain;
}

double normalize_loudness(std::vector<float>& samples, double target_rms, double silence_rms, double* rms_out) {
  const double rms = rms_of(samples);
  if (rms_out) *rms_out = rms;
  return apply_loudness_gain(samples, target_rms, silence_rms, rms);
}

}  // namespace a2b
