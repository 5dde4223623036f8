/* graspmap plugin ABI, version 2: the one header a plugin includes.
 *
 * The one door between the engine and every metric, reader or exporter,
 * built-in or not, one header per kind (the layout of Embree's rtcore.h):
 *
 *   graspmap/abi/version.h   GM_ABI_VERSION and the rule for raising it
 *   graspmap/abi/common.h    GM_PLUGIN_EXPORT, GM_OK / GM_ERROR, parameters, options
 *   graspmap/abi/metric.h    probe terms, gm_score_args, gm_metric
 *   graspmap/abi/reader.h    the voxel sink, gm_read_args, gm_reader
 *   graspmap/abi/exporter.h  the run view, the output sink, gm_export_args, gm_exporter
 *   graspmap/abi/plugin.h    the entry point, gm_plugin_library_info, gm_registrar
 *
 * A plugin library exports graspmap_plugin_info() (plugin.h), whose
 * registration callback adds any number of metrics, readers and exporters.
 * Every callback takes one `const gm_..._args*` whose first field is
 * struct_size, so fields can be appended without a new signature (as
 * Embree's RTCIntersectFunctionNArguments). Errors never cross the boundary
 * as C++ exceptions: callbacks return GM_OK or GM_ERROR and write one line
 * into args->err.
 *
 * Only plain C types appear here, so a plugin can be written in C or C++ and
 * built out of tree against the installed package (find_package(graspmap)).
 * ABI 1 plugins still load: graspmap/abi/v1.h is their frozen header. */
#ifndef GRASPMAP_PLUGIN_ABI_H
#define GRASPMAP_PLUGIN_ABI_H

#include "graspmap/abi/version.h"
#include "graspmap/abi/common.h"
#include "graspmap/abi/metric.h"
#include "graspmap/abi/reader.h"
#include "graspmap/abi/exporter.h"
#include "graspmap/abi/plugin.h"

#endif /* GRASPMAP_PLUGIN_ABI_H */
