/* main.c - the displace command: dispatches to render and bench, prints
 * help and version. */
#include <signal.h>
#include <malloc.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "commands.h"
#include "options.h"
#include "displace.h"

static void usage(FILE *out)
{
    fprintf(out,
            "displace %s - displacement mapping: a height map displaces a finely subdivided\n"
            "quad, shaded with an environment reflection, a fresnel term and an RGBA logo.\n\n"
            "Usage:\n"
            "  displace render [options] -o OUT.png   one frame to PNG (8/16-bit), JPEG or OpenEXR\n"
            "  displace animate [options] --duration S -o OUT\n"
            "                                         frames or a video (.mp4 .webm .gif)\n"
            "  displace view [options]                a window, in real time, with a settings panel\n"
            "  displace bake [options] -o OUT.obj|.ply|.stl|.glb\n"
            "                                         the displaced surface as a mesh\n"
            "  displace bench [options]               time the renderer (ms/frame, frames/s)\n"
            "  displace --help | --version\n\n"
            "Run 'displace help COMMAND' (or 'displace COMMAND --help') for its options; every\n"
            "command also reads them from a JSON file (--scene FILE.json).\n"
            "Without input files the built-in scene is used: 'displace render -o demo.png'.\n",
            DSP_VERSION_STRING);
}

/* SIGINT, SIGTERM, SIGHUP: the temporary files of the writes in progress are
 * removed, one line says so, and the exit status is 128 + the signal
 * (animate installs its own: it finishes the frame and the video). A signal
 * the parent left ignored (nohup) stays ignored. */
static void on_signal(int sig)
{
    dsp_remove_temporaries();
    static const char msg[] = "displace: interrupted, nothing written\n";
    ssize_t w = write(2, msg, sizeof msg - 1);
    (void)w;
    _exit(128 + sig);
}

static void catch_signals(void)
{
    const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    for (size_t k = 0; k < sizeof sigs / sizeof *sigs; k++) {
        struct sigaction old, sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        if (sigaction(sigs[k], NULL, &old) == 0 && old.sa_handler != SIG_IGN) sigaction(sigs[k], &sa, NULL);
    }
}

int main(int argc, char **argv)
{
    catch_signals();
    /* Past the file size limit (ulimit -f) a write fails with EFBIG and the
     * output's temporary file is removed with one line, instead of the
     * default SIGXFSZ killing the process and leaving it behind. */
    signal(SIGXFSZ, SIG_IGN);
    /* no output of ours replaces a file it read, by any name */
    dsp_guard_inputs(true);
    /* Blocks of a megabyte and more get a mapping of their own, always:
     * glibc would otherwise raise this threshold after the first big free
     * and serve later big buffers from the heap, where every realloc of a
     * growing array copies it (a third of a bake's page faults). */
    mallopt(M_MMAP_THRESHOLD, 1 << 20);
    /* Freed memory at the top of the heap stays there up to 256 MB: Mesa's
     * llvmpipe frees its scene (bins, triangle setup) after every frame and
     * takes it again for the next, and the default trim (128 kB) handed it
     * back each time, so the GL backend spent 70 ms a 1080p frame in page
     * faults (this kernel takes 8 us a 4 KiB page). */
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "__flags") && argc == 3) {   /* for the bash completion */
        static const struct { const char *name; cli_mode mode; } modes[] = {
            {"render", CLI_RENDER}, {"animate", CLI_ANIMATE}, {"view", CLI_VIEW}, {"bake", CLI_BAKE}, {"bench", CLI_BENCH}};
        for (size_t k = 0; k < sizeof modes / sizeof *modes; k++)
            if (!strcmp(argv[2], modes[k].name)) { cli_print_flags(modes[k].mode); return 0; }
        return 2;
    }
    if (!strcmp(cmd, "help") && argc >= 3) {      /* displace help CMD: CMD --help */
        char *args[] = {argv[0], argv[2], "--help", NULL};
        static const char *const cmds[] = {"render", "animate", "view", "bake", "bench"};
        for (size_t k = 0; k < sizeof cmds / sizeof *cmds; k++)
            if (!strcmp(argv[2], cmds[k])) return main(3, args);
        fprintf(stderr, "displace help: unknown command \"%s\" (see displace --help)\n", argv[2]);
        return 2;
    }
    if (!strcmp(cmd, "-h") || !strcmp(cmd, "--help") || !strcmp(cmd, "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "-V")) {
        printf("displace %s (libdisplace %s)\n%s\n", DSP_VERSION_STRING, dsp_version(), dsp_build_info());
        return 0;
    }
    if (!strcmp(cmd, "render")) return cmd_render(argc, argv);
    if (!strcmp(cmd, "bench")) return cmd_bench(argc, argv);
    if (!strcmp(cmd, "animate")) return cmd_animate(argc, argv);
    if (!strcmp(cmd, "bake")) return cmd_bake(argc, argv);
    if (!strcmp(cmd, "view")) return cmd_view(argc, argv);
    fprintf(stderr, "displace: unknown command \"%s\" (see displace --help)\n", cmd);
    return 2;
}
