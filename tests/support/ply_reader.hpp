// A minimal binary little-endian PLY reader for the tests: the vertex
// element's scalar properties as doubles, and the header's comments. Written
// from the PLY format description, independent of the exporter's code.
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace graspmap::test {

struct Ply {
  std::vector<std::string> comments;
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> columns;
  size_t count = 0;
};

inline Ply read_ply(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + path);
  std::string line;
  std::getline(f, line);
  if (line != "ply") throw std::runtime_error("not a PLY file");
  Ply p;
  std::vector<std::pair<std::string, std::string>> props;  // type, name
  while (std::getline(f, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt != "binary_little_endian") throw std::runtime_error("not binary little-endian");
    } else if (w == "comment") {
      p.comments.push_back(line.substr(8));
    } else if (w == "element") {
      std::string name;
      ls >> name >> p.count;
    } else if (w == "property") {
      std::string type, name;
      ls >> type >> name;
      props.push_back({type, name});
      p.names.push_back(name);
    }
  }
  for (size_t v = 0; v < p.count; ++v)
    for (const auto& [type, name] : props) {
      double d = 0;
      if (type == "float") {
        float x;
        f.read(reinterpret_cast<char*>(&x), 4);
        d = x;
      } else if (type == "double") {
        f.read(reinterpret_cast<char*>(&d), 8);
      } else if (type == "uchar") {
        unsigned char x;
        f.read(reinterpret_cast<char*>(&x), 1);
        d = x;
      } else if (type == "ushort") {
        uint16_t x;
        f.read(reinterpret_cast<char*>(&x), 2);
        d = x;
      } else {
        throw std::runtime_error("unexpected property type " + type);
      }
      if (!f) throw std::runtime_error("truncated PLY body");
      p.columns[name].push_back(d);
    }
  if (f.peek() != EOF) throw std::runtime_error("bytes after the PLY body");
  return p;
}

}  // namespace graspmap::test
