/* content_key.c - what the caches key an embedder's images and meshes on:
 * their content at the call, never their address (a struct reused for the
 * next map, pixels edited in place, a buffer reallocated at the old
 * address: each is a new key). XXH3 (Debian's libxxhash, used header-only)
 * hashes some 20 GB/s here, so a 256x256 map costs about 50 us a frame;
 * the built-in assets are the library's own and immutable, hashed once
 * (dsp__asset_key, assets/builtin.c). */
#define XXH_INLINE_ALL
#include <xxhash.h>

#include "core/content_key.h"

uint64_t dsp__image_key(const dsp_image *img)
{
    if (!img) return 0;
    const int ch = img->channels == 1 ? 1 : 4;
    const size_t n = (size_t)img->width * (size_t)img->height;
    uint64_t seed = (uint64_t)(uint32_t)img->width << 33 ^ (uint64_t)(uint32_t)img->height << 1 ^
                    (uint64_t)img->float_samples ^ (uint64_t)ch << 60;
    if (img->samples16) {   /* the samples, then the two floats that give their heights */
        float map[2] = {img->sample_lo, img->sample_k};
        seed = XXH3_64bits_withSeed(map, sizeof map, seed ^ 1ull << 59);
        return XXH3_64bits_withSeed(img->samples16, n * sizeof(uint16_t), seed) | 1;
    }
    return XXH3_64bits_withSeed(img->rgba, n * ch * sizeof(float), seed) | 1;
}

uint64_t dsp__mesh_key(const dsp_mesh *m)
{
    if (!m) return 0;
    /* each array's hash seeds the next one's */
    uint64_t h = (uint64_t)m->nverts << 32 ^ m->ntris ^ (uint64_t)(m->uv != NULL) << 63;
    h = XXH3_64bits_withSeed(m->pos, sizeof(float) * 3 * (size_t)m->nverts, h);
    h = XXH3_64bits_withSeed(m->nrm, sizeof(float) * 3 * (size_t)m->nverts, h);
    if (m->uv) h = XXH3_64bits_withSeed(m->uv, sizeof(float) * 2 * (size_t)m->nverts, h);
    return XXH3_64bits_withSeed(m->idx, sizeof(uint32_t) * 3 * (size_t)m->ntris, h) | 1;
}
