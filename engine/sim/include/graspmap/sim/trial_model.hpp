// A compiled trial scene and the per-thread copies the trials run on.
// MuJoCo's types stay in the sources: one mjModel is compiled per target,
// and every thread owns a copy of it (a trial writes its crop into the
// model's target geoms) and one mjData.
#pragma once

#include <string>

struct mjModel_;
struct mjData_;

namespace graspmap::sim {

class TrialModel {
 public:
  // Compiles MJCF text through MuJoCo's virtual file system; throws
  // std::runtime_error (one line) with MuJoCo's message when it fails.
  explicit TrialModel(const std::string& xml);
  ~TrialModel();
  TrialModel(const TrialModel&) = delete;
  TrialModel& operator=(const TrialModel&) = delete;

  const mjModel_* model() const { return model_; }

 private:
  mjModel_* model_ = nullptr;
};

class TrialWorkspace {
 public:
  explicit TrialWorkspace(const TrialModel& compiled);
  ~TrialWorkspace();
  TrialWorkspace(const TrialWorkspace&) = delete;
  TrialWorkspace& operator=(const TrialWorkspace&) = delete;

  mjModel_* model() { return model_; }
  mjData_* data() { return data_; }

 private:
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
};

}  // namespace graspmap::sim
