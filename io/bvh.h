// Biovision BVH motion files: the hierarchy (any tree, any joint names) and the frame rows,
// parsed exactly as written. FK, units and axes are io/bvh_fk.h's business.
//
// What is read: one or more ROOT trees; JOINT and End Site blocks nested to any depth; per
// joint an OFFSET and a CHANNELS list of 0-6 distinct channels in any order (3 rotations, or 3
// positions + 3 rotations, or any other subset); joint names that hold spaces, colons or other
// punctuation ("mixamorig:LeftArm", "Left Arm": the name is the rest of the line); a brace on
// the JOINT line or its own line; LF, CRLF or CR line ends; tabs; a UTF-8 byte-order mark;
// keywords in any letter case. Then `Frames:` and `Frame Time:` and one row of numbers per
// frame. The rows are what count: a `Frames:` header that disagrees with them is reported in
// `warnings` and otherwise ignored.
//
// Errors (ikeer::Error, "<file>:<line>: <problem>"): a malformed hierarchy (unknown keyword,
// missing brace, missing OFFSET, duplicate channel, End Site with channels, duplicate joint
// name), a row with the wrong number of values, a non-finite or non-numeric value, a
// non-positive frame time, no channels at all; and input past `BvhLimits`, refused as soon as
// it is seen (a file claiming 10^7 joints stops at the first joint past the limit, and the
// `Frames:` header never sizes an allocation).
//
// End Sites become joints too (they carry the skeleton's tips: head top, toe tips), flagged
// `end_site`, without channels, named "<parent name>_End" (with a number after it when a
// joint has several).
//
// Thread safety: free functions without shared state.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ikeer::io {

enum class BvhChannel : uint8_t {
  kXposition,
  kYposition,
  kZposition,
  kXrotation,
  kYrotation,
  kZrotation,
};
// "Xposition", ..., "Zrotation".
std::string_view BvhChannelName(BvhChannel c);
inline bool IsRotation(BvhChannel c) { return c >= BvhChannel::kXrotation; }
// 0, 1, 2 for X, Y, Z.
inline int ChannelAxis(BvhChannel c) { return static_cast<int>(c) % 3; }

struct BvhJoint {
  std::string name;
  int parent = -1;  // index into BvhFile::joints; -1 for a ROOT
  bool end_site = false;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // in the parent's frame, file units
  std::vector<BvhChannel> channels;                  // in the file's order
  int first_column = 0;                              // column of channels[0] in a frame row
  int line = 0;                                      // where the joint is declared (1-based)
};

// Bounds on what a file may claim; past them the parse stops with an Error.
struct BvhLimits {
  int64_t max_file_bytes = int64_t{1} << 31;  // 2 GiB
  int max_joints = 4096;                      // including End Sites
  int max_depth = 512;                        // nesting of JOINT blocks
  int64_t max_frames = 50'000'000;            // rows
  size_t max_name_bytes = 1024;
};

struct BvhFile {
  std::string source;            // the path, for messages
  std::vector<BvhJoint> joints;  // in file order: parents before children
  int num_channels = 0;          // values per frame row
  double frame_time_s = 0.0;     // as written
  int64_t header_frames = 0;     // what `Frames:` said
  int num_frames = 0;            // rows read (this is what is used)
  std::vector<double> values;    // num_frames x num_channels, row-major
  std::vector<std::string> warnings;

  // 1 / frame_time, snapped to the nearest integer when within 0.01% of it: files write the
  // frame time with few digits (CMU: .0083333 for 120 Hz, which is 120.0005 Hz unrounded).
  double fps() const;
  double value(int frame, int column) const {
    return values[static_cast<size_t>(frame) * num_channels + column];
  }
  // Index of the joint named `name`, or -1.
  int JointIndex(std::string_view name) const;
};

// Parses BVH text; `source` names it in messages.
BvhFile ParseBvh(std::string_view text, const std::string& source, const BvhLimits& limits = {});
// Reads and parses a file (its size checked against the limits before reading); with `sha256`,
// also the SHA-256 (hex) of the bytes read.
BvhFile ReadBvhFile(const std::string& path, const BvhLimits& limits = {},
                    std::string* sha256 = nullptr);

}  // namespace ikeer::io
