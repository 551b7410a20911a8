/* ply_check.c - structural validation of PLY before it reaches assimp,
 * whose PLY reader (5.2) crashes on malformed headers and on binary bodies
 * shorter than the header promises. Checked here: every header line is one
 * the format defines, types are PLY types, counts are sane, and a binary
 * body holds every element the header declares (list lengths included). */
#include <ctype.h>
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

/* The header as parsed: its elements and format (0 ascii, 1 little, 2 big
 * endian), and where the body starts. */
typedef struct header {
    elem e[MAX_ELEMS];
    int ne, format;
    const unsigned char *body;
} header;

/* One header line's words w[0..k) into hd. Strict, as assimp's reader
 * needs: "ply", one format line, then only comment, obj_info, element and
 * property lines, "end_header" last (at_end: it is the header's last
 * line); no blank lines, no words beyond a line's own. */
static dsp_result header_line(header *hd, char w[6][64], int k, int lineno, int at_end, int *formats)
{
    int is_end = !strcmp(w[0], "end_header");
    if ((lineno == 0) != !strcmp(w[0], "ply") || (lineno == 0 && k != 1) || (is_end && (k != 1 || !at_end)))
        return DSP_ERR_FORMAT;
    if (lineno == 0 || is_end || !strcmp(w[0], "comment") || !strcmp(w[0], "obj_info")) return DSP_OK;
    if (lineno == 1 && strcmp(w[0], "format")) return DSP_ERR_FORMAT;
    elem *e = hd->e;
    if (!strcmp(w[0], "format") && k >= 3) {
        if ((*formats)++ || hd->ne) return DSP_ERR_FORMAT;   /* once, before the elements */
        hd->format = !strcmp(w[1], "ascii") ? 0 : !strcmp(w[1], "binary_little_endian") ? 1
                   : !strcmp(w[1], "binary_big_endian") ? 2 : -1;
        return hd->format < 0 || strcmp(w[2], "1.0") ? DSP_ERR_UNSUPPORTED : DSP_OK;
    }
    /* An element's name starts with a letter: assimp reads a leading run of
     * digits as the count ("element 888..8face 6" took it 22 GB). */
    int named = isalpha((unsigned char)w[1][0]) || w[1][0] == '_';
    if (!strcmp(w[0], "element") && k == 3 && hd->ne < MAX_ELEMS && named) {
        char *end;
        unsigned long long c = strtoull(w[2], &end, 10);
        elem *el = &e[hd->ne++];
        el->count = c;
        el->is_vertex = !strcmp(w[1], "vertex");
        el->is_face = !strcmp(w[1], "face");
        el->nprops = 0;
        return *end || w[2][0] == '-' || c > DSP_MAX_MESH_TRIANGLES * 4ull ? DSP_ERR_FORMAT : DSP_OK;
    }
    if (!strcmp(w[0], "property") && hd->ne > 0 && e[hd->ne - 1].nprops < MAX_PROPS) {
        elem *el = &e[hd->ne - 1];
        int list = !strcmp(w[1], "list");
        snprintf(el->names[el->nprops], sizeof el->names[0], "%s", list ? (k >= 5 ? w[4] : "") : w[2]);
        prop *p = &el->props[el->nprops++];
        if (k == 3 && !list && type_size(w[1])) {
            p->size = type_size(w[1]);
            p->list_count_size = 0;
            p->is_float = !strncmp(w[1], "float", 5) || !strcmp(w[1], "double");
            return DSP_OK;
        }
        if (k == 5 && list && type_size(w[2]) && type_size(w[3]) && type_size(w[2]) <= 4) {
            p->list_count_size = type_size(w[2]);
            p->size = type_size(w[3]);
            p->is_signed = type_signed(w[3]);
            return DSP_OK;
        }
    }
    return DSP_ERR_FORMAT;
}

/* The header of data (lines end in LF or CRLF), or one line why not. */
static dsp_result parse_header(const unsigned char *data, size_t size, header *hd, const char *name, char *err,
                               size_t n)
{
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
    hd->ne = 0;
    hd->format = -1;
    hd->body = hdr_end;
    dsp_result r = DSP_OK;
    int lineno = 0, formats = 0;
    for (char *line = h, *nl; r == DSP_OK && (nl = strchr(line, '\n')); line = nl + 1, lineno++) {
        *nl = 0;
        if (nl > line && nl[-1] == '\r') nl[-1] = 0;
        char w[6][64] = {{0}};   /* words past k stay empty strings */
        int k = sscanf(line, "%63s %63s %63s %63s %63s %63s", w[0], w[1], w[2], w[3], w[4], w[5]);
        r = k < 1 ? DSP_ERR_FORMAT : header_line(hd, w, k, lineno, nl + 1 == h + hlen, &formats);
    }
    free(h);
    if (r == DSP_OK && hd->format < 0) r = DSP_ERR_FORMAT;
    for (int i = 0; r == DSP_OK && i < hd->ne; i++)
        if (hd->e[i].is_vertex && !vertex_sets_ok(&hd->e[i])) r = DSP_ERR_FORMAT;
    if (r != DSP_OK)
        return dsp__fail(err, n, r, "%s: %s PLY header", name, r == DSP_ERR_UNSUPPORTED ? "unsupported" : "malformed");
    return DSP_OK;
}

