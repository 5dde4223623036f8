// Finding a loaded metric, reader or exporter by what the user names.
#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "graspmap/core/text.hpp"
#include "graspmap/plugin_errors.hpp"
#include "graspmap/plugin_host.hpp"

namespace graspmap {

namespace {

bool list_has(const char* list, const std::string& item) {
  if (!list) return false;
  const std::vector<std::string> items = split_nonempty(list, ',');
  return std::find(items.begin(), items.end(), item) != items.end();
}

bool has_prefix_of(const char* prefixes, const std::string& source) {
  if (!prefixes) return false;
  for (const std::string& pre : split_nonempty(prefixes, ','))
    if (source.compare(0, pre.size(), pre) == 0) return true;
  return false;
}

std::string lower_extension(const std::string& source) {
  std::string ext;
  size_t dot = source.rfind('.'), slash = source.rfind('/');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) ext = source.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext;
}

// By --reader name when given, else the first reader of a matching prefix,
// else of the extension; nullptr when no open library has one.
const LoadedPlugin* open_reader_for(const std::deque<LoadedPlugin>& plugins, const std::string& source,
                                    const std::string& ext, const std::string& reader_name) {
  if (!reader_name.empty()) {
    for (const LoadedPlugin& p : plugins)
      if (p.reader() && reader_name == p.name) return &p;
    return nullptr;
  }
  for (const LoadedPlugin& p : plugins)
    if (p.reader() && has_prefix_of(p.reader()->prefixes, source)) return &p;
  for (const LoadedPlugin& p : plugins)
    if (p.reader() && !ext.empty() && list_has(p.reader()->extensions, ext)) return &p;
  return nullptr;
}

}  // namespace

const LoadedPlugin& PluginRegistry::metric(const std::string& key) const {
  bool numeric = !key.empty() && std::all_of(key.begin(), key.end(), ::isdigit);
  open_listed([&](const ManifestEntry& e) {
    return e.kind == PluginKind::metric && (e.name == key || (numeric && e.first != "0" && e.first == key));
  });
  for (bool every_library_open = false;; every_library_open = true) {
    for (const LoadedPlugin& p : plugins_) {
      const gm_metric* m = p.metric();
      if (!m) continue;
      if (key == p.name || (numeric && m->id != 0 && std::to_string(m->id) == key)) return p;
    }
    if (every_library_open) break;
    open_all();
  }
  std::string known;
  for (const LoadedPlugin& p : plugins_)
    if (p.metric())
      known += (known.empty() ? "" : ", ") + std::string(p.name) +
               (p.metric()->id ? " (" + std::to_string(p.metric()->id) + ")" : "");
  throw std::runtime_error("unknown metric '" + key + "'; known metrics: " +
                           (known.empty() ? "none found (see `graspmap plugins`)" : known));
}

const LoadedPlugin& PluginRegistry::reader_for(const std::string& source,
                                               const std::string& reader_name) const {
  const std::string ext = lower_extension(source);
  open_listed([&](const ManifestEntry& e) {
    if (e.kind != PluginKind::reader) return false;
    if (!reader_name.empty()) return e.name == reader_name;
    return has_prefix_of(e.second.c_str(), source) || (!ext.empty() && list_has(e.first.c_str(), ext));
  });
  for (bool every_library_open = false;; every_library_open = true) {
    if (const LoadedPlugin* p = open_reader_for(plugins_, source, ext, reader_name)) return *p;
    if (every_library_open) break;
    open_all();
  }
  if (!reader_name.empty())
    throw std::runtime_error("unknown reader '" + reader_name + "' (see `graspmap plugins`)");
  std::string known;
  for (const LoadedPlugin& p : plugins_)
    if (const gm_reader* r = p.reader())
      known += (known.empty() ? "" : "; ") + std::string(p.name) + " (" +
               (r->extensions && *r->extensions ? r->extensions : "") +
               (r->prefixes && *r->prefixes ? std::string(" ") + r->prefixes : "") + ")";
  throw NoReaderFor(source, ext, known.empty() ? "none" : known);
}

std::vector<const LoadedPlugin*> PluginRegistry::exporters() const {
  open_listed([](const ManifestEntry& e) { return e.kind == PluginKind::exporter; });
  std::vector<const LoadedPlugin*> out;
  for (const LoadedPlugin& p : plugins_) {
    const gm_exporter* x = p.exporter();
    if (!x) continue;
    bool seen = false;
    for (const LoadedPlugin* q : out) seen |= std::string(q->exporter()->format) == x->format;
    if (!seen) out.push_back(&p);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const LoadedPlugin* a, const LoadedPlugin* b) { return a->file_order < b->file_order; });
  return out;
}

const LoadedPlugin& PluginRegistry::exporter(const std::string& format) const {
  open_listed([&](const ManifestEntry& e) { return e.kind == PluginKind::exporter && e.first == format; });
  // Libraries open in search order, or lazily where no two could answer one
  // lookup: the first of a format here is the first found.
  for (const LoadedPlugin& p : plugins_)
    if (p.exporter() && format == p.exporter()->format) return p;
  for (const LoadedPlugin* p : exporters())
    if (format == p->exporter()->format) return *p;
  std::string known;
  for (const LoadedPlugin* p : exporters()) known += (known.empty() ? "" : ",") + std::string(p->exporter()->format);
  throw UnknownFormat(format, known.empty() ? "none (see `graspmap plugins`)" : known);
}

}  // namespace graspmap
