#include "request_args.hpp"

#include <pybind11/stl.h>

#include "engine_call.hpp"
#include "graspmap/io/gripper_file.hpp"
#include "graspmap/plan/error_text.hpp"
#include "graspmap/plan/request_checks.hpp"

namespace py = pybind11;

namespace graspmap::python {

namespace {

template <class T>
T arg(const py::dict& args, const char* key) {
  return args[key].cast<T>();
}

}  // namespace

GripperSpec gripper_spec(const py::object& g) {
  GripperSpec s;
  if (py::isinstance<py::str>(g) || py::hasattr(g, "__fspath__")) {
    s.preset_or_file = py::str(py::module_::import("os").attr("fspath")(g));
  } else if (py::hasattr(g, "_json")) {
    // A gripper given in metres is the request's own value: what is wrong with it is a ValueError.
    try {
      s.given = io::parse_gripper_json(g.attr("_json").cast<std::string>(), "python");
    } catch (const std::exception& e) {
      throw py::value_error(error_line(e));
    }
  } else {
    throw py::value_error("gripper must be a preset name, a gripper file or a graspmap.Gripper");
  }
  return s;
}

PythonRequest python_request(const py::dict& args) {
  RequestNumbers n;
  n.rolls = arg<int64_t>(args, "rolls");
  n.top = arg<int64_t>(args, "top");
  n.threads = arg<int64_t>(args, "threads");
  n.standoff = arg<double>(args, "standoff");
  n.nms_radius = arg<double>(args, "nms_radius");
  n.normal_radius = arg<int64_t>(args, "normal_radius");
  n.leaf = arg<double>(args, "leaf");
  n.mass = arg<std::optional<double>>(args, "mass");
  n.density = arg<double>(args, "density");
  n.roi = arg<std::optional<std::vector<double>>>(args, "roi").value_or(std::vector<double>{});
  if (const auto at = arg<std::optional<std::vector<double>>>(args, "at")) {
    if (at->size() != 3) throw py::value_error("at must be three numbers X, Y, Z (metres)");
    n.at = Vec3{(*at)[0], (*at)[1], (*at)[2]};
  }
  PythonRequest p;
  PlanRequest& q = p.request;
  try {
    check_request_numbers(n);
    q.layout = layout_named(arg<std::string>(args, "layout"));
    q.backend = backend_named(arg<std::string>(args, "backend"));
    for (const std::string& f : arg<std::vector<std::string>>(args, "fragile")) add_fragile_spec(q.fragile, f);
  } catch (...) {
    translate_engine_error({});
  }
  if (q.backend == PlanBackend::Mpi)
    throw py::value_error("backend 'mpi' splits a plan across processes: run `mpirun graspmap plan --backend mpi`");
  p.target = python_target(args["target"], n.leaf, args["origin"], arg<std::vector<std::string>>(args, "reader_options"));
  q.target = p.target.sources;
  const GripperSpec g = gripper_spec(args["gripper"]);
  if (g.given) q.gripper_given = g.given;
  else q.gripper = g.preset_or_file;
  q.metrics = arg<std::string>(args, "metric");
  q.params = arg<std::vector<std::string>>(args, "params");
  q.rolls = uint32_t(n.rolls);
  q.standoff = n.standoff;
  q.top = uint32_t(n.top);
  q.threads = int(n.threads);
  if (n.roi.size() == 6) q.roi = Box{{n.roi[0], n.roi[1], n.roi[2]}, {n.roi[3], n.roi[4], n.roi[5]}};
  q.at = n.at;
  q.nms_radius = n.nms_radius;
  q.normal_radius = int(n.normal_radius);
  q.plugin_dirs = arg<std::vector<std::string>>(args, "plugin_dirs");
  q.mass = n.mass;
  q.density = n.density;
  p.files = p.target.files;
  if (!g.given && !is_gripper_preset(g.preset_or_file)) p.files.push_back(g.preset_or_file);
  return p;
}

}  // namespace graspmap::python