/* What is wrong with a body, if anything. */
typedef enum body { BODY_OK, BODY_SHORT, BODY_VALUE, BODY_INDEX, BODY_NOT_FINITE } body;

/* ASCII: the body as a stream of numbers, as the reader takes it: every
 * property of every record must be there, lists included. */
static body check_ascii(const header *hd, const unsigned char *end, unsigned long long nverts)
{
    const char *q = (const char *)hd->body, *qend = (const char *)end;
    for (int i = 0; i < hd->ne; i++) {
        const elem *e = &hd->e[i];
        for (unsigned long long c = 0; c < e->count; c++)
            for (int pi = 0; pi < e->nprops; pi++) {
                const prop *pr = &e->props[pi];
                long long len = 1;
                double v;
                if (pr->list_count_size) {
                    int got = ascii_number(&q, qend, &v);
                    if (got == 0) return BODY_SHORT;
                    if (got < 0 || v != floor(v) || v < 0 || v > 64) return BODY_VALUE;
                    len = (long long)v;
                    if (e->is_face && len < 3) return BODY_INDEX;
                }
                for (long long k = 0; k < len; k++) {
                    int got = ascii_number(&q, qend, &v);
                    if (got == 0) return BODY_SHORT;
                    if (got < 0) return BODY_VALUE;
                    if (pr->list_count_size && e->is_face && !(v >= 0 && v < (double)nverts && v == floor(v)))
                        return BODY_INDEX;
                }
            }
    }
    return BODY_OK;
}

/* A float or double of a binary body, in its byte order. */
static double read_real(const unsigned char *p, int size, int big)
{
    unsigned char b[8];
    for (int k = 0; k < size; k++) b[k] = p[big ? size - 1 - k : k];
    float f;
    double d;
    if (size == 4) { memcpy(&f, b, 4); return f; }
    memcpy(&d, b, 8);
    return d;
}

/* Binary: walk the body, list lengths included; it must hold it all. */
static body check_binary(const header *hd, const unsigned char *end, unsigned long long nverts)
{
    const unsigned char *p = hd->body;
    const int big = hd->format == 2;
    for (int i = 0; i < hd->ne; i++) {
        const elem *e = &hd->e[i];
        for (unsigned long long c = 0; c < e->count; c++)
            for (int q = 0; q < e->nprops; q++) {
                const prop *pr = &e->props[q];
                size_t need = (size_t)(pr->list_count_size ? pr->list_count_size : pr->size);
                if ((size_t)(end - p) < need) return BODY_SHORT;
                if (pr->list_count_size) {
                    unsigned long long len = read_count(p, pr->list_count_size, big);
                    p += pr->list_count_size;
                    if (len > 64 || (size_t)(end - p) < len * (size_t)pr->size) return BODY_SHORT;
                    if (e->is_face && len < 3) return BODY_INDEX;   /* points and lines: not polygons */
                    for (unsigned long long k = 0; e->is_face && k < len; k++)
                        if (read_index(p + k * (size_t)pr->size, pr->size, pr->is_signed, big) >= nverts)
                            return BODY_INDEX;
                    p += len * (size_t)pr->size;
                } else {
                    if (e->is_vertex && pr->is_float) {   /* finite coordinates only */
                        double d = read_real(p, pr->size, big);
                        if (!(d == d && d > -1e30 && d < 1e30)) return BODY_NOT_FINITE;
                    }
                    p += pr->size;
                }
            }
    }
    return BODY_OK;
}

dsp_result dsp__ply_check(const unsigned char *data, size_t size, const char *name, char *err, size_t n)
{
    header hd;
    dsp_result r = parse_header(data, size, &hd, name, err, n);
    if (r != DSP_OK) return r;
    /* Faces index vertices: every index must name one. */
    unsigned long long nverts = 0;
    for (int i = 0; i < hd.ne; i++) if (hd.e[i].is_vertex) nverts = hd.e[i].count;
    static const char *const why[] = {
        [BODY_SHORT] = "PLY body shorter than its header says (truncated?)",
        [BODY_VALUE] = "a PLY value is not a number within +-1e30",
        [BODY_INDEX] = "a PLY face names a missing vertex or has under 3",
        [BODY_NOT_FINITE] = "a PLY vertex value is not finite"};
    body b = hd.format == 0 ? check_ascii(&hd, data + size, nverts) : check_binary(&hd, data + size, nverts);
    return b == BODY_OK ? DSP_OK : dsp__fail(err, n, DSP_ERR_FORMAT, "%s: %s", name, why[b]);
}
