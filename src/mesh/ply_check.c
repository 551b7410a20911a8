/* ply_check.c - structural validation of PLY before it reaches assimp,
 * whose PLY reader (5.2) crashes on malformed headers and on binary bodies
 * shorter than the header promises. Checked here: every header line is one
 * the format defines, types are PLY types, counts are sane, and a binary
 * body holds every element the header declares (list lengths included). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mesh/mesh.h"

static int type_size(const char *t)
{
    static const char *const names[] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double",
                                        "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
    static const int sizes[] = {1, 1, 2, 2, 4, 4, 4, 8, 1, 1, 2, 2, 4, 4, 4, 8};
    for (int i = 0; i < 16; i++) if (!strcmp(t, names[i])) return sizes[i];
    return 0;
}

enum { MAX_ELEMS = 16, MAX_PROPS = 32 };
typedef struct prop { int size, list_count_size, is_signed, is_float; } prop;
typedef struct elem {
    unsigned long long count;
    int nprops, is_vertex, is_face;
    prop props[MAX_PROPS];
    char names[MAX_PROPS][64];
} elem;

static int has(const elem *e, const char *name)
{
    for (int i = 0; i < e->nprops; i++) if (!strcmp(e->names[i], name)) return 1;
    return 0;
}

/* assimp's reader and its vertex welding assume whole attribute sets: x y z,
 * all of nx ny nz or none, both coordinates of a uv pair or neither, and
 * red green blue together; no name twice; no lists among the vertices. */
static int vertex_sets_ok(const elem *e)
{
    static const char *const sets[][3] = {{"x", "y", "z"}, {"nx", "ny", "nz"}, {"red", "green", "blue"},
                                          {"s", "t", NULL}, {"u", "v", NULL}, {"texture_u", "texture_v", NULL},
                                          {"texture_s", "texture_t", NULL}};
    for (int i = 0; i < e->nprops; i++) {
        if (e->props[i].list_count_size) return 0;
        for (int j = 0; j < i; j++) if (!strcmp(e->names[i], e->names[j])) return 0;
    }
    for (size_t k = 0; k < sizeof sets / sizeof *sets; k++) {
        int n = 0, of = sets[k][2] ? 3 : 2;
        for (int c = 0; c < of; c++) n += has(e, sets[k][c]);
        if (n != 0 && n != of) return 0;
        if (k == 0 && n != of) return 0;   /* positions are required */
    }
    return 1;
}

static int type_signed(const char *t) { return t[0] != 'u'; }

/* The next whitespace-separated token of [*q, end) as a number: 1, or 0
 * when there is none (the body ends early), or -1 when it is not a number
 * or not within +-1e30. */
static int ascii_number(const char **q, const char *end, double *v)
{
    const char *p = *q;
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) p++;
    char tok[64];
    size_t n = 0;
    while (p < end && *p != ' ' && *p != '\t' && *p != '\n' && *p != '\r' && n < sizeof tok - 1) tok[n++] = *p++;
    tok[n] = 0;
    *q = p;
    if (!n) return 0;
    char *stop;
    *v = strtod(tok, &stop);
    return *stop == 0 && *v == *v && *v > -1e30 && *v < 1e30 ? 1 : -1;
}

/* Reads an index of `size` bytes, signed or not; negative gives ~0. */
static unsigned long long read_index(const unsigned char *p, int size, int is_signed, int big)
{
    unsigned long long v = 0;
    for (int i = 0; i < size; i++) v |= (unsigned long long)p[big ? size - 1 - i : i] << (8 * i);
    if (is_signed && size < 8 && (v >> (8 * size - 1)) & 1) return ~0ull;
    return v;
}

/* Reads an unsigned list length of `size` bytes. */
static unsigned long long read_count(const unsigned char *p, int size, int big)
{
    unsigned long long v = 0;
    for (int i = 0; i < size; i++) v |= (unsigned long long)p[big ? size - 1 - i : i] << (8 * i);
    if (size < 8 && (v >> (8 * size - 1)) & 1) v |= ~0ull << (8 * size);   /* negative as signed */
    return v;
}

