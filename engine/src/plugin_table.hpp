// The plugin host's private pieces: the checks every table passes, whatever
// ABI it came from, and the adapter of ABI 1 descriptors (plugin_abi_v1.cpp).
#pragma once

#include <string>

#include "graspmap/plugin_host.hpp"

namespace graspmap::plugin_detail {

// Why `name` may not name a plugin table ("" when fine); `what` is whose
// name it is in the message ("descriptor", "metric table", ...).
std::string check_name(const char* name, const std::string& what);

// Why a table already in ABI 2 form is refused, "" when valid: its callback,
// its parameters, its number and GPU formula; a reader's callback; an
// exporter's callback and format.
std::string check_table(const LoadedPlugin& p);

// Copies an ABI 2 table the plugin declares `struct_size` bytes long into
// the host's, leaving what it does not cover zero. False when it is shorter
// than ABI 2's first tables.
bool copy_metric(const gm_metric* from, gm_metric* to);
bool copy_reader(const gm_reader* from, gm_reader* to);
bool copy_exporter(const gm_exporter* from, gm_exporter* to);

// Reads an ABI 1 descriptor (graspmap/abi/v1.h) into `out`; returns why it
// is refused, "" when valid (check_table included).
std::string adopt_abi1(const void* descriptor, LoadedPlugin* out);

// Calls an ABI 1 table's callback with ABI 2's arguments.
int score_abi1(void (*callback)(), const gm_score_args& a);
int read_abi1(void (*callback)(), const gm_read_args& a);
int export_abi1(void (*callback)(), const gm_export_args& a);

}  // namespace graspmap::plugin_detail
