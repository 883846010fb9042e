// Standard MIDI File reading and writing (score.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <set>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/limits.h"
#include "synth/score.h"

namespace a2b::synth {

Instrument parse_instrument(const std::string& name) {
  if (name == "piano") return Instrument::piano;
  if (name == "violin") return Instrument::violin;
  throw InvalidInput("instrument '" + name + "' is not one of piano, violin");
}

const char* instrument_name(Instrument instrument) { return instrument == Instrument::piano ? "piano" : "violin"; }

double Score::duration() const {
  double d = 0;
  for (const Note& n : notes) d = std::max(d, n.end);
  return d;
}

double Score::first_onset() const {
  double t = notes.empty() ? 0 : notes.front().start;
  for (const Note& n : notes) t = std::min(t, n.start);
  return t;
}

void Score::delay(double seconds) {
  for (Note& n : notes) n.start += seconds, n.end += seconds;
  for (Control& c : controls) c.time += seconds;
}

void Score::sort() {
  std::stable_sort(notes.begin(), notes.end(), [](const Note& a, const Note& b) {
    return a.start != b.start ? a.start < b.start : a.pitch < b.pitch;
  });
  std::stable_sort(controls.begin(), controls.end(), [](const Control& a, const Control& b) { return a.time < b.time; });
}

int into_range(int pitch, Instrument instrument) {
  const bool violin = instrument == Instrument::violin;
  const int lo = violin ? 55 : 21, hi = violin ? 100 : 108;
  while (pitch < lo) pitch += 12;
  while (pitch > hi) pitch -= 12;
  return pitch;
}

Score transposed(const Score& score, int semitones) {
  if (semitones == 0) return score;
  std::set<std::pair<double, int>> moved;  // (onset, pitch) of every note moved by the transposition alone
  for (const Note& n : score.notes) moved.insert({n.start, n.pitch + semitones});
  Score out = score;
  out.notes.clear();
  for (Note n : score.notes) {
    n.pitch += semitones;
    const int written = n.pitch;
    n.pitch = into_range(n.pitch, score.instrument);
    // A folded note landing on another note (moved or folded earlier) is dropped.
    if (n.pitch != written && !moved.insert({n.start, n.pitch}).second) continue;
    out.notes.push_back(n);
  }
  out.sort();
  if (semitones != 0) out.source += (semitones > 0 ? ", transposed +" : ", transposed ") + std::to_string(semitones);
  return out;
}

namespace {

struct Reader {
  const std::string& bytes;
  const std::string& name;
  size_t pos = 0, end = 0;
  [[noreturn]] void truncated(const std::string& what) const {
    throw InvalidInput(name + ": the MIDI file is truncated (" + what + " at byte " + std::to_string(pos) + ")");
  }
  uint8_t u8(const char* what) {
    if (pos >= end) truncated(what);
    return static_cast<uint8_t>(bytes[pos++]);
  }
  uint32_t be(int n, const char* what) {
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 8) | u8(what);
    return v;
  }
  uint32_t var(const char* what) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
      const uint8_t b = u8(what);
      v = (v << 7) | (b & 0x7F);
      if (!(b & 0x80)) return v;
    }
    throw InvalidInput(name + ": bad variable-length number at byte " + std::to_string(pos));
  }
  void skip(uint32_t n, const char* what) {
    if (n > end - pos) truncated(what);
    pos += n;
  }
};

struct RawEvent {
  uint64_t tick;
  int track, order;
  int kind;  // 0 note off, 1 note on, 2 controller, 3 tempo
  int channel, a, b;
};

}  // namespace

