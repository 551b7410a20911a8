/* atomic.c - see atomic.h. */
#include <errno.h>
#include <stdatomic.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "output/atomic.h"

/* The temporary files of the writes in progress, for a signal handler:
 * lock-free slots, so registering never waits and reading is safe at any
 * moment (a writer beyond the slots' count is simply not listed). */
enum { SLOTS = 16 };
static char *_Atomic temporaries[SLOTS];

static void track(char *tmp)
{
    for (int k = 0; k < SLOTS; k++) {
        char *none = NULL;
        if (atomic_compare_exchange_strong(&temporaries[k], &none, tmp)) return;
    }
}

static void untrack(char *tmp)
{
    for (int k = 0; k < SLOTS; k++) {
        char *mine = tmp;
        if (atomic_compare_exchange_strong(&temporaries[k], &mine, NULL)) return;
    }
}

void dsp_remove_temporaries(void)
{
    for (int k = 0; k < SLOTS; k++) {
        char *t = atomic_exchange(&temporaries[k], NULL);
        if (t) unlink(t);
    }
}

/* An existing path that is not a regular file: a character device or a
 * FIFO (/dev/null, /dev/stdout, a pipe) is written straight, never renamed
 * over; anything else is refused. */
static dsp_result open_stream(dsp__atomic *a, const struct stat *st, char *err, size_t n)
{
    if (!S_ISCHR(st->st_mode) && !S_ISFIFO(st->st_mode))
        return dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write: %s", a->path,
                         S_ISDIR(st->st_mode) ? "it is a directory" : "not a regular file, device or pipe");
    /* non-blocking open: a FIFO nobody reads is an error, not a hang */
    int fd = open(a->path, O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) return dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write: %s", a->path, strerror(errno));
    int flags = fcntl(fd, F_GETFL);
    if (flags >= 0) fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    a->f = fdopen(fd, "wb");
    if (!a->f) { close(fd); return dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write", a->path); }
    return DSP_OK;
}

void dsp__temp_name(const char *path, char *out)
{
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    size_t dir = (size_t)(base - path);
    memcpy(out, path, dir);
    if (strlen(base) + 11 <= NAME_MAX) sprintf(out + dir, "%s.tmp.XXXXXX", base);
    else strcpy(out + dir, ".displace.tmp.XXXXXX");   /* a name at the limit leaves no room for a suffix */
}

/* The cause of a failed write: EFBIG is the process's file size limit
 * (ulimit -f; SIGXFSZ is ignored by the displace program, so the write
 * fails instead of killing it). */
static const char *write_cause(int e)
{
    if (e == EFBIG) return "file size limit exceeded (File too large)";
    return e ? strerror(e) : "write failed";
}

dsp_result dsp__atomic_open(dsp__atomic *a, const char *path, char *err, size_t n)
{
    memset(a, 0, sizeof *a);
    a->path = path;
    if (!strcmp(path, "-")) {                  /* standard output, whatever it is */
        int fd = dup(1);
        a->f = fd < 0 ? NULL : fdopen(fd, "wb");
        if (!a->f) { if (fd >= 0) close(fd); return dsp__fail(err, n, DSP_ERR_IO, "-: cannot write to stdout"); }
        return DSP_OK;
    }
    struct stat st;
    int exists = stat(path, &st) == 0;
    if (exists && !S_ISREG(st.st_mode)) return open_stream(a, &st, err, n);
    const char *input = exists ? dsp_guard_check(path) : NULL;
    if (input)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s: is the input %s: refusing to replace it", path, input);
    a->tmp = malloc(strlen(path) + 32);
    if (!a->tmp) return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    dsp__temp_name(path, a->tmp);
    int fd = mkstemp(a->tmp);                   /* O_EXCL: never a planted link */
    if (fd < 0) {
        dsp_result r = dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write: %s", path, strerror(errno));
        free(a->tmp);
        a->tmp = NULL;
        return r;
    }
    /* mkstemp makes the file 0600: an existing output keeps its mode, a new
     * one gets the mode a plain fopen would give it */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, exists ? st.st_mode & 07777 : 0666 & ~mask);
    a->f = fdopen(fd, "wb");
    if (!a->f) {
        close(fd);
        unlink(a->tmp);
        free(a->tmp);
        a->tmp = NULL;
        return dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write", path);
    }
    setvbuf(a->f, NULL, _IOFBF, 1 << 20);
    track(a->tmp);
    return DSP_OK;
}

dsp_result dsp__atomic_room(dsp__atomic *a, uint64_t bytes, char *err, size_t n)
{
    struct statvfs fs;
    if (!a->tmp || !a->f || fstatvfs(fileno(a->f), &fs) != 0) return DSP_OK;   /* not known: the writes will tell */
    uint64_t avail = (uint64_t)fs.f_bavail * (uint64_t)fs.f_frsize;
    if (avail >= bytes) return DSP_OK;
    return dsp__fail(err, n, DSP_ERR_IO, "%s: No space left on device: %.1f MB to write, %.1f MB free", a->path,
                     (double)bytes / 1e6, (double)avail / 1e6);
}

dsp_result dsp__atomic_close(dsp__atomic *a, int ok, char *err, size_t n)
{
    if (!a->f) return DSP_ERR_IO;
    /* stdio keeps no cause with its error flag: the errno of the failed
     * write, if nothing overwrote it, or a file system left with no room. */
    int saved = errno;
    struct statvfs fs;
    if (ferror(a->f)) {
        ok = 0;
        if (fstatvfs(fileno(a->f), &fs) == 0 && fs.f_bavail == 0) saved = ENOSPC;
    } else if (ok) {
        errno = 0;
        ok = ok && fflush(a->f) == 0;
        saved = errno;
    }
    if (fclose(a->f) != 0 && ok) { ok = 0; saved = errno; }
    a->f = NULL;
    if (ok && a->tmp && rename(a->tmp, a->path) != 0) { ok = 0; saved = errno; }
    if (!ok && a->tmp) unlink(a->tmp);
    if (a->tmp) untrack(a->tmp);
    free(a->tmp);
    a->tmp = NULL;
    if (ok) return DSP_OK;
    return dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write: %s", a->path, write_cause(saved));
}
