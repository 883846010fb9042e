// Accompaniment figures (native/synth/arrangement.h): each figure's pattern
// over a chord, the right hand untouched, rests kept, passing notes merged,
// and the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "common/error.h"
#include "synth/arrangement.h"

using namespace a2b::synth;

namespace {

Note note(double start, double end, int pitch, int hand, int velocity = 80) {
  Note n;
  n.start = start, n.end = end, n.pitch = pitch, n.hand = hand, n.velocity = velocity;
  n.track = hand == kLeftHand ? 2 : 1;
  return n;
}

// A chorale-like score: C major over a C bass (C3 and G3 in the left hand,
// E4 and C5 in the right) for 1 s, a rest, then G major over G2 for 1 s.
Score chorale() {
  Score s;
  s.instrument = Instrument::piano;
  s.source = "chorale.mid";
  s.notes = {note(0, 1, 48, kLeftHand), note(0, 1, 55, kLeftHand), note(0, 1, 64, kRightHand), note(0, 1, 72, kRightHand),
             note(2, 3, 43, kLeftHand), note(2, 3, 50, kLeftHand), note(2, 3, 59, kRightHand), note(2, 3, 67, kRightHand)};
  s.sort();
  return s;
}

std::vector<Note> left_hand(const Score& s) {
  std::vector<Note> out;
  for (const Note& n : s.notes)
    if (n.hand == kLeftHand) out.push_back(n);
  return out;
}

// The pitches of the first `count` notes (fewer if there are fewer).
std::vector<int> first_pitches(const std::vector<Note>& notes, size_t count) {
  std::vector<int> out;
  for (size_t i = 0; i < notes.size() && i < count; ++i) out.push_back(notes[i].pitch);
  return out;
}

}  // namespace

TEST(Arrangement, AlbertiPlaysBassTopMiddleTopOverTheChord) {
  const Score a = arranged(chorale(), Figure::alberti);
  EXPECT_EQ(a.source, "chorale.mid, left hand arranged: alberti");
  const std::vector<Note> left = left_hand(a);
  // 1 s in pulses of about 0.14 s: 7 per chord; C3 then the tones above it within an octave, E3 and G3.
  ASSERT_EQ(left.size(), 14u);
  const int expected[7] = {48, 55, 52, 55, 48, 55, 52};
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(left[i].pitch, expected[i]) << i;
    EXPECT_NEAR(left[i].start, i / 7.0, 1e-9) << i;
    EXPECT_EQ(left[i].track, 2);
  }
  EXPECT_EQ(left[7].pitch, 43);  // the second chord starts on its bass, G2
  // The rest between the chords stays a rest: nothing sounds in the left hand from 1 s to 2 s.
  for (const Note& n : left) EXPECT_TRUE(n.end <= 1 + 1e-9 || n.start >= 2 - 1e-9) << n.start;
  // The right hand is the score's.
  std::vector<Note> right;
  for (const Note& n : a.notes)
    if (n.hand == kRightHand) right.push_back(n);
  ASSERT_EQ(right.size(), 4u);
  EXPECT_EQ(right[0].pitch, 64);
  EXPECT_EQ(right[1].pitch, 72);
  EXPECT_EQ(right[2].pitch, 59);
}

TEST(Arrangement, StrideLeapsFromTheBassAnOctaveDownToTheChordAroundMiddleC) {
  const std::vector<Note> left = left_hand(arranged(chorale(), Figure::stride));
  // 1 s in pulses of 0.3 s: 3 per chord; bass C2 (an octave below the written C3), then E3 G3 struck together.
  ASSERT_GE(left.size(), 4u);
  EXPECT_EQ(first_pitches(left, 3), (std::vector<int>{36, 52, 55}));
  EXPECT_DOUBLE_EQ(left[1].start, left[2].start);
  int lowest = 127, highest = 0;
  for (const Note& n : left) lowest = std::min(lowest, n.pitch), highest = std::max(highest, n.pitch);
  EXPECT_GE(highest - lowest, 16);  // the hand leaps more than an octave every beat
}

