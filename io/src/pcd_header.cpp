// check_pcd_header: see graspmap/io/pcd_header.hpp.
#include "graspmap/io/pcd_header.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace graspmap::io {

namespace {

bool plain_count(const std::string& s, uint64_t& v) {
  if (s.empty() || s.size() > 10 || s.find_first_not_of("0123456789") != std::string::npos) return false;
  v = std::stoull(s);
  return true;
}

}  // namespace

void check_pcd_header(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) return;  // the caller names a missing file
  const uint64_t size = uint64_t(f.tellg());
  if (size == 0) return;  // and an empty one
  f.seekg(0);
  auto bad = [&](const std::string& why) {
    throw std::runtime_error("cloud '" + path + "' has a malformed PCD header: " + why + "; fix or re-export the file");
  };
  std::map<std::string, std::vector<std::string>> keys;
  std::string line, data;
  for (int n = 1; n <= 64 && data.empty(); ++n) {
    if (!std::getline(f, line)) bad("no DATA line");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (unsigned char ch : line)
      if ((ch < 0x20 && ch != '\t') || ch >= 0x7f)
        bad("line " + std::to_string(n) + " holds a control or non-ASCII byte (" + std::to_string(int(ch)) + ")");
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string key, w;
    in >> key;
    std::vector<std::string> values;
    while (in >> w) values.push_back(w);
    static const char* kKeys[] = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT",
                                  "POINTS", "DATA"};
    bool known = false;
    for (const char* k : kKeys) known |= key == k;
    if (!known) bad("line " + std::to_string(n) + " '" + line.substr(0, 40) + "' (not a PCD header keyword)");
    if (keys.count(key)) bad(key + " given twice");
    keys[key] = values;
    if (key == "DATA") {
      if (values.size() != 1) bad("DATA needs one of ascii, binary, binary_compressed");
      data = values[0];
    }
  }
  if (data.empty()) bad("no DATA line within the first 64 lines");
  if (data != "ascii" && data != "binary" && data != "binary_compressed")
    bad("DATA '" + data + "' is none of ascii, binary, binary_compressed");
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT"})
    if (!keys.count(k)) bad(std::string("no ") + k + " line");
  const auto& fields = keys["FIELDS"];
  const size_t nf = fields.size();
  if (nf == 0 || nf > 256) bad("FIELDS must name 1 to 256 fields");
  std::vector<std::string> counts = keys.count("COUNT") ? keys["COUNT"] : std::vector<std::string>(nf, "1");
  if (keys["SIZE"].size() != nf || keys["TYPE"].size() != nf || counts.size() != nf)
    bad("FIELDS, SIZE, TYPE and COUNT must list the same number of entries");
  uint64_t point_bytes = 0, values_per_point = 0;
  for (size_t i = 0; i < nf; ++i) {
    uint64_t sz = 0, c = 0;
    const std::string& t = keys["TYPE"][i];
    if (!plain_count(keys["SIZE"][i], sz) || (sz != 1 && sz != 2 && sz != 4 && sz != 8))
      bad("SIZE of field " + fields[i] + " must be 1, 2, 4 or 8");
    if (t != "I" && t != "U" && t != "F") bad("TYPE of field " + fields[i] + " must be I, U or F");
    if (t == "F" && sz != 4 && sz != 8) bad("a TYPE F field (" + fields[i] + ") must have SIZE 4 or 8");
    if (!plain_count(counts[i], c) || c == 0 || c > 1000000) bad("COUNT of field " + fields[i] + " must be 1 to 10^6");
    point_bytes += sz * c;
    values_per_point += c;
  }
  uint64_t w = 0, h = 0, points = 0;
  if (keys["WIDTH"].size() != 1 || !plain_count(keys["WIDTH"][0], w)) bad("WIDTH must be a count");
  if (keys["HEIGHT"].size() != 1 || !plain_count(keys["HEIGHT"][0], h)) bad("HEIGHT must be a count");
  points = w * h;
  if (keys.count("POINTS")) {
    uint64_t p = 0;
    if (keys["POINTS"].size() != 1 || !plain_count(keys["POINTS"][0], p)) bad("POINTS must be a count");
    if (p != points) bad("POINTS " + std::to_string(p) + " is not WIDTH x HEIGHT = " + std::to_string(points));
  }
  if (keys.count("VIEWPOINT") && keys["VIEWPOINT"].size() != 7) bad("VIEWPOINT needs 7 numbers");
  const uint64_t body = size - uint64_t(f.tellg());
  if (data == "binary" && body < points * point_bytes)
    bad(std::to_string(points) + " points of " + std::to_string(point_bytes) + " bytes need " +
        std::to_string(points * point_bytes) + " bytes but the body has " + std::to_string(body));
  if (data == "ascii" && body < points * values_per_point)
    bad(std::to_string(points) + " points need at least " + std::to_string(points * values_per_point) +
        " bytes of text but the body has " + std::to_string(body));
  if (data == "binary_compressed") {
    uint32_t sizes[2] = {0, 0};
    if (body < 8 || !f.read(reinterpret_cast<char*>(sizes), 8)) bad("binary_compressed data without its sizes");
    if (uint64_t(sizes[0]) > body - 8) bad("the compressed size exceeds the file");
    if (uint64_t(sizes[1]) != points * point_bytes)
      bad("the uncompressed size " + std::to_string(sizes[1]) + " is not POINTS x point size = " +
          std::to_string(points * point_bytes));
  }
}

}  // namespace graspmap::io
