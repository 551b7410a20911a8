/* overlay.h - the viewer's on-screen text: lines drawn with SDL2_ttf in a
 * real font (DejaVu Sans Mono of Debian's fonts-dejavu-core, or the file
 * $DISPLACE_FONT names) over a translucent box, blended into the RGBA frame
 * before it is shown. SDL2_ttf is opened on first use (core/dynlib.h). */
#ifndef DSP_CLI_OVERLAY_H
#define DSP_CLI_OVERLAY_H

#include <stddef.h>
#include <stdint.h>

typedef struct cli_overlay cli_overlay;

/* NULL and a line in err when the library or the font is missing. */
cli_overlay *cli_overlay_open(int point_size, char *err, size_t n);
void cli_overlay_close(cli_overlay *ov);
/* Draws lines [0, n) from (x, y) into rgba (w x h), line `highlight` (or
 * -1) inverted; returns the line height in pixels. */
int cli_overlay_draw(cli_overlay *ov, uint8_t *rgba, int w, int h, int x, int y, const char *const *lines, int n,
                     int highlight);
/* The width of a character cell in pixels (0 when the font would not say). */
int cli_overlay_advance(const cli_overlay *ov);

#endif
