// The BEAT2 corpus reader on folders written by numpy (the real writer of BEAT2's files):
// listing, ids, splits, selection, lazy motion/audio loading, and errors that name the file.
#include "io/beat2_corpus.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "common/test_util.h"
#include "io/audio_features.h"
#include "io/npy.h"

namespace ikeer::io {
namespace {

namespace fs = std::filesystem;
using ikeer::testing::RunPython;
using ikeer::testing::ScratchDir;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Writes a BEAT2-layout folder with numpy: exactly BEAT2's keys, dtypes and shapes, and a float
// WAV written by hand (Python's `wave` cannot write format tag 3).
constexpr const char* kMakeCorpus = R"PY(
import os, struct, sys
import numpy as np
root = sys.argv[1]
os.makedirs(os.path.join(root, "smplxflame_30"))
os.makedirs(os.path.join(root, "wave16k"))
rng = np.random.default_rng(3)
ids = {"2_scott_0_1_1": "train", "2_scott_0_70_70": "val", "4_lawrence_0_75_75": "test",
       "6_carla_1_3_3": "train", "10_kieks_0_103_103": "additional"}
def wav(path, x):
    data = x.astype("<f4").tobytes()
    fmt = struct.pack("<HHIIHH", 3, 1, 16000, 64000, 4, 32)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(data)) + data
    open(path, "wb").write(b"RIFF" + struct.pack("<I", len(body)) + body)
for i, (sid, split) in enumerate(sorted(ids.items())):
    T = 40 + 10 * i
    poses = (rng.standard_normal((T, 165)) * 0.1).astype(np.float32)
    trans = np.tile(np.array([0.0, 1.25, 0.0]), (T, 1)) + rng.standard_normal((T, 3)) * 0.01
    save = np.savez_compressed if i % 2 else np.savez
    save(os.path.join(root, "smplxflame_30", sid + ".npz"), poses=poses, trans=trans,
         betas=(rng.standard_normal(300) * 0.5).astype(np.float32),
         expressions=np.zeros((T, 100)), model=np.array("smplx2020"), gender=np.array("neutral"),
         mocap_frame_rate=np.array(30, dtype=np.int32))
    np.save(os.path.join(root, "poses_" + sid + ".npy"), poses)
    if sid != "6_carla_1_3_3":   # one sequence without audio
        wav(os.path.join(root, "wave16k", sid + ".wav"),
            rng.standard_normal(int(T / 30 * 16000) + 9000).astype(np.float32) * 0.1)
with open(os.path.join(root, "train_test_split.csv"), "w") as f:
    f.write("id,type\n")
    for sid, split in ids.items():
        f.write(f"{sid},{split}\n")
    f.write("99_ghost_0_1_1,train\n")   # listed but no motion file
# Broken variants, outside the listing
np.savez(os.path.join(root, "bad_shape.npz"), poses=np.zeros((10, 164), np.float32),
         trans=np.zeros((10, 3)), mocap_frame_rate=np.array(30, dtype=np.int32))
# A generator's BEAT2-format file: Fortran-order expressions and poses, an object member,
# a float rate, bytes gender, big-endian trans; and one whose needed member is pickled.
gen_poses = (rng.standard_normal((12, 165)) * 0.1).astype(np.float32)
np.savez(os.path.join(root, "generated.npz"), poses=np.asfortranarray(gen_poses),
         trans=np.zeros((12, 3), '>f8'), betas=np.zeros(300, np.float16),
         expressions=np.asfortranarray(np.zeros((12, 100))), model=np.array("smplx2020"),
         gender=np.array(b"female"), mocap_frame_rate=np.array(30.0),
         meta=np.array([{"generator": "x"}], dtype=object))
np.save(os.path.join(root, "generated_poses.npy"), gen_poses)
np.savez(os.path.join(root, "pickled_poses.npz"), poses=np.array([gen_poses], dtype=object),
         trans=np.zeros((12, 3)))
np.savez(os.path.join(root, "bad_frames.npz"), poses=np.zeros((10, 165), np.float32),
         trans=np.zeros((9, 3)))
np.savez(os.path.join(root, "no_trans.npz"), poses=np.zeros((10, 165), np.float32))
print("ok")
)PY";

class Beat2CorpusTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("beat2");
    auto r = RunPython(kMakeCorpus, dir_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path root() { return dir_->path(); }
  static ScratchDir* dir_;
};
ScratchDir* Beat2CorpusTest::dir_ = nullptr;

