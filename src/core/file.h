/* file.h - dsp__read_input(): the whole of a file displace reads, from a
 * regular file only. A FIFO, a device or a directory is refused in one
 * line, without blocking: it is opened O_NONBLOCK and checked on the open
 * descriptor (no window between a check and the open). */
#ifndef DSP_FILE_H
#define DSP_FILE_H

#include <stddef.h>
#include <stdint.h>

#include "core/error.h"

/* Reads path (at most max_bytes) into a malloc'd buffer *data of *size
 * bytes; on failure returns the error with nothing allocated. */
dsp_result dsp__read_input(const char *path, uint64_t max_bytes, unsigned char **data, size_t *size, char *err,
                           size_t n);

/* Opens path for reading as a file descriptor, regular files only; -1 with
 * the error written otherwise. */
int dsp__open_input(const char *path, char *err, size_t n, dsp_result *code);

#endif
