/* lazy_lib.h - the command line's optional libraries, opened when first
 * needed and never linked: libsndfile for --pulse-audio, SDL2 and SDL2_ttf
 * for the viewer (a run that plays no audio and opens no window does not
 * load them and the dozens of libraries behind them at start-up).
 *
 *     #define SNDFILE_FUNCS(X) X(sf_open_fd) X(sf_close)
 *     CLI_LAZY_LIB(sndfile, DSP_SONAME_SNDFILE, SNDFILE_FUNCS)
 *     if (!cli_lazy_open(&sndfile_lib, err, sizeof err)) ...;   // "needs libsndfile.so.1, which ..."
 *     sndfile.sf_close(f);
 *
 * The functions are typed from the library's own header. The command line
 * is one thread: no lock; a failed open is tried once. */
#ifndef DSP_CLI_LAZY_LIB_H
#define DSP_CLI_LAZY_LIB_H

#include <stddef.h>

typedef struct cli_lazy_lib {
    const char *soname;
    const char *const *symbols;
    size_t nsymbols;
    void *fns;        /* a struct of nsymbols function pointers */
    int tried, ok;
} cli_lazy_lib;

/* 1 when the library and all its functions are there; else 0, with
 * "needs SONAME, which cannot be loaded (...)" in err. */
int cli_lazy_open(cli_lazy_lib *lib, char *err, size_t n);

#define CLI_LAZY_FIELD(f) __typeof__(f) *f;
#define CLI_LAZY_SYMBOL(f) #f,
#define CLI_LAZY_LIB(var, soname, LIST)                                                \
    static struct { LIST(CLI_LAZY_FIELD) } var;                                        \
    static const char *const var##_symbols[] = {LIST(CLI_LAZY_SYMBOL)};                \
    static cli_lazy_lib var##_lib = {soname, var##_symbols,                            \
                                     sizeof var##_symbols / sizeof *var##_symbols, &var, 0, 0};

#endif