TEST_F(Beat2CorpusTest, ListsSequencesWithIdFieldsAndSplits) {
  Beat2Corpus c = Beat2Corpus::Open(root().string());
  ASSERT_EQ(c.sequences().size(), 5u);
  std::vector<std::string> ids;
  for (const auto& s : c.sequences()) ids.push_back(s.id);
  EXPECT_THAT(ids, ElementsAre("10_kieks_0_103_103", "2_scott_0_1_1", "2_scott_0_70_70",
                               "4_lawrence_0_75_75", "6_carla_1_3_3"));
  const SequenceRef& s = c.sequences()[2];
  EXPECT_EQ(s.TagInt("speaker_id"), 2);
  EXPECT_EQ(s.Tag("speaker"), "scott");
  EXPECT_EQ(s.TagInt("kind"), 0);
  EXPECT_EQ(s.TagInt("index_start"), 70);
  EXPECT_EQ(s.Tag("emotion"), "happiness");  // 65-72
  EXPECT_EQ(s.split, "val");
  EXPECT_EQ(c.sequences()[0].Tag("emotion"), "fear");          // 103-110
  EXPECT_EQ(c.sequences()[3].Tag("emotion"), "anger");         // 73-80
  EXPECT_EQ(c.sequences()[4].Tag("emotion"), "conversation");  // type 1
  EXPECT_EQ(c.sequences()[1].Tag("emotion"), "neutral");
  EXPECT_EQ(fs::path(s.motion_path), root() / "smplxflame_30" / "2_scott_0_70_70.npz");
  EXPECT_EQ(fs::path(s.audio_path), root() / "wave16k" / "2_scott_0_70_70.wav");
  EXPECT_THAT(c.missing_motion_ids(), ElementsAre("99_ghost_0_1_1"));
}

TEST_F(Beat2CorpusTest, SelectsBySplitSpeakerAndIdPattern) {
  Beat2Corpus c = Beat2Corpus::Open(root().string());
  auto ids = [](const std::vector<SequenceRef>& refs) {
    std::vector<std::string> out;
    for (const auto& r : refs) out.push_back(r.id);
    return out;
  };
  EXPECT_THAT(ids(c.Select({{"train"}, {}, {}, {}, 0})),
              ElementsAre("2_scott_0_1_1", "6_carla_1_3_3"));
  EXPECT_THAT(ids(c.Select({{}, {"scott"}, {}, {}, 0})),
              ElementsAre("2_scott_0_1_1", "2_scott_0_70_70"));
  EXPECT_THAT(ids(c.Select({{}, {"4", "10"}, {}, {}, 0})),
              ElementsAre("10_kieks_0_103_103", "4_lawrence_0_75_75"));
  EXPECT_THAT(ids(c.Select({{}, {}, {"*_0_7*"}, {}, 0})),
              ElementsAre("2_scott_0_70_70", "4_lawrence_0_75_75"));
  EXPECT_THAT(ids(c.Select({{}, {}, {}, {"2_*"}, 2})),
              ElementsAre("10_kieks_0_103_103", "4_lawrence_0_75_75"));
}

TEST_F(Beat2CorpusTest, LoadsMotionExactlyAsNumpyWroteIt) {
  for (const std::string id : {"2_scott_0_1_1", "2_scott_0_70_70"}) {  // savez and savez_compressed
    SmplxMotion m = Beat2Corpus::LoadMotion((root() / "smplxflame_30" / (id + ".npz")).string());
    EXPECT_EQ(m.fps, 30);
    EXPECT_EQ(m.model, "smplx2020");
    EXPECT_EQ(m.gender, "neutral");
    EXPECT_EQ(m.betas.size(), 300);
    ASSERT_EQ(m.poses.cols(), 165);
    ASSERT_EQ(m.trans.rows(), m.poses.rows());
    // Row-major (C order) layout preserved: compare against the same array saved as .npy.
    auto check = RunPython(R"PY(
import sys, numpy as np
p = np.load(sys.argv[1])
print(repr(float(p[3, 7])), repr(float(p[-1, 164])), p.shape[0])
)PY",
                           (root() / ("poses_" + id + ".npy")).string());
    ASSERT_EQ(check.exit_code, 0) << check.output;
    std::istringstream in(check.output);
    double a, b;
    int T;
    in >> a >> b >> T;
    EXPECT_EQ(m.frames(), T);
    EXPECT_EQ(m.poses(3, 7), a);
    EXPECT_EQ(m.poses(T - 1, 164), b);
  }
}

