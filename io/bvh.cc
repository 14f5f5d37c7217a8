#include "io/bvh.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "io/error.h"
#include "io/hash.h"

namespace ikeer::io {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f'; }

bool EqualsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

std::string Printable(std::string_view s, size_t max_len = 60) {
  std::string out;
  for (size_t i = 0; i < s.size() && i < max_len; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c < 0x20 || c == 0x7f) ? '?' : static_cast<char>(c);
  }
  if (s.size() > max_len) out += "...";
  return out;
}

// A double as BVH writers print them: [+-]digits[.digits][e[+-]digits], also ".5" and "5.".
bool ParseDouble(std::string_view tok, double* out) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), *out);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size();
}

// The text as lines (LF, CRLF or CR), each with its 1-based number, plus a cursor for the
// hierarchy's token reading.
class Lexer {
 public:
  Lexer(std::string_view text, const std::string& source) : source_(source) {
    if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
    size_t start = 0;
    for (size_t i = 0; i <= text.size(); ++i) {
      if (i == text.size() || text[i] == '\n' || text[i] == '\r') {
        lines_.push_back(text.substr(start, i - start));
        if (i < text.size() && text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
        start = i + 1;
      }
    }
  }

  [[noreturn]] void Fail(const std::string& problem) const {
    throw Error(source_ + ":" + std::to_string(line_number()) + ": " + problem);
  }
  int line_number() const { return static_cast<int>(std::min(line_, lines_.size())) + 1; }

  // The next whitespace-separated token, crossing lines; empty at the end of the text.
  std::string_view Next() {
    while (line_ < lines_.size()) {
      const std::string_view l = lines_[line_];
      while (pos_ < l.size() && IsSpace(l[pos_])) ++pos_;
      if (pos_ < l.size()) {
        size_t end = pos_;
        while (end < l.size() && !IsSpace(l[end])) ++end;
        const std::string_view tok = l.substr(pos_, end - pos_);
        pos_ = end;
        return tok;
      }
      ++line_;
      pos_ = 0;
    }
    return {};
  }

  // The rest of the current line, trimmed; the cursor moves to the next line.
  std::string_view RestOfLine() {
    if (line_ >= lines_.size()) return {};
    const std::string_view rest = Trim(lines_[line_].substr(std::min(pos_, lines_[line_].size())));
    ++line_;
    pos_ = 0;
    return rest;
  }

  // Lines after the cursor's (the MOTION section is read line by line).
  size_t cursor_line() const { return line_; }
  const std::vector<std::string_view>& lines() const { return lines_; }

 private:
  const std::string& source_;
  std::vector<std::string_view> lines_;
  size_t line_ = 0;
  size_t pos_ = 0;
};

bool ParseChannel(std::string_view tok, BvhChannel* c) {
  static const std::pair<const char*, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::kXposition}, {"Yposition", BvhChannel::kYposition},
      {"Zposition", BvhChannel::kZposition}, {"Xrotation", BvhChannel::kXrotation},
      {"Yrotation", BvhChannel::kYrotation}, {"Zrotation", BvhChannel::kZrotation},
  };
  for (const auto& [name, channel] : kNames) {
    if (EqualsNoCase(tok, name)) {
      *c = channel;
      return true;
    }
  }
  return false;
}

class HierarchyParser {
 public:
  HierarchyParser(Lexer& lex, const BvhLimits& limits, BvhFile* out)
      : lex_(lex), limits_(limits), out_(*out) {}

  // From after HIERARCHY up to and including the MOTION keyword.
  void Parse() {
    while (true) {
      const std::string_view tok = lex_.Next();
      if (tok.empty()) lex_.Fail("unexpected end of file: no MOTION section");
      if (EqualsNoCase(tok, "MOTION")) {
        const std::string_view rest = lex_.RestOfLine();
        if (!rest.empty()) lex_.Fail("unexpected text after MOTION: '" + Printable(rest) + "'");
        break;
      }
      if (!EqualsNoCase(tok, "ROOT")) {
        lex_.Fail("expected ROOT or MOTION, found '" + Printable(tok) + "'");
      }
      ParseTree();
    }
    if (out_.joints.empty()) lex_.Fail("the HIERARCHY has no ROOT joint");
    if (out_.num_channels == 0) lex_.Fail("the hierarchy has no channels: nothing can move");
  }

