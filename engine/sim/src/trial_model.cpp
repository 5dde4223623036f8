#include "graspmap/sim/trial_model.hpp"

#include <mujoco/mujoco.h>

#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace graspmap::sim {

namespace trial_model_internal {

// MuJoCo's default warning handler appends to MUJOCO_LOG.TXT in the current
// folder; a trial reads the warning counters of its mjData instead.
void ignore_warning(const char*) {}

void silence_warnings() {
  static std::once_flag once;
  std::call_once(once, [] { mju_user_warning = ignore_warning; });
}

struct VfsDeleter {
  void operator()(mjVFS* v) const {
    mj_deleteVFS(v);
    delete v;
  }
};

mjModel* compile(const std::string& xml) {
  const char* name = "trial.xml";
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), name, int(xml.size())) != 0)
    throw std::runtime_error("MuJoCo: the trial scene does not fit its virtual file system");
  std::memcpy(vfs->filedata[vfs->nfile - 1], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), error, sizeof(error));
  if (!m) throw std::runtime_error(std::string("MuJoCo could not compile the trial scene: ") + error);
  return m;
}

}  // namespace trial_model_internal

TrialModel::TrialModel(const std::string& xml) {
  trial_model_internal::silence_warnings();
  model_ = trial_model_internal::compile(xml);
}

TrialModel::~TrialModel() { mj_deleteModel(model_); }

TrialWorkspace::TrialWorkspace(const TrialModel& compiled) {
  model_ = mj_copyModel(nullptr, compiled.model());
  if (!model_) throw std::runtime_error("MuJoCo could not copy the trial model (out of memory)");
  data_ = mj_makeData(model_);
  if (!data_) {
    mj_deleteModel(model_);
    throw std::runtime_error("MuJoCo could not allocate the trial data (out of memory)");
  }
}

TrialWorkspace::~TrialWorkspace() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

}  // namespace graspmap::sim
