// Ingestion (native/dataset): OpenPose parsing and its refusals, the paper's
// frame filtering with counted reasons, the similarity alignment that undoes
// a recital camera, and the 24 → 96 Hz upsampling.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "common/error.h"
#include "dataset/ingest.h"
#include "synth/generator.h"
#include "synth/take.h"

using namespace a2b;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("a2b_test_dataset_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

synth::Score short_piece(uint64_t seed) {
  synth::GeneratorOptions g;
  g.seconds = 12, g.seed = seed;
  return synth::generate_score(g);
}

}  // namespace

TEST(OpenPose, ParsesBody25Coco18AndRefusesWrongLengths) {
  std::vector<dataset::Detection> people;
  std::string why;
  std::string body25 = "[", coco = "[", hand = "[";
  for (int i = 0; i < 25; ++i) body25 += (i ? "," : "") + std::to_string(100 + i) + ",200,0.9";
  for (int i = 0; i < 18; ++i) coco += (i ? "," : "") + std::to_string(100 + i) + ",200,0.9";
  for (int i = 0; i < 21; ++i) hand += (i ? "," : "") + std::to_string(300 + i) + ",400,0.5";
  body25 += "]", coco += "]", hand += "]";
  ASSERT_TRUE(dataset::parse_openpose("{\"people\":[{\"pose_keypoints_2d\":" + body25 + ",\"hand_right_keypoints_2d\":" + hand +
                                          ",\"hand_left_keypoints_2d\":[]}]}", people, why)) << why;
  ASSERT_EQ(people.size(), 1u);
  EXPECT_EQ(people[0].xy[2 * 7], 107);
  EXPECT_EQ(people[0].xy[2 * 8], 300);
  EXPECT_EQ(people[0].c[29], 0) << "a hand not seen is missing, c = 0";
  ASSERT_TRUE(dataset::parse_openpose("{\"people\":[{\"pose_keypoints_2d\":" + coco + "}]}", people, why)) << why;
  EXPECT_EQ(people[0].xy[2 * 5], 105);
  ASSERT_TRUE(dataset::parse_openpose("{\"people\":[]}", people, why));
  EXPECT_TRUE(people.empty());
  EXPECT_FALSE(dataset::parse_openpose("{\"people\":[{\"pose_keypoints_2d\":[1,2,3]}]}", people, why));
  EXPECT_NE(why.find("expected 75 (BODY_25) or 54 (COCO-18)"), std::string::npos) << why;
  EXPECT_FALSE(dataset::parse_openpose("{\"people\":[{\"pose_keypoints_2d\":" + body25 + ",\"hand_left_keypoints_2d\":[1,2]}]}", people, why));
  EXPECT_FALSE(dataset::parse_openpose("{\"people\": [", people, why));
  EXPECT_EQ(why, "not valid JSON");
  EXPECT_FALSE(dataset::parse_openpose("[1, 2]", people, why));

}

TEST(Ingest, AlignmentUndoesTheCameraAndUpsamplingHitsFrames) {
  const synth::Score s = short_piece(3);
  synth::TakeOptions plain;
  const fs::path a = scratch("plain"), b = scratch("camera");
  const synth::Performance pa = synth::write_take(a.string(), s, plain);
  synth::TakeOptions cam = plain;
  cam.performer.camera_variation = true;
  const synth::Performance pb = synth::write_take(b.string(), s, cam);
  ASSERT_NE(pb.camera[0], 1.0);
  const auto ref = dataset::reference_pose(a.string());
  dataset::IngestOptions o;
  dataset::IngestReport ra, rb;
  const train::Dataset da = dataset::ingest({a.string()}, ref, o, ra), db = dataset::ingest({b.string()}, ref, o, rb);
  ASSERT_EQ(da.sequences.size(), db.sequences.size());
  // The same motion filmed by another camera comes back to the reference frame: ≤ 0.5 px (the
  // per-coordinate medians that estimate the similarity are not exactly rotation-equivariant).
  double worst = 0;
  for (size_t q = 0; q < da.sequences.size(); ++q)
    for (size_t i = 0; i < da.sequences[q].keypoints.size(); ++i)
      worst = std::max(worst, double(std::abs(da.sequences[q].keypoints[i] - db.sequences[q].keypoints[i])));
  EXPECT_LT(worst, 0.5);
  EXPECT_NEAR(rb.takes[0].alignment[0], 1 / pb.camera[0], 1e-3);
  // Two takes of one score are one piece, for training's validation.
  EXPECT_EQ(da.sequences[0].piece, "generator seed 3");
  EXPECT_EQ(db.sequences[0].piece, da.sequences[0].piece);
  EXPECT_NEAR(rb.takes[0].alignment[1], -pb.camera[1], 1e-3);
  // Step 4k is frame k exactly; step 4k + 2 halfway to frame k + 1 (clean take: one sequence from frame 0,
  // unless the 10 % jump rule cut it, which the report would show).
  ASSERT_TRUE(ra.dropped.empty()) << ra.to_json();
  const train::Sequence& q = da.sequences[0];
  float xy[100], c[50];
  synth::person_to_keypoints(pa.frames[10][0], xy, c);
  synth::Person next = pa.frames[11][0];
  float xy1[100];
  synth::person_to_keypoints(next, xy1, c);
  for (int i = 0; i < 100; ++i) {
    EXPECT_NEAR(q.keypoints[40 * 100 + i], xy[i], 0.01) << i;
    EXPECT_NEAR(q.keypoints[42 * 100 + i], 0.5f * (xy[i] + xy1[i]), 0.01) << i;
  }
  EXPECT_EQ(q.features.size(), size_t(q.steps) * 28);
  fs::remove_all(a.parent_path());
}

