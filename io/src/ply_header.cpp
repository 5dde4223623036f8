// check_ply_header: see graspmap/io/ply_header.hpp.
#include "graspmap/io/ply_header.hpp"

#include <cctype>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace graspmap::io {

void check_ply_header(const std::string& path, const std::string& what) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) return;  // the caller names a missing file
  const uint64_t size = uint64_t(f.tellg());
  if (size == 0) return;  // and an empty one
  f.seekg(0);
  std::string line;
  auto bad = [&](const std::string& why) {
    throw std::runtime_error(what + " '" + path + "' has a malformed PLY header: " + why + "; fix or re-export the file");
  };
  if (!std::getline(f, line) || (line != "ply" && line != "ply\r")) bad("the first line is not 'ply'");
  static const char* kTypes[] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double",
                                 "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  auto known = [](const std::string& t) {
    for (const char* k : kTypes)
      if (t == k) return true;
    return false;
  };
  bool ascii = true, ended = false;
  long double min_body = 0, per_element = 0;  // bytes the declared elements need at the least
  long double count = 0;
  for (int n = 1; n < 4096 && std::getline(f, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (unsigned char ch : line)
      if ((ch < 0x20 && ch != '\t') || ch >= 0x7f) bad("line " + std::to_string(n + 1) + " holds a control or non-ASCII byte");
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
        bad(where);
      ascii = fmt == "ascii";
    } else if (word == "element") {
      std::string name, num, extra;
      if (!(in >> name >> num) || (in >> extra) || num.empty() || num.size() > 10 ||
          num.find_first_not_of("0123456789") != std::string::npos)
        bad(where + " (expected: element NAME COUNT)");
      // assimp asked for 32 GiB on an element named by a long run of digits
      // (found by tests/fuzz/fuzz_mesh.cpp): an element's name is a word.
      if (!std::isalpha((unsigned char)name[0]) && name[0] != '_')
        bad(where + " (an element's name starts with a letter)");
      min_body += count * per_element;
      count = std::stold(num), per_element = 0;
    } else if (word == "property") {
      std::string type, a, b, name, extra;
      if (!(in >> type)) bad(where);
      if (type == "list") {
        if (!(in >> a >> b >> name) || (in >> extra) || !known(a) || !known(b)) bad(where);
        per_element += ascii ? 2 : 1;  // at least the list's length
      } else {
        if (!(in >> name) || (in >> extra) || !known(type)) bad(where);
        per_element += ascii ? 2 : 1;
      }
    } else {
      bad(where + " (not a PLY header keyword)");
    }
  }
  if (!ended) bad("no end_header");
  if (ascii) {
    // assimp aborts the process on some malformed ascii bodies (found by
    // tests/fuzz/fuzz_mesh.cpp): an ascii body holds numbers and white space only.
    char buf[65536];
    uint64_t at = 0;
    while (f.read(buf, sizeof buf) || f.gcount() > 0) {
      const std::streamsize got = f.gcount();
      for (std::streamsize i = 0; i < got; ++i) {
        const char ch = buf[i];
        const bool ok = (ch >= '0' && ch <= '9') || ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '-' ||
                        ch == '+' || ch == '.' || ch == 'e' || ch == 'E' || ch == 'n' || ch == 'a' || ch == 'i' ||
                        ch == 'f' || ch == 'N' || ch == 'A' || ch == 'I' || ch == 'F';
        if (!ok)
          throw std::runtime_error(what + " '" + path + "': its ascii PLY body holds a byte that is no number (" +
                                   std::to_string(int((unsigned char)ch)) + " at body offset " +
                                   std::to_string(at + uint64_t(i)) + "); fix or re-export the file");
      }
      at += uint64_t(got);
      if (!f) break;
    }
  }
  min_body += count * per_element;
  if (min_body > (long double)size)
    bad("its elements need at least " + std::to_string((unsigned long long)min_body) + " bytes but the file has " +
        std::to_string(size));
}

}  // namespace graspmap::io
