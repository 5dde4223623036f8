#!/usr/bin/env bash
# The layers include only downwards (docs/architecture.md):
#
#   abi  <-  core  <-  io, engine  <-  plan  <-  apps, python
#
# The include roots of the CMake targets already keep most edges out (io is
# not given the engine's headers); this check reads every #include "graspmap/..."
# line of each layer's sources so that a new include root cannot bring one back.
# Prints one line per forbidden edge and exits 1 when there is one.
set -uo pipefail
cd "$(dirname "$0")/.."

status=0
# layer folder(s) | the graspmap/ header prefixes it may include
check() {
  local name=$1 allowed=$2
  shift 2
  local hits
  hits=$(grep -rnoE '#include "graspmap/[^"]+"' "$@" 2>/dev/null |
         grep -vE "\"graspmap/($allowed)" || true)
  if [ -n "$hits" ]; then
    while IFS= read -r h; do echo "check-layers: $name includes above itself: $h"; done <<< "$hits"
    status=1
  fi
}

abi='plugin_abi\.h|scoring\.h|abi/'
check abi "$abi" engine/abi
check core "$abi|core/" engine/core
check io "$abi|core/|io/" io
# the engine proper: everything under engine/ but the layers above and below
engine_dirs=(engine/include engine/src)
[ -d engine/backends ] && engine_dirs+=(engine/backends)
forbidden_in_engine=$(grep -rnoE '#include "graspmap/(io|plan)/[^"]+"' "${engine_dirs[@]}" 2>/dev/null || true)
if [ -n "$forbidden_in_engine" ]; then
  while IFS= read -r h; do echo "check-layers: engine includes io or plan: $h"; done <<< "$forbidden_in_engine"
  status=1
fi
check metric-plugins "$abi" plugins/metrics

[ $status -eq 0 ] && echo "check-layers: every include points downwards"
exit $status
