// Standard MIDI File reading (native/synth/score.h): types 0 and 1, running
// status, tempo maps, the track/channel choice, and the errors for truncated
// files and channels without notes.
#include <gtest/gtest.h>

#include <string>

#include "common/error.h"
#include "synth/generator.h"
#include "synth/score.h"

using namespace a2b::synth;

namespace {

std::string be(uint32_t v, int n) {
  std::string s;
  for (int i = n - 1; i >= 0; --i) s += char((v >> (8 * i)) & 0xFF);
  return s;
}
std::string chunk(const std::string& id, const std::string& data) { return id + be(uint32_t(data.size()), 4) + data; }
std::string header(int format, int tracks, int division) { return chunk("MThd", be(format, 2) + be(tracks, 2) + be(division, 2)); }
const std::string kEnd("\x00\xFF\x2F\x00", 4);

}  // namespace

TEST(Midi, Type0WithRunningStatusAndTempoChange) {
  // 480 ticks per quarter; 120 bpm, then 60 bpm from tick 960.
  std::string t;
  t += std::string("\x00\xFF\x51\x03", 4) + be(500000, 3);
  t += std::string("\x00\x90\x3C\x40", 4);           // C4 on at 0
  t += std::string("\x83\x60\x3C\x00", 4);           // 480 ticks later, running status: velocity 0 = off
  t += std::string("\x00\x40\x50", 3);               // E4 on (running status)
  t += std::string("\x83\x60\xFF\x51\x03", 5) + be(1000000, 3);  // tick 960: 60 bpm
  t += std::string("\x00\x80\x40\x00", 4);           // E4 off at tick 960 = 1.0 s
  t += std::string("\x00\x91\x43\x60", 4);           // G4 on channel 2 at 1.0 s
  t += std::string("\x83\x60\x81\x43\x00", 5);       // off at tick 1440 = 2.0 s
  t += kEnd;
  const std::string file = header(0, 1, 480) + chunk("MTrk", t);
  Score s = parse_midi(file, "t.mid", Instrument::piano);
  ASSERT_EQ(s.notes.size(), 3u);
  EXPECT_NEAR(s.notes[0].start, 0.0, 1e-9);
  EXPECT_NEAR(s.notes[0].end, 0.5, 1e-9);
  EXPECT_EQ(s.notes[1].pitch, 64);
  EXPECT_NEAR(s.notes[1].start, 0.5, 1e-9);
  EXPECT_NEAR(s.notes[1].end, 1.0, 1e-9);
  EXPECT_NEAR(s.notes[2].start, 1.0, 1e-9);
  EXPECT_NEAR(s.notes[2].end, 2.0, 1e-9);
  EXPECT_EQ(s.notes[2].channel, 1);

  MidiOptions only2;
  only2.channel = 1;
  s = parse_midi(file, "t.mid", Instrument::piano, only2);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_EQ(s.notes[0].pitch, 67);
}

TEST(Midi, Type1TracksBecomeHands) {
  const std::string tempo = chunk("MTrk", std::string("\x00\xFF\x51\x03", 4) + be(500000, 3) + kEnd);
  const std::string high = chunk("MTrk", std::string("\x00\x90\x48\x50\x83\x60\x80\x48\x00", 9) + kEnd);
  const std::string low = chunk("MTrk", std::string("\x00\x90\x3E\x50\x83\x60\x80\x3E\x00", 9) + kEnd);  // D4: above 60 yet left
  const Score s = parse_midi(header(1, 3, 480) + tempo + high + low, "t.mid", Instrument::piano);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_EQ(s.notes[0].pitch, 62);
  EXPECT_EQ(s.notes[0].hand, kLeftHand);
  EXPECT_EQ(s.notes[1].hand, kRightHand);
  MidiOptions t3;
  t3.track = 2;
  EXPECT_EQ(parse_midi(header(1, 3, 480) + tempo + high + low, "t.mid", Instrument::piano, t3).notes.size(), 1u);
}

TEST(Midi, DrumsAreLeftOutUnlessChosen) {
  const std::string t = chunk("MTrk", std::string("\x00\x99\x24\x50\x60\x89\x24\x00\x00\x90\x3C\x50\x60\x80\x3C\x00", 16) + kEnd);
  EXPECT_EQ(parse_midi(header(0, 1, 96) + t, "d.mid", Instrument::piano).notes.size(), 1u);
  MidiOptions drums;
  drums.channel = 9;
  EXPECT_EQ(parse_midi(header(0, 1, 96) + t, "d.mid", Instrument::piano, drums).notes[0].pitch, 36);
}

