/* mesh_io.c - the file system assimp sees: every file an importer opens
 * (the mesh itself, a glTF's external buffers and images, an OBJ's mtllib)
 * goes through dsp__open_input, so it is a regular file (a FIFO or device
 * is refused at once, never waited on), within the size limit and the
 * memory budget, and remembered by the input guard; a memory load is one
 * named buffer and nothing else. Reads are pread on our descriptor.
 * Writes are refused: importers only read. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/file.h"
#include "core/limits.h"
#include "mesh/mesh.h"

typedef struct io_file {
    int fd;                     /* -1: the memory buffer */
    const unsigned char *data;  /* the memory buffer */
    size_t size, at;
} io_file;

static io_file *file_of(struct aiFile *f) { return (io_file *)(void *)f->UserData; }

static size_t io_read(struct aiFile *f, char *buf, size_t size, size_t count)
{
    io_file *h = file_of(f);
    if (!size || !count || h->at >= h->size) return 0;
    size_t want = (h->size - h->at) / size < count ? (h->size - h->at) / size : count, got = 0;
    want *= size;
    if (h->fd < 0) {
        memcpy(buf, h->data + h->at, want);
        got = want;
    }
    while (h->fd >= 0 && got < want) {
        ssize_t k = pread(h->fd, buf + got, want - got, (off_t)(h->at + got));
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) break;
        got += (size_t)k;
    }
    h->at += got;
    return got / size;
}

static size_t io_write(struct aiFile *f, const char *buf, size_t size, size_t count)
{
    (void)f; (void)buf; (void)size; (void)count;
    return 0;
}

static size_t io_tell(struct aiFile *f) { return file_of(f)->at; }
static size_t io_size(struct aiFile *f) { return file_of(f)->size; }
static void io_flush(struct aiFile *f) { (void)f; }

static enum aiReturn io_seek(struct aiFile *f, size_t offset, enum aiOrigin origin)
{
    io_file *h = file_of(f);
    size_t base = origin == aiOrigin_SET ? 0 : origin == aiOrigin_CUR ? h->at : h->size;
    if (offset > h->size || base > h->size - offset) return aiReturn_FAILURE;
    h->at = base + offset;
    return aiReturn_SUCCESS;
}

static struct aiFile *io_open(struct aiFileIO *io, const char *path, const char *mode)
{
    dsp__mesh_io *m = (dsp__mesh_io *)(void *)io->UserData;
    if (!mode || strchr(mode, 'w') || strchr(mode, 'a') || strchr(mode, '+')) return NULL;
    io_file h = {.fd = -1};
    if (m->memory_name) {                       /* a memory load: its one buffer, by its name */
        if (strcmp(path, m->memory_name)) return NULL;
        h.data = m->memory;
        h.size = m->memory_size;
    } else {
        dsp_result code;
        char ignored[256];
        struct stat st;
        h.fd = dsp__open_input(path, ignored, sizeof ignored, &code);
        if (h.fd < 0) return NULL;
        if (fstat(h.fd, &st) != 0 || (uint64_t)st.st_size > DSP__MAX_MESH_FILE_BYTES ||
            !dsp__fits_memory((uint64_t)st.st_size)) {
            close(h.fd);
            return NULL;
        }
        h.size = (size_t)st.st_size;
    }
    struct aiFile *f = calloc(1, sizeof *f + sizeof h);
    if (!f) {
        if (h.fd >= 0) close(h.fd);
        return NULL;
    }
    memcpy(f + 1, &h, sizeof h);
    *f = (struct aiFile){io_read, io_write, io_tell, io_size, io_seek, io_flush, (aiUserData)(void *)(f + 1)};
    return f;
}

static void io_close(struct aiFileIO *io, struct aiFile *f)
{
    (void)io;
    if (!f) return;
    if (file_of(f)->fd >= 0) close(file_of(f)->fd);
    free(f);
}

void dsp__mesh_io_init(dsp__mesh_io *m, const void *memory, size_t size, const char *memory_name)
{
    memset(m, 0, sizeof *m);
    m->memory = memory;
    m->memory_size = size;
    m->memory_name = memory_name;
    m->io = (struct aiFileIO){io_open, io_close, (aiUserData)(void *)m};
}
