// What a corpus listing knows about one sequence before anything is loaded: format-free, so the
// engine can select, shard and resume any corpus the same way.
#pragma once

#include <map>
#include <string>

namespace ikeer::io {

struct SequenceRef {
  std::string id;           // unique in the corpus (BEAT2: 2_scott_0_1_1; AMASS: relative path)
  std::string split;        // train / val / test / additional / unknown
  std::string motion_path;  // absolute path of the motion file
  std::string audio_path;   // absolute path of the audio file (may not exist, or be empty)
  // What the format knows about the sequence, by name. BEAT2 (from the id): speaker ("scott"),
  // speaker_id ("2"), kind ("0" speech, "1" conversation), index_start, index_end, emotion.
  std::map<std::string, std::string> tags;

  // The tag's value, or `fallback` when the sequence has no such tag.
  const std::string& Tag(const std::string& name, const std::string& fallback = Empty()) const {
    auto it = tags.find(name);
    return it == tags.end() ? fallback : it->second;
  }
  // The tag as an integer, or `fallback` when it is absent or not an integer.
  int TagInt(const std::string& name, int fallback = 0) const;

 private:
  static const std::string& Empty() {
    static const std::string empty;
    return empty;
  }
};

}  // namespace ikeer::io
