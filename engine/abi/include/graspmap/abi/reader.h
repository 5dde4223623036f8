/* Reader plugins: a target file or source in, occupied voxels out. */
#ifndef GRASPMAP_ABI_READER_H
#define GRASPMAP_ABI_READER_H

#include "graspmap/abi/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The reader hands occupied voxels to the host as axis-aligned boxes of whole
 * voxels (a pruned octree leaf is one cube, a voxel row one box). Indices are
 * the spec's voxel indices (OctoMap key minus 32768). */
typedef struct gm_voxel_sink {
  void* host;
  /* Must be called once, before any box. */
  int (*set_resolution)(void* host, double leaf);
  int (*add_box)(void* host, const int32_t min_index[3], const uint32_t size[3]);
  /* Optional provenance for outputs (may be NULL-safe no-op). */
  void (*set_info)(void* host, const char* key, const char* value);
  /* Optional: a label for one occupied voxel (the mesh reader sends each
   * shell voxel's OBJ material name). Labels travel with the voxels into the
   * outputs (map.ply's `material` property, grasps.json). A voxel labelled
   * twice keeps the first label. NULL where the host keeps no labels: check
   * before calling. */
  int (*add_label)(void* host, const int32_t index[3], const char* label);
} gm_voxel_sink;

/* The arguments of one read call. */
typedef struct gm_read_args {
  uint32_t struct_size;          /* sizeof(gm_read_args) of the host */
  const char* source;            /* a path or a prefixed source ("builtin:box") */
  const gm_option* options;      /* reader options; unknown keys must be refused with an error */
  size_t option_count;
  const gm_voxel_sink* sink;
  char* err;
  size_t err_len;
} gm_read_args;

/* Reads args->source and sends its occupied voxels to args->sink. */
typedef int (*gm_reader_read_fn)(const gm_read_args* args);

/* One reader, registered with gm_registrar.add_reader (static storage). */
typedef struct gm_reader {
  uint32_t struct_size;          /* sizeof(gm_reader) */
  const char* name;              /* what --reader names */
  const char* description;
  const char* extensions;        /* comma separated, lower case, no dot: "bt,ot" */
  const char* prefixes;          /* comma separated source prefixes: "builtin:" */
  gm_reader_read_fn read;
} gm_reader;

#ifdef __cplusplus
}
#endif

#endif /* GRASPMAP_ABI_READER_H */
