/* dynlib.c - dlopen() of the optional libraries behind dynlib.h: one lock
 * for all tables, a failed open remembered (and its message given again). */
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "core/dynlib.h"

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;

int dsp__dynlib_open(dsp__dynlib *lib, const char *name, const char *what, char *err, size_t n)
{
    pthread_mutex_lock(&lock);
    if (lib->state == 0) {
        void *h = dlopen(lib->soname, RTLD_NOW | RTLD_LOCAL);
        lib->state = h ? 1 : -1;
        for (size_t i = 0; h && i < lib->count; i++) {
            void *f = dlsym(h, lib->names[i]);
            if (!f) { lib->state = -1; break; }
            /* A table is a struct of function pointers, each the size of a
             * void * (POSIX): stored bytewise, as dlsym's result is. */
            memcpy((char *)lib->table + i * sizeof f, &f, sizeof f);
        }
    }
    int ok = lib->state == 1;
    pthread_mutex_unlock(&lock);
    if (!ok && err && n)
        snprintf(err, n, "%s: %s needs %s, which cannot be loaded (is its package installed?)", name, what,
                 lib->soname);
    return ok;
}
