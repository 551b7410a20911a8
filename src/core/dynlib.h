/* dynlib.h - libraries opened on first use. A program that never reads a
 * mesh or a TIFF, plays no audio and opens no window does not load assimp,
 * libtiff, libsndfile or SDL2 and the 50 libraries behind them: they were
 * 17 of the 20 ms that every run of `displace` spent before main().
 *
 * A table names the library by its soname (found by CMake from the library
 * it compiled against) and its functions, typed from the library's own
 * header:
 *
 *     #define TIFF_FUNCS(X) X(TIFFOpen) X(TIFFClose)
 *     DSP__DYNLIB(tiff, DSP_SONAME_TIFF, TIFF_FUNCS)
 *     ...
 *     if (!dsp__dynlib_open(&tiff_lib, name, "reading TIFF", err, n)) return ...;
 *     tiff.TIFFClose(t);
 *
 * The first open loads the library and every function (all or nothing);
 * later ones return at once. Thread-safe; nothing is ever unloaded. */
#ifndef DSP_DYNLIB_H
#define DSP_DYNLIB_H

#include <stddef.h>

typedef struct dsp__dynlib {
    const char *soname;
    const char *const *names;   /* the functions, in the order of the table */
    void *table;                /* count pointers, filled by the first open */
    size_t count;
    int state;                  /* 0 not tried, 1 loaded, -1 failed */
} dsp__dynlib;

/* 1 when every function is there; otherwise 0 and, in err, the line
 * "NAME: WHAT needs SONAME, which cannot be loaded (...)". */
int dsp__dynlib_open(dsp__dynlib *lib, const char *name, const char *what, char *err, size_t n);

#define DSP__DYNLIB_MEMBER(f) __typeof__(f) *f;
#define DSP__DYNLIB_NAME(f) #f,
#define DSP__DYNLIB(var, soname, LIST)                                                            \
    static struct { LIST(DSP__DYNLIB_MEMBER) } var;                                              \
    static const char *const var##_names[] = {LIST(DSP__DYNLIB_NAME)};                           \
    static dsp__dynlib var##_lib = {soname, var##_names, &var, sizeof var##_names / sizeof *var##_names, 0};

#endif