TEST(Midi, TruncatedFilesAreRefusedWithTheReason) {
  const std::string t = chunk("MTrk", std::string("\x00\x90\x3C\x40\x60\x80\x3C\x00", 8) + kEnd);
  const std::string file = header(0, 1, 96) + t;
  for (size_t cut : {size_t(3), size_t(10), size_t(16), file.size() - 6, file.size() - 1}) {
    try {
      parse_midi(file.substr(0, cut), "cut.mid", Instrument::piano);
      ADD_FAILURE() << "a file cut at byte " << cut << " was accepted";
    } catch (const a2b::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("cut.mid"), std::string::npos) << e.what();
    }
  }
  try {  // a track whose event is cut inside its declared length
    std::string inner = std::string("\x00\x90\x3C", 3);
    parse_midi(header(0, 1, 96) + chunk("MTrk", inner), "short.mid", Instrument::piano);
    FAIL();
  } catch (const a2b::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

TEST(Midi, NoNotesOnTheChosenChannelSaysWhereTheNotesAre) {
  const std::string t = chunk("MTrk", std::string("\x00\x92\x3C\x40\x60\x82\x3C\x00", 8) + kEnd);
  MidiOptions o;
  o.channel = 0;
  try {
    parse_midi(header(0, 1, 96) + t, "c.mid", Instrument::violin, o);
    FAIL();
  } catch (const a2b::InvalidInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no notes on any track, channel 1"), std::string::npos) << m;
    EXPECT_NE(m.find("track 1 channel 3"), std::string::npos) << m;
  }
  EXPECT_THROW(parse_midi("RIFF0000", "x.mid", Instrument::piano), a2b::InvalidInput);
  EXPECT_THROW(parse_midi(header(2, 1, 96) + t, "x.mid", Instrument::piano), a2b::InvalidInput);
}

TEST(Midi, GeneratedScoresRoundTripThroughAFile) {
  GeneratorOptions g;
  g.seconds = 20;
  g.seed = 7;
  for (Instrument inst : {Instrument::piano, Instrument::violin}) {
    g.instrument = inst;
    const Score a = generate_score(g);
    const Score b = parse_midi(encode_midi(a), "rt.mid", inst);
    ASSERT_EQ(a.notes.size(), b.notes.size());
    for (size_t i = 0; i < a.notes.size(); ++i) {
      EXPECT_NEAR(a.notes[i].start, b.notes[i].start, 1.0 / 960 + 1e-9) << i;
      EXPECT_EQ(a.notes[i].pitch, b.notes[i].pitch) << i;
      EXPECT_EQ(a.notes[i].velocity, b.notes[i].velocity) << i;
      if (inst == Instrument::piano) {
        EXPECT_EQ(a.notes[i].hand, b.notes[i].hand) << i;
      }
    }
  }
}

TEST(Midi, TransposedMovesEveryNoteAndFoldsTheEdgesByOctaves) {
  Score s;
  s.instrument = Instrument::piano;
  s.source = "piece.mid";
  auto add = [&](double start, int pitch, int hand) {
    Note n;
    n.start = start, n.end = start + 0.5, n.pitch = pitch, n.hand = hand;
    s.notes.push_back(n);
  };
  add(0, 60, kRightHand), add(0, 104, kRightHand), add(0, 92, kRightHand), add(1, 30, kLeftHand);
  s.controls.push_back({0.5, 64, 127});
  s.sort();

  const Score up = transposed(s, 7);
  // 60 → 67; 104 → 111, folded to 99; 92 → 99 as well, at the same onset: one is dropped.
  ASSERT_EQ(up.notes.size(), 3u);
  EXPECT_EQ(up.notes[0].pitch, 67);
  EXPECT_EQ(up.notes[1].pitch, 99);
  EXPECT_EQ(up.notes[2].pitch, 37);
  EXPECT_EQ(up.notes[2].hand, kLeftHand);
  EXPECT_DOUBLE_EQ(up.notes[2].start, 1);
  EXPECT_EQ(up.controls.size(), 1u);
  EXPECT_EQ(up.source, "piece.mid, transposed +7");

  const Score down = transposed(s, -12);  // 30 → 18, below A0: back up to 30
  EXPECT_EQ(down.notes.back().pitch, 30);
  EXPECT_EQ(down.source, "piece.mid, transposed -12");
  EXPECT_EQ(transposed(s, 0).source, "piece.mid");

  // The score's own unisons stay, and 0 semitones is the score as written,
  // even a note outside the range.
  add(2, 64, kRightHand), add(2, 64, kLeftHand), add(3, 110, kRightHand);
  s.sort();
  const Score same = transposed(s, 0);
  ASSERT_EQ(same.notes.size(), s.notes.size());
  for (size_t i = 0; i < same.notes.size(); ++i) EXPECT_EQ(same.notes[i].pitch, s.notes[i].pitch);
  const Score step = transposed(s, 2);
  int e4_sharp = 0;
  for (const Note& n : step.notes) e4_sharp += n.start == 2 && n.pitch == 66;
  EXPECT_EQ(e4_sharp, 2);

  Score violin = s;
  violin.instrument = Instrument::violin;
  for (const Note& n : transposed(violin, -5).notes) {  // 55 (G3) … 100 (E7)
    EXPECT_GE(n.pitch, 55);
    EXPECT_LE(n.pitch, 100);
  }
}
