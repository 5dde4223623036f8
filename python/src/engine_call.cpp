#include "engine_call.hpp"

#include <pybind11/pybind11.h>
#include <sys/stat.h>

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <new>
#include <thread>

#include "graspmap/core/cancel.hpp"
#include "graspmap/metric_set.hpp"
#include "graspmap/plan/error_text.hpp"
#include "graspmap/plan/plan_refused.hpp"
#include "graspmap/plan/request_checks.hpp"
#include "graspmap/plugin_errors.hpp"

namespace py = pybind11;

namespace graspmap::python {

namespace {

bool missing(const std::string& path) {
  struct stat st;
  return !path.empty() && ::stat(path.c_str(), &st) != 0;
}

// Errors of the request itself: the values, names and points it gives.
bool request_error(const std::exception& e) {
  return dynamic_cast<const InvalidRequest*>(&e) || dynamic_cast<const PlanRefused*>(&e) ||
         dynamic_cast<const PointOutsideGrid*>(&e) || dynamic_cast<const PointNotOnSurface*>(&e) ||
         dynamic_cast<const MetricListError*>(&e) || dynamic_cast<const ParamSyntaxError*>(&e) ||
         dynamic_cast<const ParamNotANumber*>(&e) || dynamic_cast<const ParamOutOfRange*>(&e) ||
         dynamic_cast<const NoReaderFor*>(&e) || dynamic_cast<const UnknownFormat*>(&e) ||
         dynamic_cast<const std::invalid_argument*>(&e);
}

}  // namespace

[[noreturn]] void translate_engine_error(const std::vector<std::string>& paths) {
  try {
    throw;
  } catch (py::error_already_set&) {
    throw;
  } catch (const py::builtin_exception&) {
    throw;
  } catch (const Interrupted&) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  } catch (const std::bad_alloc& e) {
    PyErr_SetString(PyExc_MemoryError, error_line(e).c_str());
    throw py::error_already_set();
  } catch (const std::exception& e) {
    const std::string line = error_line(e);
    for (const std::string& p : paths)
      if (missing(p)) {
        PyErr_SetObject(PyExc_FileNotFoundError, py::make_tuple(2, line, p).ptr());
        throw py::error_already_set();
      }
    PyErr_SetString(request_error(e) ? PyExc_ValueError : PyExc_RuntimeError, line.c_str());
    throw py::error_already_set();
  }
}

void run_engine(const std::function<void()>& work, std::atomic<bool>& cancel, const std::vector<std::string>& paths,
                const std::function<void()>& tick) {
  std::exception_ptr failure;
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  bool signalled = false;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        work();
      } catch (...) {
        failure = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(m);
      done = true;
      cv.notify_all();
    });
    std::unique_lock<std::mutex> lock(m);
    while (!done) {
      if (cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return done; })) break;
      if (signalled) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire acquire;
        bool raised = PyErr_CheckSignals() != 0;
        if (!raised && tick) {
          try {
            tick();
          } catch (py::error_already_set& e) {
            e.restore();
            raised = true;
          }
        }
        if (raised) {
          signalled = true;  // the exception stays pending until the worker is done
          cancel.store(true);
        }
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (signalled) throw py::error_already_set();  // the KeyboardInterrupt (or what the handler raised)
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (...) {
      translate_engine_error(paths);
    }
  }
}

}  // namespace graspmap::python
