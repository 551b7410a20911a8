/* fuzz_path.c - libFuzzer harness of the paths a user's file takes by its
 * name: the first byte picks a name (every extension we read, in any case,
 * and names we must refuse: other assimp formats, none, doubled), the rest
 * is the file, written to a scratch folder and loaded by path as an image
 * and as a mesh, as the command line does. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "displace.h"
#include "scratch.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static const char *const names[] = {
    "a.png", "a.PNG", "a.jpg", "a.jpeg", "a.hdr", "a.tif", "a.tiff", "a.exr", "a.obj", "a.ply", "a.gltf", "a.glb",
    "a.OBJ", "a.Ply", "a.txt", "noext", "a.ply.bak", "a.ase", "a.ogex", "a.csm", "a.off", "a.x", "a.stl", "a.3ds",
    "a.fbx", "a.dae", "a.", ".ply", "a.png.obj", "a.obj.png",
};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = scratch_dir("path");
    if (size < 1) return 0;
    char path[128];
    snprintf(path, sizeof path, "%s/%s", dir, names[data[0] % (sizeof names / sizeof *names)]);
    if (!scratch_put(path, data + 1, size - 1)) return 0;
    char err[256];
    dsp_image img;
    if (dsp_image_load(path, &img, err, sizeof err) == DSP_OK) dsp_image_free(&img);
    dsp_mesh m;
    if (dsp_mesh_load(path, &m, err, sizeof err) == DSP_OK) dsp_mesh_free(&m);
    unlink(path);
    return 0;
}
