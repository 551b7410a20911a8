/* view_none.c - `displace view` when SDL2 was not found at build time. */
#include <stdio.h>

#include "commands.h"

int cmd_view(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "displace view: built without SDL2 (install libsdl2-dev and rebuild)\n");
    return 1;
}
