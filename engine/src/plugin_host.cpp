#include "graspmap/plugin_host.hpp"

#include <dirent.h>
#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "graspmap/core/text.hpp"
#include "plugin_manifest.hpp"
#include "plugin_table.hpp"

namespace graspmap {

namespace {

// What a library's registration callback reaches through gm_registrar.host.
struct Registration {
  PluginRegistry* registry;
  const std::string* path;
  const gm_plugin_library_info* info;
  size_t added = 0;
  std::vector<ManifestEntry> offered;  // every table it offered, refused or shadowed too
};

template <class Table>
int register_table(void* host, const Table* table, PluginKind kind, Table LoadedPlugin::*slot,
                   bool (*copy)(const Table*, Table*), const char* what) {
  auto* r = static_cast<Registration*>(host);
  LoadedPlugin p;
  p.path = *r->path;
  p.abi_version = GM_ABI_VERSION;
  p.kind = kind;
  p.version = r->info->version;
  std::string why;
  if (!table) why = std::string(what) + " table is NULL";
  else if (!copy(table, &(p.*slot))) why = std::string(what) + " table is smaller than this ABI's";
  else why = plugin_detail::check_name((p.*slot).name, std::string(what) + " table");
  if (why.empty()) {
    p.name = (p.*slot).name;
    r->offered.push_back(plugin_detail::manifest_entry(p));
    why = plugin_detail::check_table(p);
    if (!why.empty()) why = std::string(what) + " '" + p.name + "': " + why;
  }
  if (!why.empty()) return r->registry->refuse(*r->path, why), GM_ERROR;
  if (!r->registry->add(std::move(p))) return GM_ERROR;
  ++r->added;
  return GM_OK;
}

int add_metric(void* host, const gm_metric* m) {
  return register_table(host, m, PluginKind::metric, &LoadedPlugin::metric_table, plugin_detail::copy_metric,
                        "metric");
}
int add_reader(void* host, const gm_reader* r) {
  return register_table(host, r, PluginKind::reader, &LoadedPlugin::reader_table, plugin_detail::copy_reader,
                        "reader");
}
int add_exporter(void* host, const gm_exporter* x) {
  return register_table(host, x, PluginKind::exporter, &LoadedPlugin::exporter_table,
                        plugin_detail::copy_exporter, "exporter");
}

}  // namespace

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
  files_.push_back({path, std::nullopt, false});
  return load_file(files_.size() - 1);
}

// Const, as the lookups that open libraries are: everything loading changes
// is mutable.
bool PluginRegistry::load_file(size_t file) const {
  PluginRegistry& self = const_cast<PluginRegistry&>(*this);
  PluginFile& f = files_[file];
  f.open = true;
  loading_file_ = file;
  const size_t before = plugins_.size();
  offered_.clear();
  if (!self.open_library(f.path)) return false;
  if (f.manifest) {
    if (!plugin_detail::same_manifest(offered_, *f.manifest)) {
      plugins_.resize(before);
      self.refuse(f.path, "its tables differ from its manifest (GM_PLUGIN_MANIFEST); rebuild it with a manifest "
                          "that lists what it registers");
      return false;
    }
  }
  return true;
}

bool PluginRegistry::open_library(const std::string& path) {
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
  // Every ABI's entry point has this name and returns a descriptor whose
  // first field is its abi_version.
  auto fn = reinterpret_cast<const void* (*)()>(dlsym(h, GM_PLUGIN_ENTRY));
  if (!fn) {
    notes_.push_back({path, "refused: no " GM_PLUGIN_ENTRY "() entry point; is it a graspmap plugin?"});
    dlclose(h);
    return false;
  }
  if (!adopt(path, fn())) {
    dlclose(h);
    return false;
  }
  // Handles stay open for the life of the process: tables point into them.
  return true;
}

void PluginRegistry::refuse(const std::string& path, const std::string& why) {
  notes_.push_back({path, "refused: " + why});
}

bool PluginRegistry::adopt(const std::string& path, const void* descriptor) {
  if (!descriptor) return refuse(path, GM_PLUGIN_ENTRY "() returned NULL"), false;
  const uint32_t abi = *static_cast<const uint32_t*>(descriptor);
  if (abi == GM_ABI_VERSION) return adopt_library(path, static_cast<const gm_plugin_library_info*>(descriptor));
  if (abi != 1u)
    return refuse(path, "plugin ABI version " + std::to_string(abi) + ", but this graspmap speaks " +
                            std::to_string(GM_ABI_VERSION) + "; rebuild the plugin against this graspmap's plugin_abi.h"),
           false;
  LoadedPlugin p;
  p.path = path;
  const std::string why = plugin_detail::adopt_abi1(descriptor, &p);
  if (!why.empty()) return refuse(path, why), false;
  offered_ = {plugin_detail::manifest_entry(p)};
  return add(std::move(p));
}

