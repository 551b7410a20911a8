/* error.c - dsp_result_str(), dsp_version() and the message helper. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "core/error.h"

const char *dsp_version(void) { return DSP_VERSION_STRING; }

const char *dsp_result_str(dsp_result r)
{
    switch (r) {
    case DSP_OK: return "ok";
    case DSP_ERR_INVALID_ARG: return "invalid argument";
    case DSP_ERR_IO: return "input/output error";
    case DSP_ERR_FORMAT: return "unrecognised or corrupt file";
    case DSP_ERR_UNSUPPORTED: return "unsupported feature";
    case DSP_ERR_TOO_LARGE: return "too large";
    case DSP_ERR_NOMEM: return "out of memory";
    case DSP_ERR_BUSY: return "the renderer is busy with a call on another thread";
    case DSP_RESULT_COUNT: break;
    }
    return "unknown result";
}

/* A message longer than the caller's buffer loses its middle, not its end:
 * messages are "PATH: what: cause", and a long path would otherwise push
 * the cause out. The head keeps the start of the path, "..." marks the cut
 * and the tail keeps the cause. */
dsp_result dsp__fail(char *err, size_t err_size, dsp_result code, const char *fmt, ...)
{
    if (!err || !err_size) return code;
    char full[8192];
    va_list ap;
    va_start(ap, fmt);
    int len = vsnprintf(full, sizeof full, fmt, ap);
    va_end(ap);
    if (len < 0) len = 0;
    if ((size_t)len >= sizeof full) len = (int)sizeof full - 1;
    if ((size_t)len < err_size || err_size < 16) {
        snprintf(err, err_size, "%s", full);
        return code;
    }
    size_t keep = err_size - 4, head = keep / 3, tail = keep - head;   /* the cause is at the end */
    memcpy(err, full, head);
    memcpy(err + head, "...", 3);
    memcpy(err + head + 3, full + (size_t)len - tail, tail);
    err[err_size - 1] = 0;
    return code;
}