TEST_F(Beat2CorpusTest, MalformedMotionNamesTheFileAndTheProblem) {
  try {
    Beat2Corpus::LoadMotion((root() / "bad_shape.npz").string());
    FAIL();
  } catch (const MotionShapeError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad_shape.npz"));
    EXPECT_THAT(e.what(), HasSubstr("'poses' has shape (10, 164), expected (T, 165)"));
  }
  try {
    Beat2Corpus::LoadMotion((root() / "bad_frames.npz").string());
    FAIL();
  } catch (const MotionShapeError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'poses' has 10 frames but 'trans' has 9"));
  }
  try {
    Beat2Corpus::LoadMotion((root() / "no_trans.npz").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no_trans.npz"));
    EXPECT_THAT(e.what(), HasSubstr("trans"));
  }
  EXPECT_THROW(Beat2Corpus::LoadAudio((root() / "wave16k" / "6_carla_1_3_3.wav").string()), Error);
}

// Only the members BEAT2's layout needs are decoded, in whatever layout numpy wrote them.
TEST_F(Beat2CorpusTest, GeneratedFilesWithForeignMembersLoad) {
  const NpzArchive npz = NpzArchive::Open((root() / "generated.npz").string());
  const SmplxMotion m = Beat2Corpus::LoadMotion(npz);
  EXPECT_EQ(m.frames(), 12);
  EXPECT_EQ(m.fps, 30.0);
  EXPECT_EQ(m.gender, "female");
  const std::vector<float> expected =
      ReadNpyFile((root() / "generated_poses.npy").string()).ToFloats();
  for (int t = 0; t < 12; ++t) {
    for (int k = 0; k < 165; ++k) ASSERT_EQ(m.poses(t, k), expected[t * 165 + k]) << t << " " << k;
  }
  EXPECT_THAT([&] { Beat2Corpus::LoadMotion((root() / "pickled_poses.npz").string()); },
              ::testing::ThrowsMessage<Error>(
                  AllOf(HasSubstr("pickled_poses.npz: member 'poses' is a pickled object array"),
                        HasSubstr("expected a numeric array, shape (T, 165)"))));
}

TEST_F(Beat2CorpusTest, AudioAlignsByTimeWhateverItsLength) {
  const std::string id = "2_scott_0_1_1";
  SmplxMotion m = Beat2Corpus::LoadMotion((root() / "smplxflame_30" / (id + ".npz")).string());
  Audio a = Beat2Corpus::LoadAudio((root() / "wave16k" / (id + ".wav")).string());
  EXPECT_EQ(a.sample_rate, 16000);
  EXPECT_GT(a.duration_s(), m.duration_s());  // longer than the motion, as in BEAT2
  AudioSpan span = AudioForMotion(a, m.frames(), m.fps);
  // frame i <-> sample i * 16000 / 30, exactly: T frames span round(T * 1600 / 3) samples.
  EXPECT_EQ(static_cast<int64_t>(span.audio.samples.size()),
            static_cast<int64_t>(std::llround(m.frames() * 16000.0 / 30.0)));
  EXPECT_FALSE(span.audio_shorter);
  EXPECT_EQ(span.audio.samples[1234], a.samples[1234]);
}

TEST_F(Beat2CorpusTest, MissingFolderIsAClearError) {
  try {
    Beat2Corpus::Open((root() / "nope").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("nope: corpus folder not found"));
  }
  try {
    Beat2Corpus::Open((root() / "smplxflame_30").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("not a BEAT2 folder"));
  }
}

TEST(Beat2Id, ParsesTheFieldsAndRejectsOtherNames) {
  SequenceRef r;
  ASSERT_TRUE(ParseBeat2Id("30_katya_1_12_12", &r));
  EXPECT_EQ(r.TagInt("speaker_id"), 30);
  EXPECT_EQ(r.Tag("speaker"), "katya");
  EXPECT_EQ(r.TagInt("kind"), 1);
  EXPECT_EQ(r.TagInt("index_start"), 12);
  EXPECT_EQ(r.TagInt("index_end"), 12);
  SequenceRef bad;
  EXPECT_FALSE(ParseBeat2Id("scott_0_1_1", &bad));
  EXPECT_FALSE(ParseBeat2Id("2_scott_x_1_1", &bad));
  EXPECT_EQ(Beat2Emotion(0, 64), "neutral");
  EXPECT_EQ(Beat2Emotion(0, 65), "happiness");
  EXPECT_EQ(Beat2Emotion(0, 118), "disgust");
}

}  // namespace
}  // namespace ikeer::io
