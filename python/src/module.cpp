// The `graspmap._graspmap` extension: the plan facade for Python
// (docs/python.md). The package's __init__.py wraps these in the public API.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <memory>
#include <optional>

#include "engine_call.hpp"
#include "graspmap/core/cancel.hpp"
#include "graspmap/core/gripper.hpp"
#include "graspmap/metric_set.hpp"
#include "graspmap/plan/calibration.hpp"
#include "graspmap/plan/error_text.hpp"
#include "graspmap/plan/gripper_choice.hpp"
#include "graspmap/plan/plan.hpp"
#include "graspmap/plan/plan_outputs.hpp"
#include "graspmap/plan/request_checks.hpp"
#include "request_args.hpp"
#include "result_arrays.hpp"
#include "simulate_binding.hpp"
#include "targets.hpp"

namespace py = pybind11;

namespace graspmap::python {

namespace {

// A finished plan or one-voxel analysis, with what its files need.
struct PlanRun {
  PlanRequest request;
  std::shared_ptr<const PlanResult> result;
  PlanOutputContext context;
  std::optional<Calibration> calibration;  // owns the curves of `context`
};

// The plugins of a request, its metric list and parameters checked against
// them first: a metric or parameter that is not there is the request's
// error (ValueError), not the engine's.
std::shared_ptr<const PluginRegistry> plugins_with_metrics(const PlanRequest& q) {
  auto reg = std::make_shared<PluginRegistry>();
  reg->discover(q.plugin_dirs);
  try {
    select_metrics(*reg, q.metrics, q.params);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    throw InvalidRequest(error_line(e));
  }
  return reg;
}

std::shared_ptr<PlanRun> run_request(PythonRequest c, const std::vector<std::string>& command,
                                     const std::string& calibration, const py::object& progress) {
  // The sweep's progress, from its reporting thread to the Python callback.
  std::atomic<uint64_t> done{0}, total{0};
  uint64_t shown = 0;
  auto tick = [&] {
    const uint64_t d = done.load();
    if (d != shown) progress(d, total.load());
    shown = d;
  };
  auto run = std::make_shared<PlanRun>();
  run->context.command = command;
  if (!calibration.empty()) c.files.push_back(calibration);
  std::atomic<bool> cancel{false};
  const bool at_point = c.request.at.has_value();
  run_engine(
      [&] {
        if (!calibration.empty()) run->calibration = read_calibration(calibration);
        PlanHooks hooks;
        hooks.cancel = &cancel;
        hooks.plugins = plugins_with_metrics(c.request);
        hooks.progress = [&](uint64_t d, uint64_t t) {
          total.store(t);
          done.store(d);
        };
        Planner planner(c.request, std::move(hooks));
        try {
          planner.prepare();
        } catch (const PointOutsideGrid& e) {
          if (!at_point) throw;
          throw InvalidRequest(point_line(e, *c.request.at));
        } catch (const PointNotOnSurface& e) {
          if (!at_point) throw;
          throw InvalidRequest(point_line(e, *c.request.at));
        }
        if (run->calibration)
          for (const SelectedMetric& m : planner.prepared().metrics)
            run->context.curves.push_back(&require_curve(*run->calibration, calibration, m.name, planner.prepared().gripper.name));
        SweepResult r = planner.sweep(planner.prepared().candidates);
        if (r.cancelled || cancel.load()) throw Interrupted();
        run->request = planner.request();
        run->result = std::make_shared<PlanResult>(std::move(planner).finish(std::move(r)));
      },
      cancel, c.files, progress.is_none() ? std::function<void()>() : std::function<void()>(tick));
  return run;
}

py::list save_run(const PlanRun& run, const std::string& folder, const std::string& formats) {
  std::vector<ExportedFile> written;
  std::atomic<bool> cancel{false};
  run_engine(
      [&] {
        if (run.request.at) {
          write_local_outputs(*run.result, run.request, run.context, folder);
          for (size_t m = 0; m < run.result->prepared->metrics.size(); ++m)
            written.push_back({"json", metric_folder(*run.result, folder, m) + "/grasps.json"});
          return;
        }
        const std::vector<const LoadedPlugin*> exporters = select_exporters(*run.result->prepared->plugins, formats);
        PendingOutputs pending;
        export_plan(*run.result, run.request, run.context, exporters, folder, pending);
        if (cancel.load()) throw Interrupted();  // the pending files are removed, the old ones stay
        pending.commit_all();
        written = pending.files();
      },
      cancel);
  py::list out;
  for (const ExportedFile& f : written) out.append(py::make_tuple(f.format, f.path));
  return out;
}

py::dict run_info(const PlanRun& run) {
  const PreparedPlan& job = *run.result->prepared;
  py::dict d;
  d["source"] = job.target.source;
  d["reader"] = job.target.reader;
  d["leaf"] = job.target.leaf;
  d["occupied"] = job.target.occupied;
  d["surface"] = job.target.surface.voxels.size();
  d["gripper"] = job.gripper.name;
  d["rolls"] = run.result->sweep.rolls;
  d["threads"] = run.result->sweep.threads;
  d["layout"] = layout_name(job.target.grid.layout());
  d["backend"] = plan_backend_name(run.request.backend);
  d["seconds"] = py::make_tuple(job.target.seconds_load, job.target.seconds_prepare, run.result->sweep.seconds);
  d["nms_radius"] = job.nms_radius;
  return d;
}

py::array_t<double> boxes_array(const std::vector<Box>& boxes) {
  py::array_t<double> a({py::ssize_t(boxes.size()), py::ssize_t(2), py::ssize_t(3)});
  for (size_t b = 0; b < boxes.size(); ++b) {
    const Vec3* corners[2] = {&boxes[b].lo, &boxes[b].hi};
    for (int c = 0; c < 2; ++c) {
      a.mutable_at(b, c, 0) = corners[c]->x;
      a.mutable_at(b, c, 1) = corners[c]->y;
      a.mutable_at(b, c, 2) = corners[c]->z;
    }
  }
  return a;
}

// A gripper at leaf `leaf`, as the plan would use it.
py::dict gripper_at(const py::object& g, double leaf) {
  const GripperSpec s = gripper_spec(g);
  Gripper at;
  try {
    GripperChoice choice = s.given ? GripperChoice(*s.given) : GripperChoice(s.preset_or_file);
    at = std::move(choice).at_leaf(leaf);
  } catch (...) {
    translate_engine_error({s.preset_or_file});
  }
  py::dict d;
  d["name"] = at.name;
  d["source"] = at.source;
  d["width"] = at.width;
  d["depth"] = at.depth;
  d["thickness"] = at.thickness;
  d["body"] = boxes_array(at.body);
  return d;
}

py::list preset_list() {
  py::list out;
  for (const std::string& n : gripper_preset_names()) {
    const Gripper g = gripper_preset_region(n);
    py::dict d;
    d["name"] = n;
    d["width"] = g.width;
    d["depth"] = g.depth;
    d["thickness"] = g.thickness;
    d["summary"] = gripper_preset_summary(n);
    out.append(d);
  }
  return out;
}

py::list needs_list(uint32_t n) {
  py::list l;
  const std::pair<uint32_t, const char*> names[] = {
      {GM_NEEDS_REGION, "region"}, {GM_NEEDS_BODY, "body"}, {GM_NEEDS_RAYS, "rays"}, {GM_NEEDS_NORMALS, "normals"}};
  for (const auto& [bit, name] : names)
    if (n & bit) l.append(name);
  return l;
}

py::list metric_list(const std::vector<std::string>& plugin_dirs) {
  PluginRegistry reg;
  reg.discover(plugin_dirs);
  py::list out;
  for (const LoadedPlugin& p : reg.plugins())
    if (const gm_metric* m = p.metric()) {
      py::list params;
      for (uint32_t i = 0; i < m->param_count; ++i) {
        const gm_param_info& pi = m->params[i];
        py::dict d;
        d["name"] = pi.name;
        d["default"] = pi.default_value;
        d["min"] = pi.flags & GM_PARAM_HAS_MIN ? py::cast(pi.min_value) : py::none();
        d["max"] = pi.flags & GM_PARAM_HAS_MAX ? py::cast(pi.max_value) : py::none();
        d["min_exclusive"] = bool(pi.flags & GM_PARAM_MIN_EXCLUSIVE);
        d["max_exclusive"] = bool(pi.flags & GM_PARAM_MAX_EXCLUSIVE);
        d["integer"] = bool(pi.flags & GM_PARAM_INTEGER);
        d["help"] = pi.help ? pi.help : "";
        params.append(d);
      }
      py::dict d;
      d["name"] = p.name;
      d["id"] = m->id;
      d["version"] = p.version;
      d["needs"] = needs_list(m->needs);
      d["gpu"] = p.gpu_formula() != 0;
      d["path"] = p.path;
      d["params"] = params;
      out.append(d);
    }
  return out;
}

py::tuple read_occupancy(const py::object& target, double leaf, const std::vector<std::string>& reader_options,
                         const py::object& gripper, const std::vector<std::string>& plugin_dirs) {
  PythonTarget t = python_target(target, leaf, py::none(), reader_options);
  const GripperSpec g = gripper_spec(gripper);
  std::vector<std::string> files = t.files;
  VoxelSet set;
  std::atomic<bool> cancel{false};
  run_engine(
      [&] {
        PluginRegistry reg;
        reg.discover(plugin_dirs);
        GripperChoice choice = g.given ? GripperChoice(*g.given) : GripperChoice(g.preset_or_file);
        set = load_targets(reg, t.sources, &choice.region()).set;
      },
      cancel, files);
  return occupancy_of(set);
}

}  // namespace

}  // namespace graspmap::python

