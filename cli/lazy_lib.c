/* lazy_lib.c - see lazy_lib.h. */
#include <dlfcn.h>
#include <stdio.h>
#include <string.h>

#include "lazy_lib.h"

int cli_lazy_open(cli_lazy_lib *lib, char *err, size_t n)
{
    if (!lib->tried) {
        lib->tried = 1;
        void *handle = dlopen(lib->soname, RTLD_NOW | RTLD_LOCAL);
        size_t found = 0;
        /* each field is a function pointer the size of a void * (POSIX) */
        while (handle && found < lib->nsymbols) {
            void *fn = dlsym(handle, lib->symbols[found]);
            if (!fn) break;
            memcpy((void **)lib->fns + found++, &fn, sizeof fn);
        }
        lib->ok = handle && found == lib->nsymbols;
    }
    if (!lib->ok) snprintf(err, n, "needs %s, which cannot be loaded (is its package installed?)", lib->soname);
    return lib->ok;
}
