/* scratch.h - the harnesses that load by path: one folder of their own
 * under /tmp for the process (removed at exit, once emptied), and a file
 * written whole into it. */
#ifndef DSP_FUZZ_SCRATCH_H
#define DSP_FUZZ_SCRATCH_H

#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

static char scratch_dir_path[64];

static void scratch_remove(void) { rmdir(scratch_dir_path); }

/* /tmp/dsp_fuzz_NAME_PID, made on the first call. */
static const char *scratch_dir(const char *name)
{
    if (!scratch_dir_path[0]) {
        snprintf(scratch_dir_path, sizeof scratch_dir_path, "/tmp/dsp_fuzz_%s_%ld", name, (long)getpid());
        mkdir(scratch_dir_path, 0700);
        atexit(scratch_remove);
    }
    return scratch_dir_path;
}

/* d[0 .. n) as the file at path; 0 when it cannot be written. */
static int scratch_put(const char *path, const unsigned char *d, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f) return 0;
    int ok = fwrite(d, 1, n, f) == n;
    return fclose(f) == 0 && ok;
}

#endif