PYBIND11_MODULE(_graspmap, m) {
  using namespace graspmap;
  using namespace graspmap::python;
  m.doc() = "graspmap's plan facade (docs/python.md); use the graspmap package";
  const PlanRequest d;
  m.attr("version") = GRASPMAP_VERSION;
  m.attr("default_gripper") = d.gripper;
  m.attr("default_metric") = d.metrics;
  m.attr("default_rolls") = d.rolls;
  m.attr("default_top") = d.top;
  m.attr("default_normal_radius") = d.normal_radius;
  m.attr("default_density") = d.density;
  m.attr("default_layout") = layout_name(d.layout);
  m.attr("default_backend") = plan_backend_name(d.backend);

  py::class_<PlanRun, std::shared_ptr<PlanRun>>(m, "PlanRun")
      .def("voxel_arrays", [](const PlanRun& r) { return voxel_arrays(*r.result); })
      .def("metric_count", [](const PlanRun& r) { return r.result->prepared->metrics.size(); })
      .def("metric_arrays", [](const PlanRun& r, size_t i) { return metric_arrays(*r.result, i); })
      .def("info", &run_info)
      .def("save", &save_run, py::arg("folder"), py::arg("formats") = "");

  m.def(
      "plan",
      [](const py::dict& args, const std::string& calibration, const std::vector<std::string>& command,
         const py::object& progress) { return run_request(python_request(args), command, calibration, progress); },
      py::arg("args"), py::arg("calibration"), py::arg("command"), py::arg("progress"));
  add_simulate(m);
  m.def("gripper_at", &gripper_at, py::arg("gripper"), py::arg("leaf"));
  m.def("presets", &preset_list);
  m.def("metrics", &metric_list, py::arg("plugin_dirs"));
  m.def("occupancy", &read_occupancy, py::arg("target"), py::arg("leaf"), py::arg("reader_options"),
        py::arg("gripper"), py::arg("plugin_dirs"));
}
