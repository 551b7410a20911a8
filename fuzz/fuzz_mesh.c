/* fuzz_mesh.c - libFuzzer harness of the mesh loading, through assimp with
 * the format hint FUZZ_HINT (obj, ply, glb, gltf), then our own code on what
 * it returns: one level of subdivision, displacement, normals. */
#include <stdint.h>
#include <stdlib.h>

#include "displace.h"

#define STR2(x) #x
#define STR(x) STR2(x)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    dsp_mesh m, d;
    char err[256];
    if (dsp_mesh_load_memory(data, size, STR(FUZZ_HINT), "fuzz", &m, err, sizeof err) != DSP_OK) return 0;
    static float texel[16] = {0.1f, 0.2f, 0.3f, 1, 0.9f, 0.8f, 0.7f, 1, 0.5f, 0.5f, 0.5f, 1, 0, 0, 0, 1};
    const dsp_image h = {.width = 2, .height = 2, .rgba = texel};
    if (m.uv && m.ntris < 100000 &&
        dsp_mesh_displace(&m, 1, &h, 0.1f, 0.5f, &d, err, sizeof err) == DSP_OK)
        dsp_mesh_free(&d);
    dsp_mesh_free(&m);
    return 0;
}
