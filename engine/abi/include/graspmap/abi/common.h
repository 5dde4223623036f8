/* What every kind of plugin shares: the export macro, the return codes and
 * the declaration of a parameter or an option. Unchanged since ABI 1. */
#ifndef GRASPMAP_ABI_COMMON_H
#define GRASPMAP_ABI_COMMON_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#define GM_PLUGIN_EXPORT __declspec(dllexport)
#else
#define GM_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

/* Errors never cross the boundary as C++ exceptions: a callback returns
 * GM_OK or GM_ERROR and writes one line into the caller's err buffer. */
enum { GM_OK = 0, GM_ERROR = 1 };

/* Flags of a parameter's valid range. */
enum {
  GM_PARAM_HAS_MIN = 1u << 0,
  GM_PARAM_MIN_EXCLUSIVE = 1u << 1,
  GM_PARAM_HAS_MAX = 1u << 2,
  GM_PARAM_MAX_EXCLUSIVE = 1u << 3,
  GM_PARAM_INTEGER = 1u << 4
};

typedef struct gm_param_info {
  const char* name;   /* one flat namespace across all metrics (spec 6) */
  double default_value;
  double min_value;   /* used when GM_PARAM_HAS_MIN */
  double max_value;   /* used when GM_PARAM_HAS_MAX */
  uint32_t flags;
  const char* help;
} gm_param_info;

/* One "key=value" (a reader option as given on the command line, a run
 * property). */
typedef struct gm_option {
  const char* key;
  const char* value;
} gm_option;

typedef struct gm_named_value {
  const char* name;
  double value;
} gm_named_value;

#ifdef __cplusplus
}
#endif

#endif /* GRASPMAP_ABI_COMMON_H */
