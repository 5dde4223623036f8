#include "simulate_binding.hpp"

#ifdef GRASPMAP_HAVE_MUJOCO
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <atomic>
#include <memory>

#include "engine_call.hpp"
#include "graspmap/core/cancel.hpp"
#include "graspmap/plan/simulate.hpp"
#include "graspmap/plan/trial_outputs.hpp"
#include "request_args.hpp"
#endif

namespace py = pybind11;

namespace graspmap::python {

#ifdef GRASPMAP_HAVE_MUJOCO

namespace {

struct SimulateRun {
  SimulateResult result;
  TrialsRun run;
};

py::dict trial_arrays(const SimulateResult& s) {
  const py::ssize_t t = py::ssize_t(s.trials.size()), m = py::ssize_t(s.plan.prepared->metrics.size());
  py::array_t<int32_t> voxel({t, py::ssize_t(3)});
  py::array_t<uint32_t> roll_index({t});
  py::array_t<double> pose({t, py::ssize_t(4), py::ssize_t(4)});
  py::array_t<double> scores({t, m});
  py::array_t<bool> success({t});
  py::array_t<double> held({t});
  py::list failure;
  std::fill(pose.mutable_data(), pose.mutable_data() + pose.size(), 0.0);
  for (py::ssize_t i = 0; i < t; ++i) {
    const SimulatedTrial& tr = s.trials[size_t(i)];
    voxel.mutable_at(i, 0) = tr.voxel.i, voxel.mutable_at(i, 1) = tr.voxel.j, voxel.mutable_at(i, 2) = tr.voxel.k;
    roll_index.mutable_at(i) = tr.candidate.roll;
    const Vec3* cols[4] = {&tr.frame.x, &tr.frame.y, &tr.frame.z, &tr.frame.o};
    for (int c = 0; c < 4; ++c) {
      pose.mutable_at(i, 0, c) = cols[c]->x;
      pose.mutable_at(i, 1, c) = cols[c]->y;
      pose.mutable_at(i, 2, c) = cols[c]->z;
    }
    pose.mutable_at(i, 3, 3) = 1;
    for (py::ssize_t k = 0; k < m; ++k) scores.mutable_at(i, k) = tr.scores[size_t(k)];
    success.mutable_at(i) = tr.result.success;
    held.mutable_at(i) = tr.result.held;
    const char* why = sim::failure_name(tr.result.failure);
    failure.append(*why ? py::object(py::str(why)) : py::object(py::none()));
  }
  py::list metrics;
  for (const SelectedMetric& sm : s.plan.prepared->metrics) metrics.append(sm.name);
  py::dict d;
  d["voxel"] = voxel;
  d["roll_index"] = roll_index;
  d["pose"] = pose;
  d["scores"] = scores;
  d["metrics"] = metrics;
  d["success"] = success;
  d["failure"] = failure;
  d["held"] = held;
  d["seconds"] = s.seconds;
  d["threads"] = s.threads;
  return d;
}

std::shared_ptr<SimulateRun> simulate(const py::dict& args, const std::vector<std::string>& trial_params,
                                      const std::string& candidates, uint64_t seed,
                                      const std::vector<std::string>& command) {
  PythonRequest p = python_request(args);
  auto out = std::make_shared<SimulateRun>();
  out->run.version = GRASPMAP_VERSION;
  out->run.command = command;
  out->run.top = p.request.top;
  std::atomic<bool> cancel{false};
  std::vector<std::string> files = p.files;
  if (candidates != "best" && candidates.rfind("sample:", 0) != 0) files.push_back(candidates);
  run_engine(
      [&] {
        SimulateHooks hooks;
        hooks.plan.cancel = &cancel;
        SimulateRequest q = simulate_request_of(std::move(p.request), trial_params, candidates, seed);
        out->result = run_simulate_request(std::move(q), std::move(hooks));
        throw_if_cancelled(&cancel);
      },
      cancel, files);
  return out;
}

}  // namespace

void add_simulate(py::module_& m) {
  m.attr("has_simulate") = true;
  py::class_<SimulateRun, std::shared_ptr<SimulateRun>>(m, "SimulateRun")
      .def("trial_arrays", [](const SimulateRun& s) { return trial_arrays(s.result); })
      .def("save", [](const SimulateRun& s, const std::string& folder) {
        std::vector<std::string> paths;
        std::atomic<bool> cancel{false};
        run_engine([&] { paths = write_trial_outputs(s.result, s.run, folder, &cancel); }, cancel);
        return paths;
      });
  m.def("simulate", &simulate, py::arg("args"), py::arg("trial_params"), py::arg("candidates"), py::arg("seed"),
        py::arg("command"));
}

#else

void add_simulate(py::module_& m) { m.attr("has_simulate") = false; }

#endif

}  // namespace graspmap::python
