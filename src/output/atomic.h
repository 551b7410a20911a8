/* atomic.h - outputs written to a temporary file beside the target (made
 * exclusively, mkstemp) and renamed over it only when complete, so a failed
 * or interrupted write never leaves a partial or truncated file; an existing
 * output keeps its mode. An existing character device or FIFO (/dev/null, a
 * pipe) is written straight and never renamed over; a directory or other
 * non-regular path is refused. "-" is standard output. */
#ifndef DSP_ATOMIC_H
#define DSP_ATOMIC_H

#include <stdint.h>
#include <stdio.h>

#include "core/error.h"

typedef struct dsp__atomic {
    FILE *f;
    char *tmp;                 /* NULL when writing straight to a device or pipe */
    const char *path;
} dsp__atomic;

/* The mkstemp template of path's temporary file, in its folder: NAME.tmp.XXXXXX,
 * or .displace.tmp.XXXXXX where NAME is too long to take a suffix. out
 * holds strlen(path) + 32 bytes. */
void dsp__temp_name(const char *path, char *out);
/* Opens the temporary file; on failure writes the message. */
dsp_result dsp__atomic_open(dsp__atomic *a, const char *path, char *err, size_t n);
/* Fails early, with "No space left on device", when the file system of a
 * temporary file has less than `bytes` free (a device or pipe: never). */
dsp_result dsp__atomic_room(dsp__atomic *a, uint64_t bytes, char *err, size_t n);
/* ok: flush, close and rename; else close and remove. Returns DSP_OK only
 * when the file is in place. */
dsp_result dsp__atomic_close(dsp__atomic *a, int ok, char *err, size_t n);

#endif
