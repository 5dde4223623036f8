#include "graspmap/io/octree_stream.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace graspmap::io {
namespace {

const char kBinaryHeader[] = "# Octomap OcTree binary file";  // AbstractOccupancyOcTree::binaryFileHeader
const char kFullHeader[] = "# Octomap OcTree file";           // AbstractOcTree::fileHeader
constexpr int kMaxDepth = 16;                                 // liboctomap's tree_depth

[[noreturn]] void fail(const std::string& name, const std::string& what, const std::string& todo) {
  throw std::runtime_error("cannot read octree '" + name + "': " + what + "; " + todo);
}

const char kCorrupt[] = "the file is corrupt or truncated: re-export it from OctoMap";

// The whitespace set of operator>> in the classic locale.
bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// A header token quoted in a message: short, printable, one line.
std::string quoted(const std::string& t) {
  std::string out;
  for (char c : t.substr(0, 40)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return "'" + out + (t.size() > 40 ? "...'" : "'");
}

// A plain decimal number, the only form std::istream >> double and
// strtod agree on (no hex, inf or nan).
bool is_decimal(const std::string& t) {
  std::size_t i = 0, n = t.size(), digits = 0;
  if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
  while (i < n && is_digit(t[i])) ++i, ++digits;
  if (i < n && t[i] == '.') {
    ++i;
    while (i < n && is_digit(t[i])) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
    std::size_t e = i;
    while (i < n && is_digit(t[i])) ++i;
    if (i == e) return false;
  }
  return i == n;
}

struct Cursor {
  const std::string& b;
  std::size_t pos;
  bool next_token(std::string& out) {
    while (pos < b.size() && is_space(b[pos])) ++pos;
    std::size_t start = pos;
    while (pos < b.size() && !is_space(b[pos])) ++pos;
    out.assign(b, start, pos - start);
    return pos > start;
  }
  // Past the next '\n'; false when there is none.
  bool skip_line() {
    std::size_t nl = b.find('\n', pos);
    if (nl == std::string::npos) return false;
    pos = nl + 1;
    return true;
  }
};

bool known_id(OctreeFormat f, const std::string& id) {
  // A .bt holds occupancy bits only, whatever tree wrote it; an .ot holds
  // each node's data, and only these two layouts are read here.
  if (f == OctreeFormat::Binary) return id == "OcTree" || id == "ColorOcTree" || id == "OcTreeStamped";
  return id == "OcTree" || id == "ColorOcTree";
}

// Walks the .bt bitstream as OccupancyOcTreeBase::readBinaryNode reads it:
// a node's two bytes give its 8 children 2 bits each (bit 2i, 2i+1 of byte
// i/4: 10 free leaf, 01 occupied leaf, 11 inner, 00 absent), then the inner
// children follow depth first in child order.
struct BinaryWalk {
  const std::string& b;
  const std::string& name;
  uint64_t limit;  // the header's node count
  std::size_t pos;
  OctreeStreamStats st;

  void node(int depth) {
    if (b.size() - pos < 2)
      fail(name, "the node stream ends at byte " + std::to_string(b.size()) + " after " +
                     std::to_string(st.nodes) + " of " + std::to_string(limit) + " nodes",
           kCorrupt);
    const unsigned char bytes[2] = {(unsigned char)b[pos], (unsigned char)b[pos + 1]};
    const std::size_t at = pos;
    pos += 2;
    bool inner[8];
    for (int i = 0; i < 8; ++i) {
      unsigned code = (bytes[i / 4] >> (2 * (i % 4))) & 3u;
      inner[i] = code == 3u;
      if (code != 0) ++st.nodes;
      if (inner[i]) {
        ++st.inner_nodes;
        if (depth + 1 >= kMaxDepth)
          fail(name, "the tree is deeper than " + std::to_string(kMaxDepth) +
                         " levels (an inner node at depth " + std::to_string(depth + 1) +
                         ", byte " + std::to_string(at) + ")", kCorrupt);
      }
    }
    if (st.nodes > limit)
      fail(name, "the node stream holds more nodes than the header's size " + std::to_string(limit) +
                     " (at byte " + std::to_string(at) + ")", kCorrupt);
    for (int i = 0; i < 8; ++i)
      if (inner[i]) node(depth + 1);
  }
};

// Walks the .ot stream as OcTreeBaseImpl::readNodesRecurs reads it: per
// node its data (float log-odds, then r g b for ColorOcTree), one byte whose
// bit i says child i follows, then the children depth first.
struct FullWalk {
  const std::string& b;
  const std::string& name;
  uint64_t limit;
  std::size_t data_bytes;  // 4, or 7 with colour
  std::size_t pos;
  OctreeStreamStats st;

  void node(int depth) {
    if (b.size() - pos < data_bytes + 1)
      fail(name, "the node stream ends at byte " + std::to_string(b.size()) + " after " +
                     std::to_string(st.nodes) + " of " + std::to_string(limit) + " nodes",
           kCorrupt);
    if (++st.nodes > limit)
      fail(name, "the node stream holds more nodes than the header's size " + std::to_string(limit) +
                     " (at byte " + std::to_string(pos) + ")", kCorrupt);
    float log_odds;
    std::memcpy(&log_odds, b.data() + pos, sizeof log_odds);  // native order, as liboctomap writes
    if (!std::isfinite(log_odds))
      fail(name, "a node's occupancy is not a finite number (byte " + std::to_string(pos) + ")",
           kCorrupt);
    const unsigned children = (unsigned char)b[pos + data_bytes];
    const std::size_t at = pos + data_bytes;
    pos += data_bytes + 1;
    if (children == 0) return;
    ++st.inner_nodes;
    if (depth >= kMaxDepth)
      fail(name, "the tree is deeper than " + std::to_string(kMaxDepth) +
                     " levels (a node at depth " + std::to_string(depth) + " has children, byte " +
                     std::to_string(at) + ")", kCorrupt);
    for (int i = 0; i < 8; ++i)
      if (children & (1u << i)) node(depth + 1);
  }
};

}  // namespace

OctreeHeader parse_octree_header(const std::string& bytes, const std::string& name) {
  OctreeHeader h;
  const std::string todo = "give an OctoMap .bt or .ot file as written by OctoMap";
  if (bytes.empty()) fail(name, "the file is empty", todo);
  std::size_t nl = bytes.find('\n');
  std::string first = bytes.substr(0, nl == std::string::npos ? std::min<std::size_t>(bytes.size(), 64) : nl);
  // Prefix comparisons, as liboctomap makes them.
  if (first.compare(0, sizeof kBinaryHeader - 1, kBinaryHeader) == 0)
    h.format = OctreeFormat::Binary;
  else if (first.compare(0, sizeof kFullHeader - 1, kFullHeader) == 0)
    h.format = OctreeFormat::Full;
  else
    fail(name, "not an OctoMap file (the first line must start with \"" + std::string(kBinaryHeader) +
                   "\" or \"" + kFullHeader + "\"; files of the pre-1.0 binary format are not read)",
         todo + ", or convert an old file with OctoMap's convert_octree");
  if (nl == std::string::npos) fail(name, "the header ends before its 'data' line", kCorrupt);

  Cursor c{bytes, nl + 1};
  bool have_id = false, have_size = false, have_res = false;
  std::string tok, val;
  for (;;) {
    if (!c.next_token(tok)) fail(name, "the header ends before its 'data' line", kCorrupt);
    if (tok == "data") {
      // readHeader skips the rest of this line; only blanks may be there.
      std::size_t end = bytes.find('\n', c.pos);
      if (end == std::string::npos) fail(name, "no line break after 'data'", kCorrupt);
      for (std::size_t i = c.pos; i < end; ++i)
        if (bytes[i] != ' ' && bytes[i] != '\t' && bytes[i] != '\r')
          fail(name, "unexpected text after 'data' in the header", kCorrupt);
      h.data_offset = end + 1;
      break;
    }
    if (tok[0] == '#') {
      if (!c.skip_line()) fail(name, "the header ends before its 'data' line", kCorrupt);
      continue;
    }
    bool* seen = tok == "id" ? &have_id : tok == "size" ? &have_size : tok == "res" ? &have_res : nullptr;
    if (!seen)
      fail(name, "unknown header keyword " + quoted(tok),
           "the header may hold only comments and the id, size, res and data lines");
    if (*seen) fail(name, "the header has two " + quoted(tok) + " lines", kCorrupt);
    *seen = true;
    if (!c.next_token(val)) fail(name, "the header's " + quoted(tok) + " has no value", kCorrupt);
    if (tok == "id") {
      h.id = val;
    } else if (tok == "size") {
      bool digits = val.size() <= 10;
      for (char ch : val) digits = digits && is_digit(ch);
      uint64_t v = digits ? std::strtoull(val.c_str(), nullptr, 10) : 0;
      if (!digits || v > std::numeric_limits<uint32_t>::max())
        fail(name, "the header's size " + quoted(val) +
                       " is not a node count (a whole number below 2^32)", kCorrupt);
      h.size = v;
    } else {
      errno = 0;
      double r = is_decimal(val) ? std::strtod(val.c_str(), nullptr) : std::nan("");
      if (!std::isfinite(r) || !(r > 0) || !std::isnormal(r) || errno == ERANGE)
        fail(name, "the resolution " + quoted(val) + " is not a finite number > 0",
             "fix the header's res line or re-export the file");
      h.resolution = r;
    }
  }
  if (!have_id || !have_size || !have_res)
    fail(name, std::string("the header has no '") + (!have_id ? "id" : !have_size ? "size" : "res") +
                   "' line", kCorrupt);
  if (!known_id(h.format, h.id))
    fail(name, "unsupported tree type " + quoted(h.id) + " in a " +
                   (h.format == OctreeFormat::Binary ? ".bt" : ".ot") + " file",
         h.format == OctreeFormat::Binary
             ? std::string("give an OcTree, ColorOcTree or OcTreeStamped .bt file")
             : std::string("give an OcTree or ColorOcTree .ot, or convert it to .bt with OctoMap's convert_octree"));
  // Plausibility of the node count before anything walks or allocates: a
  // .bt node takes at least 2 bits, an .ot node its data plus one byte.
  const uint64_t avail = bytes.size() - h.data_offset;
  const uint64_t node_bytes = h.id == "ColorOcTree" ? 8 : 5;
  const uint64_t most = h.format == OctreeFormat::Binary ? (avail >= 2 ? 1 + 4 * avail : 0)
                                                         : avail / node_bytes;
  if (h.size > most)
    fail(name, "the header claims " + std::to_string(h.size) + " nodes but its " +
                   std::to_string(avail) + " data bytes can hold at most " + std::to_string(most),
         kCorrupt);
  return h;
}

OctreeStreamStats validate_octree_bytes(const std::string& bytes, const std::string& name,
                                        OctreeHeader* header_out) {
  OctreeHeader h = parse_octree_header(bytes, name);
  OctreeStreamStats st;
  st.data_end = h.data_offset;
  if (h.size > 0) {
    if (h.format == OctreeFormat::Binary) {
      BinaryWalk w{bytes, name, h.size, h.data_offset, {}};
      w.st.nodes = 1;  // the root, always created by readBinaryData
      w.node(0);
      st = w.st;
      st.data_end = w.pos;
      // The format stores children's states, never the root's: a childless
      // root reads back as one occupied cube of 2^16 voxels per side.
      if (st.nodes == 1)
        fail(name, "the tree is a bare root whose occupancy a .bt file does not record",
             "re-export it as an .ot file, which stores every node's occupancy");
    } else {
      FullWalk w{bytes, name, h.size, std::size_t(h.id == "ColorOcTree" ? 7 : 4), h.data_offset, {}};
      w.node(0);
      st = w.st;
      st.data_end = w.pos;
    }
  }
  if (st.nodes != h.size)
    fail(name, "the header's size says " + std::to_string(h.size) + " nodes but the stream holds " +
                   std::to_string(st.nodes), kCorrupt);
  if (st.data_end != bytes.size())
    fail(name, std::to_string(bytes.size() - st.data_end) + " unexpected bytes after the tree's end at byte " +
                   std::to_string(st.data_end), kCorrupt);
  if (header_out) *header_out = h;
  return st;
}

uint64_t octree_memory_estimate(uint64_t nodes, uint64_t inner) {
  // A node is 16 bytes, its child array 8 pointers; malloc adds about 16 each.
  return nodes * 32u + inner * 80u;
}

}  // namespace graspmap::io