TEST(Ingest, CorruptFramesAreDroppedAndCountedByReason) {
  const synth::Score s = short_piece(4);
  synth::TakeOptions o;
  o.corruption.missing_hand_rate = 0.1, o.corruption.wrong_person_rate = 0.03, o.corruption.extra_person_rate = 0.1;
  o.corruption.low_confidence_rate = 0.03, o.corruption.seed = 5;
  const fs::path dir = scratch("damaged");
  synth::write_take(dir.string(), s, o);
  // Damage the files themselves too: one not JSON, one with wrong lengths, one with nobody.
  std::ofstream(dir / "pose" / "frame_000000000005_keypoints.json") << "{\"people\": [";
  std::ofstream(dir / "pose" / "frame_000000000006_keypoints.json") << "{\"people\":[{\"pose_keypoints_2d\":[1,2,3]}]}";
  std::ofstream(dir / "pose" / "frame_000000000007_keypoints.json") << "{\"version\":1.3,\"people\":[]}";
  dataset::IngestReport r;
  const auto ref = dataset::reference_pose(dir.string());
  const train::Dataset d = dataset::ingest({dir.string()}, ref, {}, r);
  EXPECT_EQ(r.dropped["malformed"], 2);
  EXPECT_EQ(r.dropped["no_person"], 1);
  EXPECT_GT(r.dropped["missing"], 0);
  EXPECT_GT(r.dropped["low_confidence"], 0);
  EXPECT_GT(r.dropped["jump"], 0) << "frames of someone else";
  EXPECT_GT(r.takes[0].several_people, 0);
  int64_t dropped = 0;
  for (auto& [k, v] : r.dropped) dropped += v;
  EXPECT_EQ(r.kept + dropped, r.frames);
  // Every kept keypoint is in the picture: nothing read a missing point as (0, 0).
  for (const auto& q : d.sequences)
    for (float v : q.keypoints) ASSERT_GT(v, 50.f);
  // Not filtering keeps every parsed frame that shows somebody.
  dataset::IngestOptions raw;
  raw.filter = false;
  dataset::IngestReport rr;
  dataset::ingest({dir.string()}, ref, raw, rr);
  EXPECT_EQ(rr.dropped.count("jump") + rr.dropped.count("missing"), 0u);
  fs::remove_all(dir.parent_path());
}

// A take's piece: its "piece", else its "source" (takes written before "piece"), else its folder.
TEST(Ingest, SidecarNamesThePieceOrFallsBackToSourceThenFolder) {
  const std::string base = R"({"image_width": 1920, "image_height": 1080, "fps": 24, "audio": "a.wav")";
  EXPECT_EQ(dataset::parse_sidecar(base + R"(, "piece": "p.mid", "source": "p.mid, transposed +2"})", "t/x").piece,
            "p.mid");
  EXPECT_EQ(dataset::parse_sidecar(base + R"(, "source": "s.mid"})", "t/x").piece, "s.mid");
  EXPECT_EQ(dataset::parse_sidecar(base + "}", "t/./x").piece, "t/x");
  EXPECT_THROW(dataset::parse_sidecar(base + R"(, "piece": 3})", "t/x"), InvalidInput);
}

TEST(Ingest, RefusesNormalisedCoordinatesTheSidecarDoesNotDeclare) {
  const fs::path dir = scratch("normalised");
  fs::create_directories(dir / "pose");
  std::string pose = "[";
  for (int i = 0; i < 25; ++i) pose += (i ? "," : "") + std::string("0.5,0.4,0.9");
  pose += "]";
  for (int k = 0; k < 30; ++k)
    std::ofstream(dir / "pose" / ("v_" + std::string(11, '0') + std::to_string(k % 10) + "_keypoints.json"))
        << "{\"people\":[{\"pose_keypoints_2d\":" << pose << "}]}";
  EXPECT_THROW(dataset::reference_pose(dir.string()), InvalidInput);  // no sidecar at all
  std::ofstream(dir / "take.json") << "{\"image_width\": 1920, \"image_height\": 1080, \"fps\": 24, \"audio\": \"a.wav\"}";
  try {
    dataset::reference_pose(dir.string());
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("look normalised"), std::string::npos) << e.what();
  }
  fs::remove_all(dir.parent_path());
}