bool PluginRegistry::adopt_library(const std::string& path, const gm_plugin_library_info* info) {
  std::string why = plugin_detail::check_name(info->name, "descriptor");
  if (why.empty() && !info->version) why = "descriptor has no version string";
  if (why.empty() && !info->register_plugin) why = "descriptor has no registration callback";
  if (!why.empty()) return refuse(path, why), false;
  const size_t before = plugins_.size(), notes_before = notes_.size();
  Registration r{this, &path, info, 0, {}};
  const gm_registrar registrar{sizeof(gm_registrar), &r, add_metric, add_reader, add_exporter};
  const int registered = info->register_plugin(&registrar);
  offered_ = std::move(r.offered);
  if (registered != GM_OK) {
    plugins_.resize(before);  // none of a failed library's tables stays
    return refuse(path, "its registration callback failed (" + std::string(info->name) + ")"), false;
  }
  if (r.added == 0 && notes_.size() == notes_before) refuse(path, "it registers no metric, reader or exporter");
  return r.added > 0;
}

bool PluginRegistry::add(LoadedPlugin p) {
  p.file_order = loading_file_;
  for (const LoadedPlugin& q : plugins_) {
    const bool same_id = p.metric() && q.metric() && p.metric()->id != 0 && p.metric()->id == q.metric()->id;
    if (std::string(q.name) == p.name || same_id) {
      notes_.push_back({p.path, std::string("ignored: plugin '") + p.name + "' is already provided by " + q.path +
                                    " (first found wins)"});
      return false;
    }
  }
  plugins_.push_back(std::move(p));
  return true;
}

void PluginRegistry::discover(const std::vector<std::string>& plugin_dirs) {
  std::vector<std::string> dirs = plugin_dirs;
  // An empty entry would mean the current directory: never implicit.
  if (const char* env = std::getenv("GRASPMAP_PLUGIN_PATH"))
    for (const std::string& d : split_nonempty(env, ':')) dirs.push_back(d);
  dirs.push_back(default_plugin_dir());
  const size_t first = files_.size();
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
    for (const std::string& f : files) {
      // An unsafe file is refused when opened; its manifest is not read.
      const bool safe = writable_by_others(f, false).empty();
      files_.push_back({f, safe ? plugin_detail::read_manifest(f) : std::nullopt, false});
    }
  }
  bool every_one_now = false;
  std::vector<const ManifestEntry*> listed;
  for (size_t i = first; i < files_.size(); ++i) {
    if (!files_[i].manifest) every_one_now = true;
    else
      for (const ManifestEntry& e : *files_[i].manifest) listed.push_back(&e);
  }
  if (every_one_now || plugin_detail::manifests_overlap(listed))
    for (size_t i = first; i < files_.size(); ++i) load_file(i);
}

bool PluginRegistry::open_listed(const std::function<bool(const ManifestEntry&)>& listed) const {
  bool any = false;
  for (size_t i = 0; i < files_.size(); ++i) {
    if (!files_[i].manifest) continue;
    const bool lists = std::any_of(files_[i].manifest->begin(), files_[i].manifest->end(), listed);
    any |= lists;
    if (lists && !files_[i].open) load_file(i);
  }
  return any;
}

void PluginRegistry::open_all() const {
  for (size_t i = 0; i < files_.size(); ++i)
    if (!files_[i].open) load_file(i);
}

std::vector<std::reference_wrapper<const LoadedPlugin>> PluginRegistry::plugins() const {
  open_all();
  std::vector<std::reference_wrapper<const LoadedPlugin>> out(plugins_.begin(), plugins_.end());
  std::stable_sort(out.begin(), out.end(),
                   [](const LoadedPlugin& a, const LoadedPlugin& b) { return a.file_order < b.file_order; });
  return out;
}

std::vector<std::pair<std::string, bool>> PluginRegistry::files() const {
  std::vector<std::pair<std::string, bool>> out;
  for (const PluginFile& f : files_) out.emplace_back(f.path, f.open);
  return out;
}

}  // namespace graspmap