 private:
  struct Open {
    int joint;
    bool has_offset = false;
    bool has_channels = false;
  };

  // The joint's name is the rest of the line after ROOT/JOINT (it may hold spaces); a brace
  // written on that line belongs to the block.
  std::string TakeName(bool* brace_seen) {
    const int line = lex_.line_number();
    std::string_view name = lex_.RestOfLine();
    *brace_seen = false;
    if (!name.empty() && name.back() == '{') {
      *brace_seen = true;
      name = Trim(name.substr(0, name.size() - 1));
    }
    if (name.empty()) {
      throw Error(out_.source + ":" + std::to_string(line) + ": a joint without a name");
    }
    if (name.size() > limits_.max_name_bytes) {
      throw Error(out_.source + ":" + std::to_string(line) + ": joint name of " +
                  std::to_string(name.size()) + " bytes (limit " +
                  std::to_string(limits_.max_name_bytes) + ")");
    }
    return std::string(name);
  }

  void Begin(std::string name, int parent, bool end_site, bool brace_seen, int line) {
    if (static_cast<int>(out_.joints.size()) >= limits_.max_joints) {
      lex_.Fail("more than " + std::to_string(limits_.max_joints) +
                " joints (BvhLimits::max_joints): refused");
    }
    if (static_cast<int>(stack_.size()) >= limits_.max_depth) {
      lex_.Fail("joints nested deeper than " + std::to_string(limits_.max_depth) +
                " (BvhLimits::max_depth): refused");
    }
    if (end_site) {
      const int n = ++end_sites_of_[parent];
      name = out_.joints[parent].name + "_End" + (n > 1 ? std::to_string(n) : "");
    }
    const auto [it, fresh] = line_of_name_.emplace(name, line);
    if (!fresh) {
      throw Error(out_.source + ":" + std::to_string(line) + ": duplicate joint name '" +
                  Printable(name) + "' (first at line " + std::to_string(it->second) + ")");
    }
    if (!brace_seen) {
      const std::string_view tok = lex_.Next();
      if (tok != "{") lex_.Fail("expected '{' after joint '" + Printable(name) + "'");
    }
    BvhJoint j;
    j.name = std::move(name);
    j.parent = parent;
    j.end_site = end_site;
    j.line = line;
    j.first_column = out_.num_channels;
    out_.joints.push_back(std::move(j));
    stack_.push_back(Open{static_cast<int>(out_.joints.size()) - 1});
  }

  double Number(const char* what) {
    const std::string_view tok = lex_.Next();
    double v = 0;
    if (!ParseDouble(tok, &v) || !std::isfinite(v)) {
      lex_.Fail(std::string("expected a finite number for ") + what + ", found '" + Printable(tok) +
                "'");
    }
    return v;
  }

  void ParseTree() {
    {
      const int line = lex_.line_number();
      bool brace = false;
      std::string name = TakeName(&brace);
      Begin(std::move(name), -1, false, brace, line);
    }
    while (!stack_.empty()) {
      Open& open = stack_.back();
      BvhJoint& joint = out_.joints[open.joint];
      const std::string_view tok = lex_.Next();
      if (tok.empty()) {
        lex_.Fail("unexpected end of file inside joint '" + Printable(joint.name) +
                  "' (opened at line " + std::to_string(joint.line) + ")");
      } else if (EqualsNoCase(tok, "OFFSET")) {
        if (open.has_offset) lex_.Fail("a second OFFSET for joint '" + Printable(joint.name) + "'");
        open.has_offset = true;
        for (int k = 0; k < 3; ++k) joint.offset[k] = Number("OFFSET");
      } else if (EqualsNoCase(tok, "CHANNELS")) {
        ParseChannels(open, joint);
      } else if (EqualsNoCase(tok, "JOINT")) {
        if (joint.end_site) lex_.Fail("a JOINT inside an End Site");
        const int parent = open.joint;
        const int line = lex_.line_number();
        bool brace = false;
        std::string name = TakeName(&brace);
        Begin(std::move(name), parent, false, brace, line);
      } else if (EqualsNoCase(tok, "End")) {
        if (joint.end_site) lex_.Fail("an End Site inside an End Site");
        const int parent = open.joint;
        const int line = lex_.line_number();
        std::string_view rest = lex_.RestOfLine();
        bool brace = false;
        if (!rest.empty() && rest.back() == '{') {
          brace = true;
          rest = Trim(rest.substr(0, rest.size() - 1));
        }
        if (!EqualsNoCase(rest, "Site")) {
          throw Error(out_.source + ":" + std::to_string(line) +
                      ": expected 'End Site', found 'End " + Printable(rest) + "'");
        }
        Begin("", parent, true, brace, line);
      } else if (tok == "}") {
        if (!open.has_offset) lex_.Fail("joint '" + Printable(joint.name) + "' has no OFFSET");
        stack_.pop_back();
      } else {
        lex_.Fail("unexpected '" + Printable(tok) + "' in joint '" + Printable(joint.name) + "'");
      }
    }
  }

