/* overlay.c - see overlay.h. Rendered lines are kept while their text
 * stays, so a frame redraws only what changed (the frame rate, a value). */
#include <SDL2/SDL.h>
#include <SDL2/SDL_ttf.h>
#include <stdlib.h>
#include <string.h>

#include "lazy_lib.h"
#include "overlay.h"

#define TTF_FUNCS(X) X(TTF_Init) X(TTF_OpenFont) X(TTF_CloseFont) X(TTF_RenderUTF8_Blended) X(TTF_FontLineSkip) \
    X(TTF_SizeUTF8)
CLI_LAZY_LIB(ttf, DSP_SONAME_SDL2_TTF, TTF_FUNCS)
#define SURFACE_FUNCS(X) X(SDL_FreeSurface) X(SDL_ConvertSurfaceFormat)
CLI_LAZY_LIB(surf, DSP_SONAME_SDL2, SURFACE_FUNCS)

enum { CACHE = 48, TEXT = 160 };

struct cli_overlay {
    TTF_Font *font;
    int skip;                                   /* line height */
    int advance;                                /* a character's width (the font is monospaced) */
    struct { char text[TEXT]; SDL_Surface *s; } cache[CACHE];
};

cli_overlay *cli_overlay_open(int point_size, char *err, size_t n)
{
    char why[200];
    if (!cli_lazy_open(&ttf_lib, why, sizeof why) || !cli_lazy_open(&surf_lib, why, sizeof why)) {
        snprintf(err, n, "displace view: the on-screen display %s", why);
        return NULL;
    }
    const char *path = getenv("DISPLACE_FONT");
    if (!path || !*path) path = DSP_FONT;
    cli_overlay *ov = calloc(1, sizeof *ov);
    if (!ov || ttf.TTF_Init() != 0 || !(ov->font = ttf.TTF_OpenFont(path, point_size))) {
        snprintf(err, n, "displace view: %s: cannot open the overlay's font (Debian: fonts-dejavu-core; or set "
                         "DISPLACE_FONT)", path);
        free(ov);
        return NULL;
    }
    ov->skip = ttf.TTF_FontLineSkip(ov->font);
    int h = 0;
    if (ttf.TTF_SizeUTF8(ov->font, "MMMMMMMMMM", &ov->advance, &h) != 0) ov->advance = 0;
    ov->advance /= 10;   /* a monospaced font's cell */
    return ov;
}

void cli_overlay_close(cli_overlay *ov)
{
    if (!ov) return;
    for (int i = 0; i < CACHE; i++)
        if (ov->cache[i].s) surf.SDL_FreeSurface(ov->cache[i].s);
    ttf.TTF_CloseFont(ov->font);
    free(ov);
}

/* The line rendered white on transparent, as ARGB8888: from the cache
 * entry `slot` when its text is the same. */
static SDL_Surface *line_surface(cli_overlay *ov, int slot, const char *text)
{
    if (ov->cache[slot].s && !strcmp(ov->cache[slot].text, text)) return ov->cache[slot].s;
    if (ov->cache[slot].s) surf.SDL_FreeSurface(ov->cache[slot].s);
    ov->cache[slot].s = NULL;
    snprintf(ov->cache[slot].text, TEXT, "%s", text);
    SDL_Surface *s = *text ? ttf.TTF_RenderUTF8_Blended(ov->font, text, (SDL_Color){255, 255, 255, 255}) : NULL;
    if (s && s->format->format != SDL_PIXELFORMAT_ARGB8888) {
        SDL_Surface *c = surf.SDL_ConvertSurfaceFormat(s, SDL_PIXELFORMAT_ARGB8888, 0);
        surf.SDL_FreeSurface(s);
        s = c;
    }
    return ov->cache[slot].s = s;
}

int cli_overlay_draw(cli_overlay *ov, uint8_t *rgba, int w, int h, int x, int y, const char *const *lines, int n,
                     int highlight)
{
    int width = 0;
    for (int i = 0; i < n && i < CACHE; i++) {
        SDL_Surface *s = line_surface(ov, i, lines[i]);
        if (s && s->w > width) width = s->w;
    }
    /* the box: the frame darkened to 40% under the text, 6 pixels around */
    int bx0 = x - 6 > 0 ? x - 6 : 0, by0 = y - 4 > 0 ? y - 4 : 0;
    int bx1 = x + width + 6 < w ? x + width + 6 : w, by1 = y + n * ov->skip + 4 < h ? y + n * ov->skip + 4 : h;
    for (int py = by0; py < by1; py++)
        for (int px = bx0; px < bx1; px++)
            for (int c = 0; c < 3; c++) {
                uint8_t *p = rgba + ((size_t)py * w + px) * 4 + c;
                *p = (uint8_t)(*p * 2 / 5);
            }
    for (int i = 0; i < n && i < CACHE; i++) {
        SDL_Surface *s = ov->cache[i].s;
        int ly = y + i * ov->skip, inv = i == highlight;
        if (inv)   /* the selected line: dark text on a light bar */
            for (int py = ly; py < ly + ov->skip && py < h; py++)
                for (int px = bx0; px < bx1; px++) memset(rgba + ((size_t)py * w + px) * 4, 210, 3);
        if (!s) continue;
        for (int sy = 0; sy < s->h; sy++) {
            int py = ly + sy;
            if (py < 0 || py >= h) continue;
            const uint32_t *row = (const uint32_t *)(const void *)((const uint8_t *)s->pixels + (size_t)sy * s->pitch);
            for (int sx = 0; sx < s->w; sx++) {
                int px = x + sx;
                unsigned a = row[sx] >> 24;
                if (px < 0 || px >= w || !a) continue;
                uint8_t *p = rgba + ((size_t)py * w + px) * 4, ink = inv ? 0 : 255;
                for (int c = 0; c < 3; c++) p[c] = (uint8_t)((p[c] * (255 - a) + ink * a + 127) / 255);
            }
        }
    }
    return ov->skip;
}

int cli_overlay_advance(const cli_overlay *ov) { return ov->advance; }
