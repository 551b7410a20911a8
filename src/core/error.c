/* error.c - dsp_result_str(), dsp_version() and the message helper. */
#include <stdarg.h>
#include <stdio.h>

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
    case DSP_RESULT_COUNT: break;
    }
    return "unknown result";
}

dsp_result dsp__fail(char *err, size_t err_size, dsp_result code, const char *fmt, ...)
{
    if (err && err_size) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, err_size, fmt, ap);
        va_end(ap);
    }
    return code;
}
