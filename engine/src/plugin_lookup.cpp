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

}  // namespace

const LoadedPlugin& PluginRegistry::metric(const std::string& key) const {
  bool numeric = !key.empty() && std::all_of(key.begin(), key.end(), ::isdigit);
  for (const LoadedPlugin& p : plugins_) {
    const gm_metric* m = p.metric();
    if (!m) continue;
    if (key == p.name || (numeric && m->id != 0 && std::to_string(m->id) == key)) return p;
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
  if (!reader_name.empty()) {
    for (const LoadedPlugin& p : plugins_)
      if (p.reader() && reader_name == p.name) return p;
    throw std::runtime_error("unknown reader '" + reader_name + "' (see `graspmap plugins`)");
  }
  for (const LoadedPlugin& p : plugins_)
    if (p.reader() && has_prefix_of(p.reader()->prefixes, source)) return p;
  const std::string ext = lower_extension(source);
  for (const LoadedPlugin& p : plugins_)
    if (p.reader() && !ext.empty() && list_has(p.reader()->extensions, ext)) return p;
  std::string known;
  for (const LoadedPlugin& p : plugins_)
    if (const gm_reader* r = p.reader())
      known += (known.empty() ? "" : "; ") + std::string(p.name) + " (" +
               (r->extensions && *r->extensions ? r->extensions : "") +
               (r->prefixes && *r->prefixes ? std::string(" ") + r->prefixes : "") + ")";
  throw NoReaderFor(source, ext, known.empty() ? "none" : known);
}

std::vector<const LoadedPlugin*> PluginRegistry::exporters() const {
  std::vector<const LoadedPlugin*> out;
  for (const LoadedPlugin& p : plugins_) {
    const gm_exporter* x = p.exporter();
    if (!x) continue;
    bool seen = false;
    for (const LoadedPlugin* q : out) seen |= std::string(q->exporter()->format) == x->format;
    if (!seen) out.push_back(&p);
  }
  return out;
}

const LoadedPlugin& PluginRegistry::exporter(const std::string& format) const {
  for (const LoadedPlugin* p : exporters())
    if (format == p->exporter()->format) return *p;
  std::string known;
  for (const LoadedPlugin* p : exporters()) known += (known.empty() ? "" : ",") + std::string(p->exporter()->format);
  throw UnknownFormat(format, known.empty() ? "none (see `graspmap plugins`)" : known);
}

}  // namespace graspmap
