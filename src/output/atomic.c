/* atomic.c - see atomic.h. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "output/atomic.h"

dsp_result dsp__atomic_open(dsp__atomic *a, const char *path, char *err, size_t n)
{
    memset(a, 0, sizeof *a);
    size_t len = strlen(path);
    a->path = path;
    a->tmp = malloc(len + 16);
    if (!a->tmp) return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    snprintf(a->tmp, len + 16, "%s.tmp.XXXXXX", path);
    int fd = mkstemp(a->tmp);
    if (fd < 0) {
        dsp_result r = dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write: %s", path, strerror(errno));
        free(a->tmp);
        a->tmp = NULL;
        return r;
    }
    /* mkstemp makes the file 0600; give it the mode a plain fopen would. */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    a->f = fdopen(fd, "wb");
    if (!a->f) {
        close(fd);
        unlink(a->tmp);
        free(a->tmp);
        a->tmp = NULL;
        return dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write", path);
    }
    setvbuf(a->f, NULL, _IOFBF, 1 << 20);
    return DSP_OK;
}

dsp_result dsp__atomic_close(dsp__atomic *a, int ok, char *err, size_t n)
{
    if (!a->f) return DSP_ERR_IO;
    errno = 0;
    ok = ok && !ferror(a->f) && fflush(a->f) == 0;
    int saved = errno;
    if (fclose(a->f) != 0 && ok) { ok = 0; saved = errno; }
    a->f = NULL;
    if (ok && rename(a->tmp, a->path) != 0) { ok = 0; saved = errno; }
    if (!ok) unlink(a->tmp);
    free(a->tmp);
    a->tmp = NULL;
    if (ok) return DSP_OK;
    return dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write: %s", a->path, saved ? strerror(saved) : "write failed");
}
