// What a corpus listing knows about one sequence before anything is loaded.
#pragma once

#include <string>

namespace ikeer::io {

struct SequenceRef {
  std::string id;           // BEAT2: "{speakerId}_{name}_{type}_{start}_{end}", e.g. 2_scott_0_1_1
  std::string split;        // train / val / test / additional (train_test_split.csv)
  int speaker_id = 0;       // 2
  std::string speaker;      // "scott"
  int kind = 0;             // 0 = speech, 1 = conversation
  int index_start = 0;      // the {start} field
  int index_end = 0;        // the {end} field
  std::string emotion;      // neutral/happiness/... (speech) or "conversation"
  std::string motion_path;  // absolute path of smplxflame_30/<id>.npz
  std::string audio_path;   // absolute path of wave16k/<id>.wav (may not exist)
};

}  // namespace ikeer::io
