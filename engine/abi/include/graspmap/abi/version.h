/* The version of the graspmap plugin ABI, and when it changes. */
#ifndef GRASPMAP_ABI_VERSION_H
#define GRASPMAP_ABI_VERSION_H

/* graspmap/abi/v1.h defines GM_ABI_VERSION as 1 for an ABI 1 plugin's
 * source; it is meant to be included alone, or after plugin_abi.h. */
#ifdef GM_ABI_VERSION
#error "graspmap/abi/v1.h was included before plugin_abi.h: include v1.h alone, or after plugin_abi.h"
#endif

/* The bump rule.
 *
 * Every table and argument struct of this ABI starts with `struct_size`, the
 * sizeof() its writer was built with. A field may be APPENDED to one of them
 * without a new version when a reader that does not know it keeps working:
 * the host reads a plugin's field only where struct_size covers it and
 * treats a missing one as zero (its default), and a plugin reads a host's
 * field only where the host's struct_size covers it. Appending also covers a
 * new enum value or flag bit that an older peer may safely ignore, and a new
 * registrar entry (gm_registrar.add_*), which a plugin calls only where the
 * registrar's struct_size covers it.
 *
 * GM_ABI_VERSION GOES UP when an old peer would misread the other side:
 * a field removed, reordered, retyped or given a new meaning; a callback's
 * signature changed; a new field that an old plugin cannot leave at zero; or
 * the entry point or gm_plugin_library_info changed. The host then refuses
 * a plugin of another version with a message naming both, unless it keeps a
 * frozen copy of that version (graspmap/abi/v1.h) and adapts its tables. */
#define GM_ABI_VERSION 2u

#endif /* GRASPMAP_ABI_VERSION_H */
