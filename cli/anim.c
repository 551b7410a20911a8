/* anim.c - see anim.h: the audio behind --pulse-audio, through libsndfile. */
#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <math.h>
#include <sndfile.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "anim.h"
#include "lazy_lib.h"

#define SNDFILE_FUNCS(X) X(sf_open_fd) X(sf_strerror) X(sf_close) X(sf_readf_float)
CLI_LAZY_LIB(sndfile, DSP_SONAME_SNDFILE, SNDFILE_FUNCS)

/* Opens the audio once: a regular file only (opened non-blocking and
 * checked on the descriptor: a FIFO is refused at once, not waited on). The
 * descriptor stays in *fd, rewound for each later use, so the length, the
 * envelope and the soundtrack ffmpeg muxes all come from the same file
 * whatever happens to its name meanwhile. */
static SNDFILE *open_audio(const char *path, const char *cmd, int *fd, SF_INFO *info)
{
    memset(info, 0, sizeof *info);
    if (*fd < 0) {
        int f = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
        struct stat st;
        if (f < 0 || fstat(f, &st) != 0 || !S_ISREG(st.st_mode)) {
            const char *what = f < 0                    ? strerror(errno)
                               : S_ISFIFO(st.st_mode) ? "cannot read a FIFO: only regular files are read"
                               : S_ISDIR(st.st_mode)  ? "cannot read a directory: only regular files are read"
                                                      : "not a regular file";
            fprintf(stderr, "displace %s: %s: %s\n", cmd, path, what);
            if (f >= 0) close(f);
            return NULL;
        }
        fcntl(f, F_SETFL, fcntl(f, F_GETFL) & ~O_NONBLOCK);
        *fd = f;
        dsp_guard_add(path);
    }
    char err[256];
    if (!cli_lazy_open(&sndfile_lib, err, sizeof err)) {
        fprintf(stderr, "displace %s: %s: reading audio %s\n", cmd, path, err);
        return NULL;
    }
    lseek(*fd, 0, SEEK_SET);
    SNDFILE *f = sndfile.sf_open_fd(*fd, SFM_READ, info, 0);
    if (!f) fprintf(stderr, "displace %s: %s: cannot read as audio: %s\n", cmd, path, sndfile.sf_strerror(NULL));
    return f;
}

int cli_anim_audio_seconds(const char *path, const char *cmd, int *fd, double *seconds)
{
    SF_INFO info;
    SNDFILE *f = open_audio(path, cmd, fd, &info);
    if (!f) return EXIT_FAIL;
    sndfile.sf_close(f);
    if (info.samplerate < 1 || info.frames < 1) {
        fprintf(stderr, "displace %s: %s: empty audio\n", cmd, path);
        return EXIT_FAIL;
    }
    *seconds = (double)info.frames / (double)info.samplerate;
    return 0;
}

int cli_anim_load_audio(cli_anim *a, const char *path, const char *cmd, int *fd)
{
    SF_INFO info;
    SNDFILE *f = open_audio(path, cmd, fd, &info);
    if (!f) return EXIT_FAIL;
    if (info.channels < 1 || info.samplerate < 1 || info.frames < 1 ||
        info.frames > (sf_count_t)48000 * 3600 * 4 || info.channels > 64) {
        fprintf(stderr, "displace %s: %s: empty or implausible audio (%lld frames, %d channels)\n", cmd,
                path, (long long)info.frames, info.channels);
        sndfile.sf_close(f);
        return EXIT_FAIL;
    }
    float *buf = malloc(sizeof(float) * (size_t)info.channels * 4096);
    float *mono = malloc(sizeof(float) * (size_t)info.frames);
    long n = 0;
    if (buf && mono) {
        sf_count_t got;
        while (n < info.frames && (got = sndfile.sf_readf_float(f, buf, 4096)) > 0) {
            for (sf_count_t i = 0; i < got && n < info.frames; i++, n++) {
                float m = 0;
                for (int c = 0; c < info.channels; c++) m += buf[i * info.channels + c];
                mono[n] = m / (float)info.channels;
            }
        }
    }
    sndfile.sf_close(f);
    free(buf);
    float *envelope = NULL;
    int frames = 0;
    char why[256] = "out of memory";
    if (mono && n > 0) dsp_bass_envelope(mono, n, info.samplerate, a->fps, &envelope, &frames, why, sizeof why);
    else if (mono) snprintf(why, sizeof why, "no samples decoded");
    a->envelope = envelope;
    free(mono);
    if (!envelope) {
        fprintf(stderr, "displace %s: %s: cannot decode the audio: %s\n", cmd, path, why);
        return EXIT_FAIL;
    }
    a->envelope_frames = frames;
    return 0;
}
