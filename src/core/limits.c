/* limits.c - the allocation limit of displace.h: one process-wide number
 * that the allocators of big things (images, meshes, subdivision, grids)
 * compare each size against before asking for memory; and the huge-page advice for
 * such buffers. */
#define _DEFAULT_SOURCE
#include <malloc.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <sys/mman.h>

#include "core/error.h"
#include "core/limits.h"

static _Atomic uint64_t limit = DSP_DEFAULT_ALLOCATION_LIMIT;

void dsp_set_allocation_limit(uint64_t bytes) { atomic_store(&limit, bytes ? bytes : DSP_DEFAULT_ALLOCATION_LIMIT); }
uint64_t dsp_allocation_limit(void) { return atomic_load(&limit); }
int dsp__fits_memory(uint64_t bytes) { return bytes <= atomic_load(&limit); }

/* glibc serves such sizes from an mmap of their own, of the request plus
 * its 16-byte header rounded up to pages. A request of 2 MB multiples less
 * 32 bytes makes that a whole number of huge pages, which the kernel places
 * on a huge-page boundary (also when realloc moves it with mremap); any
 * other length leaves up to 2 MB at each end in small pages. The advice
 * covers the whole mapping, as malloc_usable_size() reports it, so that it
 * is not split (a split one could not grow by mremap: realloc would copy).
 * glibc has written the header into the first huge page before the advice,
 * which leaves that one in small pages: MADV_COLLAPSE (Linux 6.1) makes it
 * one huge page while it holds that single small one. Only advice: with no
 * huge pages to give, or an older kernel, nothing changes. */
#ifndef MADV_COLLAPSE
#define MADV_COLLAPSE 25
#endif
enum { HUGE = 2u << 20, PAGE = 4096, HEADER = 32 };

static size_t rounded(size_t bytes)
{
    return bytes < HUGE || bytes > SIZE_MAX - 2 * HUGE ? bytes : ((bytes + HEADER + HUGE - 1) & ~(size_t)(HUGE - 1)) - HEADER;
}

static void *advise(void *p, size_t bytes)
{
    if (p && bytes >= HUGE) {
        uintptr_t a = (uintptr_t)p & ~(uintptr_t)(PAGE - 1);
        uintptr_t e = ((uintptr_t)p + malloc_usable_size(p) + PAGE - 1) & ~(uintptr_t)(PAGE - 1);
        (void)madvise((void *)a, e - a, MADV_HUGEPAGE);
        if (a % HUGE == 0 && e - a >= HUGE) (void)madvise((void *)a, HUGE, MADV_COLLAPSE);
    }
    return p;
}

void *dsp__malloc_big(size_t bytes) { return advise(malloc(rounded(bytes)), bytes); }
void *dsp__realloc_big(void *p, size_t bytes) { return advise(realloc(p, rounded(bytes)), bytes); }
