/* gl_none.c - the OpenGL backend when libepoxy was not found at build time. */
#include "core/error.h"
#include "gl/gl_backend.h"

dsp_result dsp__gl_create(dsp__gl **out, char *err, size_t n)
{
    *out = NULL;
    return dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "GL backend: not built (libepoxy was not found when it was built)");
}
void dsp__gl_destroy(dsp__gl *g) { (void)g; }
const char *dsp__gl_device(const dsp__gl *g) { (void)g; return "none"; }
int dsp__gl_built(void) { return 0; }
dsp_result dsp__gl_render(dsp__gl *g, const dsp__resolved *rs, const dsp__frame *f, uint8_t *rgba,
                          dsp__gl_mode mode)
{
    (void)g; (void)rs; (void)f; (void)rgba; (void)mode;
    return DSP_ERR_UNSUPPORTED;
}