  void ParseChannels(Open& open, BvhJoint& joint) {
    if (joint.end_site) lex_.Fail("an End Site cannot have CHANNELS");
    if (open.has_channels) lex_.Fail("a second CHANNELS for joint '" + Printable(joint.name) + "'");
    open.has_channels = true;
    const std::string_view tok = lex_.Next();
    int n = -1;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), n);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size() || n < 0 || n > 6) {
      lex_.Fail("CHANNELS count must be 0 to 6, found '" + Printable(tok) + "'");
    }
    bool seen[6] = {false, false, false, false, false, false};
    for (int k = 0; k < n; ++k) {
      const std::string_view name = lex_.Next();
      BvhChannel c;
      if (!ParseChannel(name, &c)) {
        lex_.Fail("unknown channel '" + Printable(name) +
                  "' (expected Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation)");
      }
      if (seen[static_cast<int>(c)]) {
        lex_.Fail("channel '" + std::string(BvhChannelName(c)) + "' twice in joint '" +
                  Printable(joint.name) + "'");
      }
      seen[static_cast<int>(c)] = true;
      joint.channels.push_back(c);
    }
    joint.first_column = out_.num_channels;
    out_.num_channels += n;
  }

  Lexer& lex_;
  const BvhLimits& limits_;
  BvhFile& out_;
  std::vector<Open> stack_;
  std::map<std::string, int> line_of_name_;
  std::map<int, int> end_sites_of_;
};

// "Frames: 2752" / "Frame Time: .0083333": the value after the label's ':'.
std::string_view AfterLabel(std::string_view line, std::string_view label) {
  line = Trim(line);
  if (line.size() < label.size() || !EqualsNoCase(line.substr(0, label.size()), label)) return {};
  std::string_view rest = Trim(line.substr(label.size()));
  if (rest.empty() || rest.front() != ':') return {};
  return Trim(rest.substr(1));
}