dsp_result dsp__ply_check(const unsigned char *data, size_t size, const char *name, char *err, size_t n)
{
    /* lines end in LF or CRLF */
    const unsigned char *hdr_end = NULL;
    for (size_t i = 0; i + 11 <= size && i < 65536; i++) {
        if (memcmp(data + i, "end_header", 10) || (i > 0 && data[i - 1] != '\n')) continue;
        if (data[i + 10] == '\n') hdr_end = data + i + 11;
        else if (data[i + 10] == '\r' && i + 12 <= size && data[i + 11] == '\n') hdr_end = data + i + 12;
        break;
    }
    if (size < 5 || (memcmp(data, "ply\n", 4) && memcmp(data, "ply\r\n", 5)) || !hdr_end)
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: not a PLY file (no header)", name);
    size_t hlen = (size_t)(hdr_end - data);
    for (size_t i = 0; i < hlen; i++)   /* text only: a NUL would end the line scan below */
        if ((data[i] < 0x20 && data[i] != '\n' && data[i] != '\r' && data[i] != '\t') || data[i] >= 0x7f)
            return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: malformed PLY header", name);
    char *h = malloc(hlen + 1);
    if (!h) return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", name);
    memcpy(h, data, hlen);
    h[hlen] = 0;
    elem e[MAX_ELEMS];
    int ne = 0, format = -1, formats = 0;   /* format: 0 ascii, 1 little, 2 big */
    dsp_result r = DSP_OK;
    /* Strict, as assimp's reader needs: "ply", one format line, then only
     * comment, obj_info, element and property lines, "end_header" last; no
     * blank lines, no words beyond a line's own. */
    int lineno = 0;
    for (char *line = h, *nl; r == DSP_OK && (nl = strchr(line, '\n')); line = nl + 1, lineno++) {
        *nl = 0;
        if (nl > line && nl[-1] == '\r') nl[-1] = 0;
        char w[6][64];
        int k = sscanf(line, "%63s %63s %63s %63s %63s %63s", w[0], w[1], w[2], w[3], w[4], w[5]);
        if (k < 1) { r = DSP_ERR_FORMAT; break; }
        int is_end = !strcmp(w[0], "end_header");
        if ((lineno == 0) != !strcmp(w[0], "ply") || (lineno == 0 && k != 1) || (is_end && (k != 1 || nl + 1 != h + hlen))) {
            r = DSP_ERR_FORMAT;
            break;
        }
        if (lineno == 0 || is_end || !strcmp(w[0], "comment") || !strcmp(w[0], "obj_info")) continue;
        if (lineno == 1 && strcmp(w[0], "format")) { r = DSP_ERR_FORMAT; break; }
        if (!strcmp(w[0], "format") && k >= 3) {
            if (formats++ || ne) { r = DSP_ERR_FORMAT; break; }   /* once, before the elements */
            format = !strcmp(w[1], "ascii") ? 0 : !strcmp(w[1], "binary_little_endian") ? 1
                   : !strcmp(w[1], "binary_big_endian") ? 2 : -1;
            if (format < 0 || strcmp(w[2], "1.0")) r = DSP_ERR_UNSUPPORTED;
        } else if (!strcmp(w[0], "element") && k == 3 && ne < MAX_ELEMS) {
            char *end;
            unsigned long long c = strtoull(w[2], &end, 10);
            if (*end || w[2][0] == '-' || c > DSP_MAX_MESH_TRIANGLES * 4ull) r = DSP_ERR_FORMAT;
            e[ne].count = c;
            e[ne].is_vertex = !strcmp(w[1], "vertex");
            e[ne].is_face = !strcmp(w[1], "face");
            e[ne++].nprops = 0;
        } else if (!strcmp(w[0], "property") && ne > 0 && e[ne - 1].nprops < MAX_PROPS) {
            elem *el = &e[ne - 1];
            int list = !strcmp(w[1], "list");
            snprintf(el->names[el->nprops], sizeof el->names[0], "%s", list ? (k >= 5 ? w[4] : "") : w[2]);
            prop *p = &el->props[el->nprops++];
            if (k == 3 && !list && type_size(w[1])) {
                p->size = type_size(w[1]);
                p->list_count_size = 0;
                p->is_float = !strncmp(w[1], "float", 5) || !strcmp(w[1], "double");
            }
            else if (k == 5 && list && type_size(w[2]) && type_size(w[3]) && type_size(w[2]) <= 4) {
                p->list_count_size = type_size(w[2]);
                p->size = type_size(w[3]);
                p->is_signed = type_signed(w[3]);
            } else r = DSP_ERR_FORMAT;
        } else {
            r = DSP_ERR_FORMAT;
        }
    }
    free(h);
    if (r == DSP_OK && format < 0) r = DSP_ERR_FORMAT;
    for (int i = 0; r == DSP_OK && i < ne; i++)
        if (e[i].is_vertex && !vertex_sets_ok(&e[i])) r = DSP_ERR_FORMAT;
    if (r != DSP_OK)
        return dsp__fail(err, n, r, "%s: %s PLY header", name, r == DSP_ERR_UNSUPPORTED ? "unsupported" : "malformed");
    /* Faces index vertices: every index must name one. */
    unsigned long long nverts = 0;
    for (int i = 0; i < ne; i++) if (e[i].is_vertex) nverts = e[i].count;
    if (format == 0) {
        /* ASCII: the body as a stream of numbers, as the reader takes it:
         * every property of every record must be there, lists included. */
        const char *q = (const char *)hdr_end, *qend = (const char *)data + size;
        for (int i = 0; i < ne; i++)
            for (unsigned long long c = 0; c < e[i].count; c++)
                for (int pi = 0; pi < e[i].nprops; pi++) {
                    const prop *pr = &e[i].props[pi];
                    long long len = 1;
                    if (pr->list_count_size) {
                        double v;
                        int got = ascii_number(&q, qend, &v);
                        if (got == 0) goto short_body;
                        if (got < 0 || v != floor(v) || v < 0 || v > 64) goto bad_value;
                        len = (long long)v;
                        if (e[i].is_face && len < 3) goto bad_index;
                    }
                    for (long long k = 0; k < len; k++) {
                        double v;
                        int got = ascii_number(&q, qend, &v);
                        if (got == 0) goto short_body;
                        if (got < 0) goto bad_value;
                        if (pr->list_count_size && e[i].is_face && !(v >= 0 && v < (double)nverts && v == floor(v)))
                            goto bad_index;
                    }
                }
        return DSP_OK;
    }
    /* Binary: walk the body, list lengths included; it must hold it all. */
    const unsigned char *p = hdr_end, *end = data + size;
    for (int i = 0; i < ne; i++)
        for (unsigned long long c = 0; c < e[i].count; c++)
            for (int q = 0; q < e[i].nprops; q++) {
                const prop *pr = &e[i].props[q];
                size_t need = (size_t)(pr->list_count_size ? pr->list_count_size : pr->size);
                if ((size_t)(end - p) < need) goto short_body;
                if (pr->list_count_size) {
                    unsigned long long len = read_count(p, pr->list_count_size, format == 2);
                    p += pr->list_count_size;
                    if (len > 64 || (size_t)(end - p) < len * (size_t)pr->size) goto short_body;
                    if (e[i].is_face && len < 3) goto bad_index;   /* points and lines: not polygons */
                    for (unsigned long long k = 0; e[i].is_face && k < len; k++)
                        if (read_index(p + k * (size_t)pr->size, pr->size, pr->is_signed, format == 2) >= nverts)
                            goto bad_index;
                    p += len * (size_t)pr->size;
                } else {
                    if (e[i].is_vertex && pr->is_float) {   /* finite coordinates only */
                        double d;
                        if (pr->size == 4) {
                            float f;
                            unsigned char b[4];
                            for (int k = 0; k < 4; k++) b[k] = p[format == 2 ? 3 - k : k];
                            memcpy(&f, b, 4);
                            d = f;
                        } else {
                            unsigned char b[8];
                            for (int k = 0; k < 8; k++) b[k] = p[format == 2 ? 7 - k : k];
                            memcpy(&d, b, 8);
                        }
                        if (!(d == d && d > -1e30 && d < 1e30))
                            return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: a PLY vertex value is not finite", name);
                    }
                    p += pr->size;
                }
            }
    return DSP_OK;
short_body:
    return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: PLY body shorter than its header says (truncated?)", name);
bad_value:
    return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: a PLY value is not a number within +-1e30", name);
bad_index:
    return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: a PLY face names a missing vertex or has under 3", name);
}
