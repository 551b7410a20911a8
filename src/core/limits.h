/* limits.h - dsp__fits_memory(): whether an allocation of `bytes` stays in
 * the budget of dsp_set_memory_limit(). */
#ifndef DSP_LIMITS_H
#define DSP_LIMITS_H

#include <stdint.h>

int dsp__fits_memory(uint64_t bytes);

#endif
