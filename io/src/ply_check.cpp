// check_ply_file: see graspmap/io/ply_check.hpp.
#include "graspmap/io/ply_check.hpp"

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace graspmap::io {
namespace {

struct PlyProperty {
  bool list = false;
  int count_bytes = 0;  // a list's length: its type's size, and whether it is signed
  bool count_signed = false;
  int value_bytes = 0;  // a scalar's size, or a list item's
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};

// The size of a PLY type in bytes, 0 for a name that is no type.
int type_bytes(const std::string& t) {
  static const struct {
    const char* name;
    int bytes;
  } kTypes[] = {{"char", 1},   {"uchar", 1},   {"int8", 1},    {"uint8", 1},   {"short", 2},  {"ushort", 2},
                {"int16", 2},  {"uint16", 2},  {"int", 4},     {"uint", 4},    {"int32", 4},  {"uint32", 4},
                {"float", 4},  {"float32", 4}, {"double", 8},  {"float64", 8}};
  for (const auto& k : kTypes)
    if (t == k.name) return k.bytes;
  return 0;
}

bool is_integer_type(const std::string& t) {
  return t != "float" && t != "float32" && t != "double" && t != "float64" && type_bytes(t) > 0;
}

bool is_signed_type(const std::string& t) { return t == "char" || t == "short" || t == "int" || t[0] == 'i'; }

// The bytes an ascii body may hold: digits, signs, points, exponents, and the
// letters of nan and inf (assimp aborted the process on other bytes).
bool ascii_number_byte(char ch) {
  return (ch >= '0' && ch <= '9') || ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '-' || ch == '+' ||
         ch == '.' || ch == 'e' || ch == 'E' || ch == 'n' || ch == 'a' || ch == 'i' || ch == 'f' || ch == 'N' ||
         ch == 'A' || ch == 'I' || ch == 'F';
}

// The reading of one file, with its one way to refuse it.
struct PlyCheck {
  std::string path, what;
  [[noreturn]] void bad_header(const std::string& why) const {
    throw std::runtime_error(what + " '" + path + "' has a malformed PLY header: " + why + "; fix or re-export the file");
  }
  [[noreturn]] void bad_body(const std::string& why) const {
    throw std::runtime_error(what + " '" + path + "': " + why + "; fix or re-export the file");
  }

  // One element instance a line, as assimp's and PCL's ascii readers read
  // them; a list's length is checked against the numbers on its line before
  // a reader allocates for it (assimp took 544444444 for one).
  void walk_ascii(std::istream& f, const std::vector<PlyElement>& elements) const {
    std::string line;
    uint64_t at = 0, line_no = 0;
    auto next_line = [&]() -> bool {
      while (std::getline(f, line)) {
        ++line_no;
        for (size_t i = 0; i < line.size(); ++i)
          if (!ascii_number_byte(line[i]))
            bad_body("its ascii PLY body holds a byte that is no number (" + std::to_string(int((unsigned char)line[i])) +
                     " at body offset " + std::to_string(at + i) + ")");
        at += line.size() + 1;
        if (line.find_first_not_of(" \t\r") != std::string::npos) return true;
      }
      return false;
    };
    for (const PlyElement& e : elements)
      for (uint64_t i = 0; i < e.count; ++i) {
        auto which = [&] {
          return "element '" + e.name + "' instance " + std::to_string(i + 1) + " of " + std::to_string(e.count);
        };
        if (!next_line()) bad_body("its ascii PLY body ends before " + which());
        auto where = [&] { return "body line " + std::to_string(line_no) + " (" + which() + ")"; };
        // The line's numbers, one at a time: [s, t) is the next one.
        const char* s = line.c_str();
        const char* t = s;
        uint64_t taken = 0;  // numbers read so far
        auto next = [&]() -> bool {
          s = t;
          while (*s == ' ' || *s == '\t' || *s == '\r') ++s;
          t = s;
          while (*t && *t != ' ' && *t != '\t' && *t != '\r') ++t;
          taken += s != t;
          return s != t;
        };
        auto number = [&] {
          if (!next()) bad_body(where() + " holds too few numbers");
          char* end = nullptr;
          std::strtod(s, &end);
          if (end != t) bad_body(where() + " holds '" + std::string(s, size_t(std::min<ptrdiff_t>(t - s, 20))) +
                                 "', which is no number");
        };
        uint64_t total = 0;  // the line's numbers, counted once a list needs them
        bool counted = false;
        for (const PlyProperty& p : e.props) {
          if (!p.list) {
            number();
            continue;
          }
          if (!next()) bad_body(where() + " holds too few numbers");
          const std::string n(s, t);
          const uint64_t limit = p.count_bytes >= 4 ? 0xffffffffull : (1ull << (8 * p.count_bytes)) - 1;
          const uint64_t len =
              n.size() > 10 || n.find_first_not_of("0123456789") != std::string::npos ? UINT64_MAX : std::stoull(n);
          if (len > limit) bad_body(where() + " gives a list the length '" + n.substr(0, 20) + "'");
          if (!counted) {  // the line's numbers, counted at its first list
            const char* keep_s = s;
            const char* keep_t = t;
            const uint64_t keep = taken;
            while (next()) {
            }
            total = taken, taken = keep, s = keep_s, t = keep_t, counted = true;
          }
          if (len > total - taken)
            bad_body(where() + " gives a list the length " + n + " but holds " + std::to_string(total - taken) +
                     " numbers after it");
          for (uint64_t q = 0; q < len; ++q) number();
        }
        if (next()) bad_body(where() + " holds more numbers than its element declares");
      }
  }

  // Every instance of a binary body, its lists' lengths read from the file.
  void walk_binary(std::istream& f, uint64_t body_bytes, bool big_endian, const std::vector<PlyElement>& elements) const {
    uint64_t left = body_bytes;
    std::vector<char> buf(1 << 16);
    size_t pos = 0, len = 0;
    auto fill = [&](size_t need) {  // at least `need` (<= 8) bytes in buf[pos, len)
      if (len - pos >= need) return true;
      std::memmove(buf.data(), buf.data() + pos, len - pos);
      len -= pos, pos = 0;
      f.read(buf.data() + len, std::streamsize(buf.size() - len));
      len += size_t(f.gcount());
      return len >= need;
    };
    auto skip = [&](uint64_t n) {
      const uint64_t in_buf = len - pos;
      if (n <= in_buf) {
        pos += size_t(n);
        return;
      }
      f.seekg(std::streamoff(n - in_buf), std::ios::cur);
      pos = len = 0;
    };
    for (const PlyElement& e : elements) {
      uint64_t fixed = 0;
      bool lists = false;
      for (const PlyProperty& p : e.props) {
        lists |= p.list;
        fixed += p.list ? 0 : uint64_t(p.value_bytes);
      }
      if (!lists) {  // every instance has one size: no need to read it
        if (e.count > 0 && fixed > left / e.count)
          bad_body("its binary PLY body ends inside element '" + e.name + "' (" + std::to_string(e.count) +
                   " instances of " + std::to_string(fixed) + " bytes)");
        left -= e.count * fixed;
        skip(e.count * fixed);
        continue;
      }
      for (uint64_t i = 0; i < e.count; ++i)
        for (const PlyProperty& p : e.props) {
          auto which = [&] {
            return "element '" + e.name + "' instance " + std::to_string(i + 1) + " of " + std::to_string(e.count);
          };
          const uint64_t head = uint64_t(p.list ? p.count_bytes : p.value_bytes);
          if (head > left || !fill(size_t(head))) bad_body("its binary PLY body ends inside " + which());
          left -= head;
          if (!p.list) {
            pos += size_t(head);
            continue;
          }
          uint64_t n = 0;
          const unsigned char* b = reinterpret_cast<const unsigned char*>(buf.data() + pos);
          for (int q = 0; q < p.count_bytes; ++q) n |= uint64_t(b[big_endian ? p.count_bytes - 1 - q : q]) << (8 * q);
          pos += size_t(head);
          if (p.count_signed && (n >> (8 * p.count_bytes - 1)) != 0)
            bad_body("its binary PLY body gives " + which() + " a negative list length");
          if (n > left / uint64_t(p.value_bytes))
            bad_body("its binary PLY body gives " + which() + " a list of " + std::to_string(n) + " items, past its end");
          left -= n * uint64_t(p.value_bytes);
          skip(n * uint64_t(p.value_bytes));
        }
    }
  }
};

}  // namespace

void check_ply_file(const std::string& path, const std::string& what) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) return;  // the caller names a missing file
  const uint64_t size = uint64_t(f.tellg());
  if (size == 0) return;  // and an empty one
  f.seekg(0);
  const PlyCheck check{path, what};
  std::string line;
  if (!std::getline(f, line) || (line != "ply" && line != "ply\r")) check.bad_header("the first line is not 'ply'");
  bool ascii = true, big_endian = false, ended = false;
  std::vector<PlyElement> elements;
  long double min_body = 0;  // bytes the declared elements need at the least
  for (int n = 1; n < 4096 && std::getline(f, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (unsigned char ch : line)
      if ((ch < 0x20 && ch != '\t') || ch >= 0x7f)
        check.bad_header("line " + std::to_string(n + 1) + " holds a control or non-ASCII byte");
    std::istringstream in(line);
    std::string word;
    in >> word;
    const std::string where = "line " + std::to_string(n + 1) + " '" + line.substr(0, 40) + "'";
    if (word == "end_header") {
      ended = true;
      break;
    }
    if (word == "comment" || word == "obj_info") continue;
    if (word == "format") {
      std::string fmt, ver;
      if (!(in >> fmt >> ver) || (fmt != "ascii" && fmt != "binary_little_endian" && fmt != "binary_big_endian"))
        check.bad_header(where);
      ascii = fmt == "ascii";
      big_endian = fmt == "binary_big_endian";
    } else if (word == "element") {
      std::string name, num, extra;
      if (!(in >> name >> num) || (in >> extra) || num.empty() || num.size() > 10 ||
          num.find_first_not_of("0123456789") != std::string::npos)
        check.bad_header(where + " (expected: element NAME COUNT)");
      // assimp asked for 32 GiB on an element named by a long run of digits
      // (found by tests/fuzz/fuzz_mesh.cpp): an element's name is a word.
      if (!std::isalpha((unsigned char)name[0]) && name[0] != '_')
        check.bad_header(where + " (an element's name starts with a letter)");
      elements.push_back({name, std::stoull(num), {}});
    } else if (word == "property") {
      if (elements.empty()) check.bad_header(where + " (a property before any element)");
      std::string type, a, b, name, extra;
      if (!(in >> type)) check.bad_header(where);
      PlyProperty p;
      if (type == "list") {
        if (!(in >> a >> b >> name) || (in >> extra) || !is_integer_type(a) || !type_bytes(b)) check.bad_header(where);
        p.list = true, p.count_bytes = type_bytes(a), p.count_signed = is_signed_type(a), p.value_bytes = type_bytes(b);
      } else {
        if (!(in >> name) || (in >> extra) || !type_bytes(type)) check.bad_header(where);
        p.value_bytes = type_bytes(type);
      }
      elements.back().props.push_back(p);
    } else {
      check.bad_header(where + " (not a PLY header keyword)");
    }
  }
  if (!ended) check.bad_header("no end_header");
  for (const PlyElement& e : elements) {
    long double per_instance = 0;  // an ascii number and its separator, a binary list's length or scalar
    for (const PlyProperty& p : e.props) per_instance += ascii ? 2 : p.list ? p.count_bytes : p.value_bytes;
    min_body += (long double)e.count * per_instance;
  }
  if (min_body > (long double)size)
    check.bad_header("its elements need at least " + std::to_string((unsigned long long)min_body) +
                     " bytes but the file has " + std::to_string(size));
  if (ascii)
    check.walk_ascii(f, elements);
  else
    check.walk_binary(f, size - uint64_t(f.tellg()), big_endian, elements);
}

}  // namespace graspmap::io
