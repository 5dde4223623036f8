#include <memory>

#include "graspmap/core/cancel.hpp"
#include "graspmap/io/atomic_file.hpp"
#include "graspmap/plan/exporters.hpp"
#include "graspmap/plan/trial_outputs.hpp"

namespace graspmap {

std::vector<std::string> write_trial_outputs(const SimulateResult& s, const TrialsRun& run, const std::string& folder,
                                             const std::atomic<bool>* cancel) {
  make_output_dirs(folder);
  std::vector<std::unique_ptr<io::AtomicFile>> files;
  auto add = [&](const std::string& name, const std::string& bytes) {
    files.push_back(std::make_unique<io::AtomicFile>(folder + "/" + name));
    files.back()->write(bytes.data(), bytes.size());
  };
  add("trials.json", encode_trials_json(s, run));
  add("trials.csv", encode_trials_csv(s));
  add("summary.json", encode_summary_json(s, run));
  add("calibration.png", encode_calibration_png(s));
  throw_if_cancelled(cancel);
  std::vector<std::string> paths;
  for (auto& f : files) {
    f->commit();
    paths.push_back(f->destination());
  }
  return paths;
}

}  // namespace graspmap
