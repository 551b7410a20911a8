/* error.h - result codes with a one-line message, printf-style. */
#ifndef DSP_ERROR_H
#define DSP_ERROR_H

#include <stddef.h>

#include "displace.h"

/* Writes the message to err (when not NULL) and returns code. */
dsp_result dsp__fail(char *err, size_t err_size, dsp_result code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

#endif
