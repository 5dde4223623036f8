#include "graspmap/plugin_host.hpp"

#include "graspmap/scoring.h"

#include <dirent.h>
#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace graspmap {

std::string executable_dir() {
  char buf[4096];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  std::string p(buf);
  size_t slash = p.rfind('/');
  return slash == std::string::npos ? "." : p.substr(0, slash);
}

std::string default_plugin_dir() { return executable_dir() + "/../" GRASPMAP_PLUGIN_SUBDIR; }

std::string check_descriptor(const gm_plugin_info* info) {
  if (!info) return "graspmap_plugin_info() returned NULL";
  if (info->abi_version != GM_ABI_VERSION)
    return "plugin ABI version " + std::to_string(info->abi_version) + ", but this graspmap speaks " +
           std::to_string(GM_ABI_VERSION) + "; rebuild the plugin against this graspmap's plugin_abi.h";
  if (!info->name || !*info->name) return "descriptor has no name";
  for (const char* c = info->name; *c; ++c)
    if (!(std::isalnum((unsigned char)*c) || *c == '-' || *c == '+' || *c == '_' || *c == '.'))
      return "plugin name '" + std::string(info->name) + "' has characters other than letters, digits, - + _ .";
  if (!info->version) return "descriptor has no version string";
  if (!info->api) return "descriptor has no API table";
  if (info->kind == GM_KIND_METRIC) {
    auto m = static_cast<const gm_metric_api*>(info->api);
    if (m->struct_size < GM_METRIC_API_MIN_SIZE) return "metric API table is smaller than this ABI's";
    if (!m->score) return "metric has no score callback";
    if (m->param_count && !m->params) return "metric declares parameters but no table";
    for (uint32_t i = 0; i < m->param_count; ++i)
      if (!m->params[i].name || !*m->params[i].name) return "metric parameter without a name";
    if (m->id < 0) return "metric id must be >= 0";
    if (const uint32_t f = metric_gpu_formula(m)) {
      if (f > GM_GPU_THESIS_M7)
        return "metric declares GPU formula " + std::to_string(f) + "; known are 1..7 (GM_GPU_THESIS_M1..M7) or 0";
      if (m->param_count != gm_thesis_param_count(f))
        return "metric declares GPU formula M" + std::to_string(f) + ", which reads " +
               std::to_string(gm_thesis_param_count(f)) + " parameters, but has " + std::to_string(m->param_count);
    }
  } else if (info->kind == GM_KIND_READER) {
    auto r = static_cast<const gm_reader_api*>(info->api);
    if (r->struct_size < sizeof(gm_reader_api)) return "reader API table is smaller than this ABI's";
    if (!r->read) return "reader has no read callback";
  } else if (info->kind == GM_KIND_EXPORTER) {
    auto x = static_cast<const gm_exporter_api*>(info->api);
    if (x->struct_size < sizeof(gm_exporter_api)) return "exporter API table is smaller than this ABI's";
    if (!x->export_run) return "exporter has no export_run callback";
    if (!x->format || !*x->format) return "exporter has no format name";
    for (const char* c = x->format; *c; ++c)
      if (!(std::isalnum((unsigned char)*c) || *c == '-' || *c == '_'))
        return "exporter format '" + std::string(x->format) + "' has characters other than letters, digits, - _";
  } else {
    return "unknown plugin kind " + std::to_string(info->kind);
  }
  return "";
}

// Group- or world-writable plugin files and folders are refused: anyone
// else who may write there could make this process run their code.
std::string writable_by_others(const std::string& path, bool folder) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return "";  // opendir()/dlopen() report what is wrong
  if (folder ? !S_ISDIR(st.st_mode) : !S_ISREG(st.st_mode))
    return folder ? "not a folder" : "not a regular file";
  if (st.st_mode & (S_IWGRP | S_IWOTH)) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", unsigned(st.st_mode & 07777));
    return std::string(folder ? "the folder" : "the file") + " is " +
           ((st.st_mode & S_IWOTH) ? "world" : "group") + "-writable (mode " + mode +
           "); make it writable by its owner only (chmod go-w)";
  }
  return "";
}

bool PluginRegistry::load(const std::string& path) {
  const std::string unsafe = writable_by_others(path, false);
  if (!unsafe.empty()) {
    notes_.push_back({path, "refused: " + unsafe});
    return false;
  }
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = dlerror();
    notes_.push_back({path, std::string("refused: cannot be loaded: ") + (e ? e : "?")});
    return false;
  }
  auto fn = reinterpret_cast<gm_plugin_info_fn>(dlsym(h, GM_PLUGIN_ENTRY));
  if (!fn) {
    notes_.push_back({path, "refused: no " GM_PLUGIN_ENTRY "() entry point; is it a graspmap plugin?"});
    dlclose(h);
    return false;
  }
  if (!adopt(path, fn())) {
    dlclose(h);
    return false;
  }
  // Handles stay open for the life of the process: descriptors point into them.
  return true;
}