TEST(Arrangement, BrokenChordsRiseTwoOctavesAndComeBack) {
  Score s = chorale();
  s.notes.resize(4);  // the C major chord alone
  for (Note& n : s.notes) n.end = 3;
  const std::vector<Note> left = left_hand(arranged(s, Figure::broken));
  // C3 E3 G3 E4 G4 C5 (the tones and the tones an octave up, then the bass two octaves up), and back down.
  EXPECT_EQ(first_pitches(left, 11), (std::vector<int>{48, 52, 55, 64, 67, 72, 67, 64, 55, 52, 48}));
}

TEST(Arrangement, AFigureReachingPastTheKeyboardFoldsBackIntoIt) {
  Score s = chorale();
  s.notes.resize(4);  // the C major chord alone, for 3 s: the whole way up
  for (Note& n : s.notes) n.pitch += 48, n.end = 3;  // C7 in the left hand: broken chords would climb to C9
  const std::vector<Note> left = left_hand(arranged(s, Figure::broken));
  int highest = 0;
  for (const Note& n : left) highest = std::max(highest, n.pitch);
  EXPECT_EQ(highest, 108);  // C9 folded back to C8
}

TEST(Arrangement, PassingNotesShareTheirChordsSpanAndWaltzAndBlockStrikeChords) {
  Score s = chorale();
  s.notes.push_back(note(0.1, 0.2, 50, kLeftHand));  // a passing note 0.1 s after the chord: the same span
  s.sort();
  const std::vector<Note> waltz = left_hand(arranged(s, Figure::waltz));
  EXPECT_EQ(waltz[0].pitch, 36);  // oom
  EXPECT_EQ(waltz[1].start, waltz[2].start);  // pah: D3 E3 G3 struck together (the passing D3 joins the chord)
  const std::vector<Note> block = left_hand(arranged(chorale(), Figure::block));
  // C3 E3 G3 on every pulse of the first second.
  ASSERT_GE(block.size(), 3u);
  EXPECT_EQ(first_pitches(block, 3), (std::vector<int>{48, 52, 55}));
  EXPECT_DOUBLE_EQ(block[0].start, block[2].start);
  // Under the melody: the bass at 0.8 of the written 80, the chord tones at 0.65.
  EXPECT_EQ(block[0].velocity, 64);
  EXPECT_EQ(block[1].velocity, 52);
}

TEST(Arrangement, AScoreOutOfOrderIsArrangedAsTheSortedOne) {
  Score shuffled = chorale();
  std::reverse(shuffled.notes.begin(), shuffled.notes.end());
  const std::vector<Note> a = left_hand(arranged(chorale(), Figure::alberti)), b = left_hand(arranged(shuffled, Figure::alberti));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].pitch, b[i].pitch) << i;
}

TEST(Arrangement, RefusesAViolinScoreAScoreWithoutALeftHandAndAnUnknownFigure) {
  Score violin = chorale();
  violin.instrument = Instrument::violin;
  EXPECT_THROW(arranged(violin, Figure::alberti), a2b::InvalidInput);
  Score right_only = chorale();
  right_only.notes.erase(std::remove_if(right_only.notes.begin(), right_only.notes.end(),
                                        [](const Note& n) { return n.hand == kLeftHand; }),
                         right_only.notes.end());
  try {
    arranged(right_only, Figure::alberti);
    FAIL() << "a score without a left hand was arranged";
  } catch (const a2b::InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()), "chorale.mid: no left-hand note to take the harmony from");
  }
  EXPECT_EQ(parse_figure("stride"), Figure::stride);
  try {
    parse_figure("boogie");
    FAIL() << "an unknown figure was accepted";
  } catch (const a2b::InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()), "figure 'boogie' is not one of alberti, broken, stride, waltz, block");
  }
}
