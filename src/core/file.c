/* file.c - see file.h. */
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/file.h"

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