void ParseMotion(const Lexer& lex, const BvhLimits& limits, BvhFile* out) {
  const std::vector<std::string_view>& lines = lex.lines();
  size_t i = lex.cursor_line();
  auto where = [&](size_t line_index) {
    return out->source + ":" + std::to_string(line_index + 1) + ": ";
  };
  auto next_nonempty = [&]() {
    while (i < lines.size() && Trim(lines[i]).empty()) ++i;
  };
  next_nonempty();
  if (i >= lines.size()) throw Error(out->source + ": missing 'Frames:' after MOTION");
  const std::string_view frames = AfterLabel(lines[i], "Frames");
  int64_t header_frames = -1;
  const auto r = std::from_chars(frames.data(), frames.data() + frames.size(), header_frames);
  if (frames.empty() || r.ec != std::errc() || r.ptr != frames.data() + frames.size() ||
      header_frames < 0) {
    throw Error(where(i) + "expected 'Frames: <count>', found '" + Printable(Trim(lines[i])) + "'");
  }
  out->header_frames = header_frames;
  ++i;
  next_nonempty();
  if (i >= lines.size()) throw Error(out->source + ": missing 'Frame Time:' after 'Frames:'");
  const std::string_view ft = AfterLabel(lines[i], "Frame Time");
  if (!ParseDouble(ft, &out->frame_time_s) || !std::isfinite(out->frame_time_s) ||
      !(out->frame_time_s > 0) || out->frame_time_s > 3600) {
    throw Error(where(i) + "expected 'Frame Time: <seconds>' with a positive time, found '" +
                Printable(Trim(lines[i])) + "'");
  }
  ++i;

  const size_t C = static_cast<size_t>(out->num_channels);
  // Sized from what the text can hold (each value takes at least two characters), never from
  // the header alone.
  size_t remaining_chars = 0;
  for (size_t k = i; k < lines.size(); ++k) remaining_chars += lines[k].size() + 1;
  const uint64_t possible_rows = remaining_chars / (2 * C) + 1;
  out->values.reserve(
      static_cast<size_t>(std::min<uint64_t>(static_cast<uint64_t>(header_frames), possible_rows)) *
      C);
  int64_t rows = 0;
  for (; i < lines.size(); ++i) {
    std::string_view l = lines[i];
    size_t pos = 0;
    size_t count = 0;
    bool any = false;
    while (true) {
      while (pos < l.size() && IsSpace(l[pos])) ++pos;
      if (pos >= l.size()) break;
      size_t end = pos;
      while (end < l.size() && !IsSpace(l[end])) ++end;
      const std::string_view tok = l.substr(pos, end - pos);
      double v = 0;
      if (!ParseDouble(tok, &v) || !std::isfinite(v)) {
        throw Error(where(i) + "frame " + std::to_string(rows) + ": value " +
                    std::to_string(count + 1) + " is '" + Printable(tok) +
                    "', not a finite number");
      }
      if (count < C) out->values.push_back(v);
      ++count;
      any = true;
      pos = end;
    }
    if (!any) continue;
    if (count != C) {
      throw Error(where(i) + "frame " + std::to_string(rows) + " has " + std::to_string(count) +
                  " values, the hierarchy has " + std::to_string(C) + " channels");
    }
    if (++rows > limits.max_frames) {
      throw Error(where(i) + "more than " + std::to_string(limits.max_frames) +
                  " frames (BvhLimits::max_frames): refused");
    }
  }
  out->num_frames = static_cast<int>(rows);
  if (rows != header_frames) {
    out->warnings.push_back(out->source + ": 'Frames: " + std::to_string(header_frames) +
                            "' but the file has " + std::to_string(rows) +
                            " frame rows; using the rows");
  }
}

}  // namespace

std::string_view BvhChannelName(BvhChannel c) {
  static constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition",
                                                "Xrotation", "Yrotation", "Zrotation"};
  return kNames[static_cast<int>(c)];
}

double BvhFile::fps() const {
  const double f = 1.0 / frame_time_s;
  const double r = std::round(f);
  return r >= 1 && std::abs(f - r) <= 1e-4 * r ? r : f;
}

int BvhFile::JointIndex(std::string_view name) const {
  for (size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].name == name) return static_cast<int>(j);
  }
  return -1;
}

BvhFile ParseBvh(std::string_view text, const std::string& source, const BvhLimits& limits) {
  if (static_cast<int64_t>(text.size()) > limits.max_file_bytes) {
    throw Error(source + ": " + std::to_string(text.size()) + " bytes, more than the limit of " +
                std::to_string(limits.max_file_bytes));
  }
  BvhFile out;
  out.source = source;
  Lexer lex(text, source);
  const std::string_view first = lex.Next();
  if (!EqualsNoCase(first, "HIERARCHY")) {
    lex.Fail(first.empty()
                 ? "empty file: not a BVH"
                 : "not a BVH file: expected HIERARCHY, found '" + Printable(first) + "'");
  }
  HierarchyParser(lex, limits, &out).Parse();
  ParseMotion(lex, limits, &out);
  return out;
}

BvhFile ReadBvhFile(const std::string& path, const BvhLimits& limits, std::string* sha256) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw Error(path + ": not a regular file");
  if (st.st_size > limits.max_file_bytes) {
    throw Error(path + ": " + std::to_string(st.st_size) + " bytes, more than the limit of " +
                std::to_string(limits.max_file_bytes) + " (BvhLimits::max_file_bytes)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open: " + std::strerror(errno));
  std::string text(static_cast<size_t>(st.st_size), '\0');
  in.read(text.data(), st.st_size);
  if (in.gcount() != st.st_size) throw Error(path + ": read error");
  if (sha256 != nullptr) *sha256 = Sha256Hex(text);
  return ParseBvh(text, path, limits);
}

}  // namespace ikeer::io
