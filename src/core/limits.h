/* limits.h - dsp__fits_memory(): whether an allocation of `bytes` stays in
 * the limit of dsp_set_allocation_limit(); dsp__malloc_big() and
 * dsp__realloc_big(): malloc and realloc for buffers of megabytes. */
#ifndef DSP_LIMITS_H
#define DSP_LIMITS_H

#include <stddef.h>
#include <stdint.h>

int dsp__fits_memory(uint64_t bytes);

/* As malloc and realloc (free() releases them), asking the kernel for
 * transparent huge pages on buffers of 2 MB and more: this kernel faults a
 * fresh 4 KiB page in about 8 us, so a 16 MB image costs 30 ms to touch in
 * small pages and 1 ms in huge ones (measured in the bake's profile). */
void *dsp__malloc_big(size_t bytes);
void *dsp__realloc_big(void *p, size_t bytes);

#endif
