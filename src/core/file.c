/* file.c - see file.h. */
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/file.h"

/* ---- the input guard -------------------------------------------------------
 * Every file opened for reading while the guard is on, by device and inode
 * (a name can change; the file cannot), with the name it was read by for the
 * messages. Entries are never freed: a process reads a handful of files. */
typedef struct guarded { dev_t dev; ino_t ino; char *name; } guarded;
static pthread_mutex_t guard_lock = PTHREAD_MUTEX_INITIALIZER;
static int guard_on;
static guarded *guard;
static size_t nguard, capguard;

void dsp_guard_inputs(bool on)
{
    pthread_mutex_lock(&guard_lock);
    guard_on = on;
    pthread_mutex_unlock(&guard_lock);
}

static void guard_stat(const struct stat *st, const char *path)
{
    pthread_mutex_lock(&guard_lock);
    int known = 0;
    for (size_t k = 0; k < nguard && !known; k++) known = guard[k].dev == st->st_dev && guard[k].ino == st->st_ino;
    if (guard_on && !known && (nguard < capguard || (guard = realloc(guard, sizeof *guard * (capguard = 2 * capguard + 8))))) {
        char *name = strdup(path);
        if (name) guard[nguard++] = (guarded){st->st_dev, st->st_ino, name};
    }
    pthread_mutex_unlock(&guard_lock);
}

void dsp_guard_add(const char *path)
{
    struct stat st;
    if (stat(path, &st) == 0 && S_ISREG(st.st_mode)) guard_stat(&st, path);
}

const char *dsp_guard_check(const char *path)
{
    struct stat st;
    const char *hit = NULL;
    if (stat(path, &st) != 0) return NULL;
    pthread_mutex_lock(&guard_lock);
    for (size_t k = 0; k < nguard && !hit; k++)
        if (guard[k].dev == st.st_dev && guard[k].ino == st.st_ino) hit = guard[k].name;
    pthread_mutex_unlock(&guard_lock);
    return hit;
}

int dsp__open_input(const char *path, char *err, size_t n, dsp_result *code)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    if (fd < 0) {
        *code = dsp__fail(err, n, DSP_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        const char *what = S_ISDIR(st.st_mode) ? "a directory" : S_ISFIFO(st.st_mode) ? "a FIFO"
                         : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)         ? "a device"
                                                                              : "not a regular file";
        close(fd);
        *code = dsp__fail(err, n, DSP_ERR_IO, "%s: cannot read %s: only regular files are read", path, what);
        return -1;
    }
    guard_stat(&st, path);
    int flags = fcntl(fd, F_GETFL);           /* reads of a regular file block as usual */
    if (flags >= 0) fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    *code = DSP_OK;
    return fd;
}

dsp_result dsp__read_input(const char *path, uint64_t max_bytes, unsigned char **data, size_t *size, char *err,
                           size_t n)
{
    *data = NULL;
    *size = 0;
    dsp_result r;
    int fd = dsp__open_input(path, err, n, &r);
    if (fd < 0) return r;
    struct stat st;
    unsigned char *buf = NULL;
    if (fstat(fd, &st) != 0) {
        r = dsp__fail(err, n, DSP_ERR_IO, "%s: cannot read: %s", path, strerror(errno));
    } else if ((uint64_t)st.st_size > max_bytes) {
        r = dsp__fail(err, n, DSP_ERR_TOO_LARGE, "%s: file of %llu bytes is above the %llu limit", path,
                      (unsigned long long)st.st_size, (unsigned long long)max_bytes);
    } else if (!(buf = malloc(st.st_size ? (size_t)st.st_size : 1))) {
        r = dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    } else {
        size_t got = 0, want = (size_t)st.st_size;
        while (got < want) {
            ssize_t k = read(fd, buf + got, want - got);
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0) break;
            got += (size_t)k;
        }
        if (got != want) r = dsp__fail(err, n, DSP_ERR_IO, "%s: read error (the file changed?)", path);
    }
    close(fd);
    if (r != DSP_OK) { free(buf); return r; }
    *data = buf;
    *size = (size_t)st.st_size;
    return DSP_OK;
}
