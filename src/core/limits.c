/* limits.c - the memory budget of displace.h: one process-wide number that
 * the allocators of big things (images, meshes, subdivision, grids) compare
 * their size against before asking for memory. */
#include <stdatomic.h>

#include "core/error.h"
#include "core/limits.h"

static _Atomic uint64_t limit = DSP_DEFAULT_MEMORY_LIMIT;

void dsp_set_memory_limit(uint64_t bytes) { atomic_store(&limit, bytes ? bytes : DSP_DEFAULT_MEMORY_LIMIT); }
uint64_t dsp_memory_limit(void) { return atomic_load(&limit); }
int dsp__fits_memory(uint64_t bytes) { return bytes <= atomic_load(&limit); }