Score parse_midi(const std::string& bytes, const std::string& name, Instrument instrument, const MidiOptions& options) {
  Reader r{bytes, name, 0, bytes.size()};
  if (bytes.size() > limits::kMaxMidiBytes)
    throw InvalidInput(name + ": is " + std::to_string(bytes.size()) + " bytes; a2b reads MIDI files of at most " +
                       std::to_string(limits::kMaxMidiBytes) + " bytes");
  if (bytes.size() < 4 || bytes.compare(0, 4, "MThd") != 0)
    throw InvalidInput(name + ": not a Standard MIDI File (no 'MThd' header)");
  r.pos = 4;
  const uint32_t header_len = r.be(4, "header length");
  if (header_len < 6) throw InvalidInput(name + ": the MIDI header is " + std::to_string(header_len) + " bytes, expected 6");
  const int format = static_cast<int>(r.be(2, "header"));
  const int ntracks = static_cast<int>(r.be(2, "header"));
  const int division = static_cast<int>(r.be(2, "header"));
  r.skip(header_len - 6, "header");
  if (format > 1) throw InvalidInput(name + ": MIDI type " + std::to_string(format) + " is not supported (only types 0 and 1)");
  if (division & 0x8000) throw InvalidInput(name + ": SMPTE time division is not supported (only ticks per quarter note)");
  if (division == 0) throw InvalidInput(name + ": the time division is 0 ticks per quarter note");
  // Every track takes at least its 8-byte chunk header: a count the file
  // cannot hold is refused before any track is read.
  if (uint64_t(ntracks) * 8 > r.end - r.pos)
    throw InvalidInput(name + ": the MIDI file is truncated (the header declares " + std::to_string(ntracks) +
                       " tracks, but only " + std::to_string(r.end - r.pos) + " bytes follow it)");
  if (options.track >= ntracks)
    throw InvalidInput(name + ": track " + std::to_string(options.track + 1) + " was chosen but the file has " +
                       std::to_string(ntracks) + " track(s)");

  std::vector<RawEvent> events;
  int order = 0;
  for (int t = 0; t < ntracks; ++t) {
    if (r.end - r.pos < 8)
      throw InvalidInput(name + ": the MIDI file is truncated (track " + std::to_string(t + 1) + " of " +
                         std::to_string(ntracks) + " is missing)");
    const std::string id = bytes.substr(r.pos, 4);
    r.pos += 4;
    const uint32_t len = r.be(4, "track length");
    if (len > r.end - r.pos)
      throw InvalidInput(name + ": the MIDI file is truncated (track " + std::to_string(t + 1) + " claims " +
                         std::to_string(len) + " bytes, " + std::to_string(r.end - r.pos) + " remain)");
    if (id != "MTrk") {  // unknown chunk: skip it, as the standard asks
      r.pos += len;
      --t;
      continue;
    }
    Reader tr{bytes, name, r.pos, r.pos + len};
    r.pos += len;
    uint64_t tick = 0;
    int status = 0;
    bool ended = false;
    while (tr.pos < tr.end && !ended) {
      if (events.size() > limits::kMaxMidiEvents)
        throw InvalidInput(name + ": has more than " + std::to_string(limits::kMaxMidiEvents) +
                           " note, controller and tempo events; a2b reads at most that many");
      tick += tr.var("delta time");
      int b = tr.u8("event");
      if (b < 0x80) {
        if (!status) throw InvalidInput(name + ": track " + std::to_string(t + 1) + " has data without a status byte");
        --tr.pos;  // running status
        b = status;
      }
      if (b == 0xFF) {
        const int type = tr.u8("meta event");
        const uint32_t n = tr.var("meta length");
        if (type == 0x51 && n == 3) {
          const size_t p = tr.pos;
          tr.skip(3, "tempo");
          const int us = (uint8_t(bytes[p]) << 16) | (uint8_t(bytes[p + 1]) << 8) | uint8_t(bytes[p + 2]);
          if (us == 0)  // 0 µs per quarter note would put every later note at the same instant
            throw InvalidInput(name + ": track " + std::to_string(t + 1) + " sets the tempo to 0 microseconds per quarter note");
          events.push_back({tick, t, order++, 3, 0, us, 0});
        } else {
          tr.skip(n, "meta event");
        }
        if (type == 0x2F) ended = true;
        continue;
      }
      if (b == 0xF0 || b == 0xF7) {
        tr.skip(tr.var("SysEx length"), "SysEx");
        continue;
      }
      if (b >= 0xF0) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", b);
        throw InvalidInput(name + ": track " + std::to_string(t + 1) + " has the system message " + hex +
                           " inside a file");
      }
      status = b;
      const int kind = b & 0xF0, ch = b & 0x0F;
      const int d1 = tr.u8("channel message") & 0x7F;
      int d2 = 0;
      if (kind != 0xC0 && kind != 0xD0) d2 = tr.u8("channel message") & 0x7F;
      if (kind == 0x90 && d2 > 0) events.push_back({tick, t, order++, 1, ch, d1, d2});
      else if (kind == 0x80 || kind == 0x90) events.push_back({tick, t, order++, 0, ch, d1, 0});
      else if (kind == 0xB0) events.push_back({tick, t, order++, 2, ch, d1, d2});
    }
    if (!ended && tr.pos >= tr.end) {
      // A track without its end-of-track event is tolerated only when its
      // last event was complete; Reader already threw for a cut event.
    }
  }

  // Tempo map (from every track), then ticks → seconds.
  std::stable_sort(events.begin(), events.end(), [](const RawEvent& a, const RawEvent& b) {
    return a.tick != b.tick ? a.tick < b.tick : a.order < b.order;
  });
  std::map<uint64_t, int> tempo{{0, 500000}};
  for (const RawEvent& e : events)
    if (e.kind == 3) tempo[e.tick] = e.a;
  std::vector<std::pair<uint64_t, double>> seconds_at;  // tick → seconds of each tempo change
  {
    double s = 0;
    uint64_t last = 0;
    int us = 500000;
    for (auto [tick, value] : tempo) {
      s += double(tick - last) * us / 1e6 / division;
      seconds_at.push_back({tick, s});
      last = tick, us = value;
    }
  }
  auto to_seconds = [&](uint64_t tick) {
    auto it = std::upper_bound(seconds_at.begin(), seconds_at.end(), std::make_pair(tick, 1e300));
    --it;
    return it->second + double(tick - it->first) * tempo[it->first] / 1e6 / division;
  };

  auto chosen = [&](const RawEvent& e) {
    if (options.track >= 0 && e.track != options.track) return false;
    if (options.channel >= 0) return e.channel == options.channel;
    return e.channel != 9;
  };
  Score score;
  score.instrument = instrument;
  score.source = score.piece = name;
  std::map<std::tuple<int, int, int>, std::deque<size_t>> open;  // (track, channel, pitch) → notes
  std::set<std::pair<int, int>> found;                              // (track, channel) with notes
  for (const RawEvent& e : events) {
    if (e.kind == 1) found.insert({e.track, e.channel});
    if (e.kind == 3 || !chosen(e)) continue;
    const double s = to_seconds(e.tick);
    if (e.kind == 1) {
      Note n;
      n.start = n.end = s;
      n.pitch = e.a, n.velocity = e.b, n.channel = e.channel, n.track = e.track;
      open[{e.track, e.channel, e.a}].push_back(score.notes.size());
      score.notes.push_back(n);
    } else if (e.kind == 0) {
      auto it = open.find({e.track, e.channel, e.a});
      if (it != open.end() && !it->second.empty()) {
        score.notes[it->second.front()].end = s;
        it->second.pop_front();
      }
    } else if (e.kind == 2 && (e.a == 64 || e.a == 1 || e.a == 11 || e.a == 7)) {
      score.controls.push_back({s, e.a, e.b});
    }
  }
  // Notes never switched off end with the last event of the file.
  const double last = events.empty() ? 0 : to_seconds(events.back().tick);
  for (auto& [key, list] : open)
    for (size_t i : list) score.notes[i].end = std::max(last, score.notes[i].start + 0.25);
  for (Note& n : score.notes)
    if (n.end <= n.start) n.end = n.start + 0.05;  // a note-off on the same tick: a very short note
  if (score.duration() > limits::kMaxScoreSeconds) {
    char msg[128];
    std::snprintf(msg, sizeof msg, ": the score lasts %.0f s; a2b performs at most %.0f s (%.1f hours)",
                  score.duration(), limits::kMaxScoreSeconds, limits::kMaxScoreSeconds / 3600);
    throw InvalidInput(name + msg);
  }

  if (score.notes.empty()) {
    std::string where;
    for (auto [t, c] : found) where += (where.empty() ? "" : ", ") + std::string("track ") + std::to_string(t + 1) +
                                       " channel " + std::to_string(c + 1);
    std::string chose = options.track >= 0 ? "track " + std::to_string(options.track + 1) : "any track";
    chose += options.channel >= 0 ? ", channel " + std::to_string(options.channel + 1) : ", any channel but 10 (drums)";
    throw InvalidInput(name + ": no notes on " + chose + (where.empty() ? "; the file has no notes at all"
                                                                        : "; notes are on " + where));
  }

  // Hands.
  if (instrument == Instrument::piano) {
    std::map<int, std::pair<double, int>> by_source;  // source → (pitch sum, count)
    std::set<int> tracks, channels;
    for (const Note& n : score.notes) tracks.insert(n.track), channels.insert(n.channel);
    const bool use_tracks = tracks.size() >= 2;
    const bool use_channels = !use_tracks && channels.size() >= 2;
    if (use_tracks || use_channels) {
      for (const Note& n : score.notes) {
        auto& p = by_source[use_tracks ? n.track : n.channel];
        p.first += n.pitch, p.second += 1;
      }
      int top = -1;
      double best = -1;
      for (auto& [src, p] : by_source)
        if (p.first / p.second > best) best = p.first / p.second, top = src;
      for (Note& n : score.notes) n.hand = (use_tracks ? n.track : n.channel) == top ? kRightHand : kLeftHand;
    } else {
      for (Note& n : score.notes) n.hand = n.pitch >= 60 ? kRightHand : kLeftHand;
    }
  } else {
    // The modulation wheel (CC1) sets the vibrato of the notes from its time
    // on: a note takes the last CC1 at or before its start (controls are in
    // time order).
    std::vector<Control> wheel;
    for (const Control& c : score.controls)
      if (c.controller == 1) wheel.push_back(c);
    for (Note& n : score.notes) {
      n.hand = kRightHand;
      const auto after = std::partition_point(wheel.begin(), wheel.end(),
                                              [&](const Control& c) { return n.start >= c.time - 1e-9; });
      if (after != wheel.begin()) n.vibrato = std::prev(after)->value / 127.0;
    }
  }
  score.sort();
  return score;
}