bool PluginRegistry::adopt(const std::string& path, const gm_plugin_info* info) {
  std::string why = check_descriptor(info);
  if (!why.empty()) {
    notes_.push_back({path, "refused: " + why});
    return false;
  }
  for (const LoadedPlugin& p : plugins_) {
    bool same_id = false;
    if (info->kind == GM_KIND_METRIC && p.info->kind == GM_KIND_METRIC) {
      int32_t a = static_cast<const gm_metric_api*>(info->api)->id, b = p.metric()->id;
      same_id = a != 0 && a == b;
    }
    if (std::string(p.info->name) == info->name || same_id) {
      notes_.push_back({path, std::string("ignored: plugin '") + info->name +
                                  "' is already provided by " + p.path + " (first found wins)"});
      return false;
    }
  }
  plugins_.push_back({path, info});
  return true;
}

void PluginRegistry::discover(const std::vector<std::string>& plugin_dirs) {
  std::vector<std::string> dirs = plugin_dirs;
  if (const char* env = std::getenv("GRASPMAP_PLUGIN_PATH")) {
    std::string s(env);
    size_t start = 0;
    while (start <= s.size()) {
      size_t end = s.find(':', start);
      if (end == std::string::npos) end = s.size();
      // An empty entry would mean the current directory: never implicit.
      if (end > start) dirs.push_back(s.substr(start, end - start));
      start = end + 1;
    }
  }
  dirs.push_back(default_plugin_dir());
  for (const std::string& d : dirs) {
    searched_.push_back(d);
    const std::string unsafe = writable_by_others(d, true);
    if (!unsafe.empty()) {
      notes_.push_back({d, "refused plugin folder: " + unsafe});
      continue;
    }
    DIR* dp = opendir(d.c_str());
    if (!dp) continue;
    std::vector<std::string> files;
    while (dirent* e = readdir(dp)) {
      std::string n = e->d_name;
      if (n.size() > 3 && n.compare(n.size() - 3, 3, ".so") == 0) files.push_back(d + "/" + n);
    }
    closedir(dp);
    std::sort(files.begin(), files.end());  // a fixed order within one folder
    for (const std::string& f : files) load(f);
  }
}

const LoadedPlugin& PluginRegistry::metric(const std::string& key) const {
  bool numeric = !key.empty() && std::all_of(key.begin(), key.end(), ::isdigit);
  for (const LoadedPlugin& p : plugins_) {
    const gm_metric_api* m = p.metric();
    if (!m) continue;
    if (key == p.info->name || (numeric && m->id != 0 && std::to_string(m->id) == key)) return p;
  }
  std::string known;
  for (const LoadedPlugin& p : plugins_)
    if (p.metric())
      known += (known.empty() ? "" : ", ") + std::string(p.info->name) +
               (p.metric()->id ? " (" + std::to_string(p.metric()->id) + ")" : "");
  throw std::runtime_error("unknown metric '" + key + "'; known metrics: " +
                           (known.empty() ? "none found (see `graspmap plugins`)" : known));
}

static bool list_has(const char* list, const std::string& item) {
  if (!list) return false;
  std::string s(list);
  size_t start = 0;
  while (start <= s.size()) {
    size_t end = s.find(',', start);
    if (end == std::string::npos) end = s.size();
    if (s.substr(start, end - start) == item) return true;
    start = end + 1;
  }
  return false;
}

const LoadedPlugin& PluginRegistry::reader_for(const std::string& source,
                                               const std::string& reader_name) const {
  if (!reader_name.empty()) {
    for (const LoadedPlugin& p : plugins_)
      if (p.reader() && reader_name == p.info->name) return p;
    throw std::runtime_error("unknown reader '" + reader_name + "' (see `graspmap plugins`)");
  }
  for (const LoadedPlugin& p : plugins_) {
    const gm_reader_api* r = p.reader();
    if (!r || !r->prefixes) continue;
    std::string s(r->prefixes);
    size_t start = 0;
    while (start < s.size()) {
      size_t end = s.find(',', start);
      if (end == std::string::npos) end = s.size();
      std::string pre = s.substr(start, end - start);
      if (!pre.empty() && source.compare(0, pre.size(), pre) == 0) return p;
      start = end + 1;
    }
  }
  std::string ext;
  size_t dot = source.rfind('.'), slash = source.rfind('/');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) ext = source.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  for (const LoadedPlugin& p : plugins_)
    if (p.reader() && !ext.empty() && list_has(p.reader()->extensions, ext)) return p;
  std::string known;
  for (const LoadedPlugin& p : plugins_)
    if (p.reader())
      known += (known.empty() ? "" : "; ") + std::string(p.info->name) + " (" +
               (p.reader()->extensions && *p.reader()->extensions ? p.reader()->extensions : "") +
               (p.reader()->prefixes && *p.reader()->prefixes ? std::string(" ") + p.reader()->prefixes : "") + ")";
  throw std::runtime_error("no reader for '" + source + "'" + (ext.empty() ? "" : " (extension ." + ext + ")") +
                           "; readers found: " + (known.empty() ? "none" : known) +
                           "; convert the file or name a reader with --reader");
}

std::vector<const LoadedPlugin*> PluginRegistry::exporters() const {
  std::vector<const LoadedPlugin*> out;
  for (const LoadedPlugin& p : plugins_) {
    const gm_exporter_api* x = p.exporter();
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
  throw std::runtime_error("unknown output format '" + format + "' in --formats; formats found: " +
                           (known.empty() ? "none (see `graspmap plugins`)" : known));
}

}  // namespace graspmap
