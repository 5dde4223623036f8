// Running the engine from Python: the GIL released, Ctrl-C turned into the
// engine's cancel flag, the engine's errors into Python's exceptions with the
// command's one-line messages.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace graspmap::python {

// Runs `work` on a worker thread with the GIL released, `cancel` (shared with
// the engine's hooks) set once the interpreter reports a pending signal; the
// calling thread checks for one ten times a second. Rethrows what `work`
// threw, translated by translate_engine_error; after an interrupt, the
// pending KeyboardInterrupt. `paths` are the files the request names: a
// failure while one of them is missing is FileNotFoundError. `tick`, when
// given, runs on the calling thread with the GIL at each check (a progress
// callback); a Python exception it raises stops the engine as a signal does.
void run_engine(const std::function<void()>& work, std::atomic<bool>& cancel,
                const std::vector<std::string>& paths = {}, const std::function<void()>& tick = {});

// Raises the Python exception of the exception being handled (call inside a
// catch block): ValueError for a request that cannot be run as given,
// FileNotFoundError when one of `paths` does not exist, KeyboardInterrupt
// for graspmap::Interrupted, RuntimeError otherwise.
[[noreturn]] void translate_engine_error(const std::vector<std::string>& paths);

}  // namespace graspmap::python