Score read_midi(const std::string& path, Instrument instrument, const MidiOptions& options) {
  std::string bytes, why;
  if (!read_whole_file(path, limits::kMaxMidiBytes, "MIDI", bytes, why)) throw InvalidInput(path + ": " + why);
  return parse_midi(bytes, path, instrument, options);
}

namespace {

void put_var(std::string& out, uint32_t v) {
  char buf[5];
  int n = 0;
  buf[n++] = static_cast<char>(v & 0x7F);
  while (v >>= 7) buf[n++] = static_cast<char>((v & 0x7F) | 0x80);
  while (n) out += buf[--n];
}

void put_be(std::string& out, uint32_t v, int n) {
  for (int i = n - 1; i >= 0; --i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}

}  // namespace

std::string encode_midi(const Score& score) {
  constexpr double kTicksPerSecond = 960;  // 480 per quarter at 120 bpm
  const int program = score.instrument == Instrument::piano ? 0 : 40;
  std::string out = "MThd";
  put_be(out, 6, 4), put_be(out, 1, 2), put_be(out, 3, 2), put_be(out, 480, 2);
  std::string tempo;
  put_var(tempo, 0), tempo += "\xFF\x51\x03", put_be(tempo, 500000, 3);
  put_var(tempo, 0), tempo += std::string("\xFF\x2F\x00", 3);
  out += "MTrk", put_be(out, static_cast<uint32_t>(tempo.size()), 4), out += tempo;
  for (int hand = 0; hand < 2; ++hand) {
    const int ch = hand;  // right hand channel 1, left hand channel 2
    struct E { uint64_t tick; int order; std::string msg; };
    std::vector<E> ev;
    for (const Note& n : score.notes) {
      if (n.hand != hand) continue;
      const uint64_t a = std::llround(n.start * kTicksPerSecond), b = std::max<uint64_t>(a + 1, std::llround(n.end * kTicksPerSecond));
      if (score.instrument == Instrument::violin)
        ev.push_back({a, 0, std::string{char(0xB0 | ch), char(1), char(std::lround(n.vibrato * 127))}});
      ev.push_back({a, 1, std::string{char(0x90 | ch), char(n.pitch), char(n.velocity)}});
      ev.push_back({b, -1, std::string{char(0x80 | ch), char(n.pitch), char(0)}});
    }
    for (const Control& c : score.controls)
        ev.push_back({uint64_t(std::llround(c.time * kTicksPerSecond)), 0,
                      std::string{char(0xB0 | ch), char(c.controller), char(c.value)}});
    std::stable_sort(ev.begin(), ev.end(), [](const E& x, const E& y) { return x.tick != y.tick ? x.tick < y.tick : x.order < y.order; });
    std::string data;
    put_var(data, 0), data += std::string{char(0xC0 | ch), char(program)};
    uint64_t now = 0;
    for (const E& e : ev) {
      put_var(data, static_cast<uint32_t>(e.tick - now));
      data += e.msg;
      now = e.tick;
    }
    put_var(data, 0), data += std::string("\xFF\x2F\x00", 3);
    out += "MTrk", put_be(out, static_cast<uint32_t>(data.size()), 4), out += data;
  }
  return out;
}

void write_midi(const std::string& path, const Score& score) {
  AtomicFile f(path);
  f.write(encode_midi(score));
  f.commit();
}

}  // namespace a2b::synth
