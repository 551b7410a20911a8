/* fuzz_cli.c - libFuzzer harness of the command-line and numeric parsing:
 * the input, split at newlines, is the argument list of `render`, `animate`,
 * `bench` or `bake` (its first byte picks which); the scene it gives is then
 * validated the way the commands do. No file is opened. Run it with
 * -close_fd_mask=2 (scripts/fuzz.sh does): the parser's messages go to stderr. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "options.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1 || size > 4096) return 0;
    char *buf = malloc(size + 1);
    memcpy(buf, data + 1, size - 1);
    buf[size - 1] = 0;
    char *argv[66] = {"displace", "cmd"};
    int argc = 2;
    for (char *p = buf; argc < 64 && p < buf + size - 1;) {
        char *nl = memchr(p, '\n', (size_t)(buf + size - 1 - p));
        if (nl) *nl = 0;
        argv[argc++] = p;
        if (!nl) break;
        p = nl + 1;
    }
    argv[argc] = NULL;
    cli_options o;
    static const cli_mode modes[4] = {CLI_RENDER, CLI_ANIMATE, CLI_BENCH, CLI_BAKE};
    if (cli_parse(argc, argv, 2, modes[data[0] % 4], "fuzz", &o) == 0) {
        o.height_path = o.logo_path = o.env_path = o.background_path = o.mesh_path = NULL;
        o.pulse_audio = NULL;
        o.scene.background_image = NULL;
        if (o.scene.background == DSP_BACKGROUND_IMAGE) o.scene.background = DSP_BACKGROUND_ENV;
        dsp_scene_check(&o.scene, NULL, 0);
        cli_options_free(&o);
    }
    free(buf);
    return 0;
}
