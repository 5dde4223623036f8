// A plugin library's manifest (GM_PLUGIN_MANIFEST, graspmap/abi/plugin.h),
// read from the ELF file's section headers without loading the library.
#include "plugin_manifest.hpp"

#include <elf.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <tuple>

#include "graspmap/core/text.hpp"

namespace graspmap::plugin_detail {

namespace {

// `count` records of T at `offset` of the file, or none when the file is shorter.
template <class T>
std::vector<T> read_records(std::ifstream& f, uint64_t offset, uint64_t count) {
  std::vector<T> out;
  if (count == 0 || count > (1u << 16)) return out;
  out.resize(count);
  f.seekg(std::streamoff(offset));
  if (!f.read(reinterpret_cast<char*>(out.data()), std::streamsize(count * sizeof(T)))) out.clear();
  return out;
}

std::string read_bytes(std::ifstream& f, uint64_t offset, uint64_t size) {
  std::string out;
  if (size > (1u << 20)) return out;
  out.resize(size);
  f.seekg(std::streamoff(offset));
  if (!f.read(out.data(), std::streamsize(size))) out.clear();
  return out;
}

std::optional<std::string> manifest_section(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  Elf64_Ehdr eh{};
  if (!f.read(reinterpret_cast<char*>(&eh), sizeof eh)) return std::nullopt;
  if (std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0 || eh.e_ident[EI_CLASS] != ELFCLASS64 ||
      eh.e_shentsize != sizeof(Elf64_Shdr))
    return std::nullopt;
  const std::vector<Elf64_Shdr> sections = read_records<Elf64_Shdr>(f, eh.e_shoff, eh.e_shnum);
  if (eh.e_shstrndx >= sections.size()) return std::nullopt;
  const Elf64_Shdr& names = sections[eh.e_shstrndx];
  const std::string name_bytes = read_bytes(f, names.sh_offset, names.sh_size);
  const std::string wanted = GM_PLUGIN_MANIFEST_SECTION;
  for (const Elf64_Shdr& s : sections) {
    if (s.sh_name >= name_bytes.size() || s.sh_type == SHT_NOBITS) continue;
    if (name_bytes.compare(s.sh_name, wanted.size() + 1, wanted.c_str(), wanted.size() + 1) != 0) continue;
    std::string text = read_bytes(f, s.sh_offset, s.sh_size);
    if (text.size() != s.sh_size) return std::nullopt;
    return text;
  }
  return std::nullopt;
}

auto key(const ManifestEntry& e) { return std::tie(e.kind, e.name, e.first, e.second); }

}  // namespace

std::optional<std::vector<ManifestEntry>> parse_manifest(const std::string& text) {
  std::vector<ManifestEntry> out;
  std::string lines = text;
  std::replace(lines.begin(), lines.end(), '\0', '\n');  // several objects' manifests, back to back
  for (const std::string& line : split_nonempty(lines, '\n')) {
    std::vector<std::string> f;
    size_t start = 0;
    for (size_t tab; (tab = line.find('\t', start)) != std::string::npos; start = tab + 1)
      f.push_back(line.substr(start, tab - start));
    f.push_back(line.substr(start));
    ManifestEntry e;
    if (f[0] == "metric" && f.size() == 3) e.kind = PluginKind::metric;
    else if (f[0] == "reader" && f.size() == 4) e.kind = PluginKind::reader;
    else if (f[0] == "exporter" && f.size() == 3) e.kind = PluginKind::exporter;
    else return std::nullopt;
    e.name = f[1];
    e.first = f[2];
    if (f.size() == 4) e.second = f[3];
    if (e.name.empty()) return std::nullopt;
    out.push_back(std::move(e));
  }
  if (out.empty()) return std::nullopt;
  std::sort(out.begin(), out.end(), [](const ManifestEntry& a, const ManifestEntry& b) { return key(a) < key(b); });
  return out;
}

std::optional<std::vector<ManifestEntry>> read_manifest(const std::string& path) {
  const std::optional<std::string> text = manifest_section(path);
  if (!text) return std::nullopt;
  return parse_manifest(*text);
}

ManifestEntry manifest_entry(const LoadedPlugin& p) {
  ManifestEntry e;
  e.kind = p.kind;
  e.name = p.name;
  auto text = [](const char* s) { return std::string(s ? s : ""); };
  if (const gm_metric* m = p.metric()) e.first = std::to_string(m->id);
  if (const gm_reader* r = p.reader()) e.first = text(r->extensions), e.second = text(r->prefixes);
  if (const gm_exporter* x = p.exporter()) e.first = text(x->format);
  return e;
}

bool same_manifest(std::vector<ManifestEntry> registered, const std::vector<ManifestEntry>& listed) {
  std::sort(registered.begin(), registered.end(),
            [](const ManifestEntry& a, const ManifestEntry& b) { return key(a) < key(b); });
  return std::equal(registered.begin(), registered.end(), listed.begin(), listed.end(),
                    [](const ManifestEntry& a, const ManifestEntry& b) { return key(a) == key(b); });
}

bool manifests_overlap(const std::vector<const ManifestEntry*>& entries) {
  std::vector<std::string> keys, prefixes;
  for (const ManifestEntry* e : entries) {
    keys.push_back("name " + e->name);
    if (e->kind == PluginKind::metric && e->first != "0") keys.push_back("metric " + e->first);
    if (e->kind == PluginKind::exporter) keys.push_back("format " + e->first);
    if (e->kind != PluginKind::reader) continue;
    for (const std::string& x : split_nonempty(e->first, ',')) keys.push_back("extension " + x);
    for (const std::string& x : split_nonempty(e->second, ',')) prefixes.push_back(x);
  }
  std::sort(keys.begin(), keys.end());
  if (std::adjacent_find(keys.begin(), keys.end()) != keys.end()) return true;
  // Sorted, a prefix that begins another comes right before one that it begins.
  std::sort(prefixes.begin(), prefixes.end());
  for (size_t i = 1; i < prefixes.size(); ++i)
    if (prefixes[i].compare(0, prefixes[i - 1].size(), prefixes[i - 1]) == 0) return true;
  return false;
}

}  // namespace graspmap::plugin_detail
