/*
 * bvh.c - the BVH reader and writer.  The reader takes any channel order,
 * CRLF or LF line ends and any whitespace, reads one frame per line and names
 * the file, line and what was expected on every error.  Numbers go through a
 * small exact decimal parser (the fast path: m / 10^k is correctly rounded
 * when m < 2^53 and k <= 22) with strtod in the C locale for the rest; the
 * writer prints each value as the shortest decimal (up to 9 places) that
 * reads back to the same double, so read -> write -> read is the identity.
 */
#include "rv_clip_internal.h"

#include <errno.h>
#include <locale.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

static const double p10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                               1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                               1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

static const char *const chan_name[6] = {"Xposition", "Yposition", "Zposition",
                                         "Xrotation", "Yrotation", "Zrotation"};

/* ------------------------------------------------------------------ lexer */

typedef struct lexer {
    const char *p, *end;
    const char *file;
    int line;
    rv_error *err;
    locale_t cloc, oldloc; /* the C locale for strtod, made on first need */
} lexer;

static int is_space(int ch)
{
    return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\v' || ch == '\f';
}

static void skip_ws(lexer *lx)
{
    while (lx->p < lx->end) {
        char ch = *lx->p;
        if (ch == '\n')
            lx->line++;
        else if (!is_space((unsigned char)ch) && ch != '\0')
            break;
        lx->p++;
    }
}

/* Next token (braces are tokens of their own); len 0 at end of input. */
static const char *next_tok(lexer *lx, size_t *len)
{
    skip_ws(lx);
    const char *s = lx->p;
    if (s >= lx->end) {
        *len = 0;
        return s;
    }
    if (*s == '{' || *s == '}') {
        lx->p++;
        *len = 1;
        return s;
    }
    while (lx->p < lx->end && !is_space((unsigned char)*lx->p) && *lx->p != '\n' && *lx->p != '{' &&
           *lx->p != '}' && *lx->p != '\0')
        lx->p++;
    *len = (size_t)(lx->p - s);
    return s;
}

static int tok_is(const char *t, size_t len, const char *word)
{
    size_t n = strlen(word);
    return len == n && strncasecmp(t, word, n) == 0;
}

static int lex_fail(lexer *lx, const char *what, const char *t, size_t len)
{
    if (len == 0)
        return rv_seterr(lx->err, RV_EFORMAT, "%s:%d: expected %s, found the end of the file",
                         lx->file, lx->line, what);
    return rv_seterr(lx->err, RV_EFORMAT, "%s:%d: expected %s, found '%.*s'", lx->file, lx->line,
                     what, (int)(len > 40 ? 40 : len), t);
}

static int expect(lexer *lx, const char *word)
{
    size_t len;
    const char *t = next_tok(lx, &len);
    if (!tok_is(t, len, word)) {
        char what[64];
        snprintf(what, sizeof what, "'%s'", word);
        return lex_fail(lx, what, t, len);
    }
    return RV_OK;
}

/* Parses a decimal number filling exactly [s, s+len); 0 if it is not one. */
static int parse_number(lexer *lx, const char *s, size_t len, double *out)
{
    const char *p = s, *e = s + len;
    int neg = 0;
    if (p < e && (*p == '-' || *p == '+')) neg = (*p++ == '-');
    uint64_t m = 0;
    int digits = 0, scale = 0, any = 0;
    while (p < e && *p >= '0' && *p <= '9') {
        if (m == 0 && *p == '0') {
            p++, any = 1;
            continue;
        }
        if (digits < 19)
            m = m * 10 + (uint64_t)(*p - '0'), digits++;
        else
            scale++;
        p++, any = 1;
    }
    if (p < e && *p == '.') {
        p++;
        while (p < e && *p >= '0' && *p <= '9') {
            if (m == 0 && *p == '0')
                scale--;
            else if (digits < 19)
                m = m * 10 + (uint64_t)(*p - '0'), digits++, scale--;
            p++, any = 1;
        }
    }
    if (!any) return 0;
    int exp10 = 0, has_exp = 0;
    if (p < e && (*p == 'e' || *p == 'E')) {
        p++;
        int eneg = 0, edig = 0;
        if (p < e && (*p == '-' || *p == '+')) eneg = (*p++ == '-');
        while (p < e && *p >= '0' && *p <= '9') {
            if (exp10 < 100000) exp10 = exp10 * 10 + (*p - '0');
            p++, edig++;
        }
        if (!edig) return 0;
        if (eneg) exp10 = -exp10;
        has_exp = 1;
    }
    if (p != e) return 0;
    int k = scale + exp10;
    if (m == 0) {
        *out = neg ? -0.0 : 0.0;
        return 1;
    }
    if (digits <= 15 && k >= -22 && k <= 22) {
        double v = (double)m;
        v = k < 0 ? v / p10[-k] : v * p10[k];
        *out = neg ? -v : v;
        return 1;
    }
    (void)has_exp;
    /* Slow path: strtod under the C locale (the host may have set another). */
    char buf[128];
    if (len >= sizeof buf) return 0;
    memcpy(buf, s, len);
    buf[len] = '\0';
    if (!lx->cloc) {
        lx->cloc = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
        if (!lx->cloc) return 0;
        lx->oldloc = uselocale(lx->cloc);
    }
    char *endp;
    errno = 0;
    double v = strtod(buf, &endp);
    if (endp != buf + len) return 0;
    *out = v;
    return 1;
}

static int lex_number(lexer *lx, const char *what, double *out)
{
    size_t len;
    const char *t = next_tok(lx, &len);
    if (len == 0 || !parse_number(lx, t, len, out)) return lex_fail(lx, what, t, len);
    if (!isfinite(*out)) return lex_fail(lx, what, t, len);
    return RV_OK;
}

/* --------------------------------------------------------------- reading */

static int add_node(rv_clip *c, int *cap, int parent, const char *name, size_t nlen, rv_error *err)
{
    if (c->nnodes == *cap) {
        int ncap = *cap ? *cap * 2 : 64;
        rv_node *n = realloc(c->nodes, (size_t)ncap * sizeof *n);
        if (!n) return rv_seterr(err, RV_ENOMEM, "out of memory reading the hierarchy");
        c->nodes = n;
        *cap = ncap;
    }
    rv_node *n = &c->nodes[c->nnodes];
    memset(n, 0, sizeof *n);
    n->parent = parent;
    n->joint = -1;
    if (name) {
        n->name = malloc(nlen + 1);
        if (!n->name) return rv_seterr(err, RV_ENOMEM, "out of memory reading the hierarchy");
        memcpy(n->name, name, nlen);
        n->name[nlen] = '\0';
        n->joint = c->njoints++;
    }
    c->nnodes++;
    return RV_OK;
}

/* The rest of the line after the current position, trimmed, stopping before
 * a '{' (a joint's name may hold spaces). */
static const char *rest_of_line(lexer *lx, size_t *len)
{
    while (lx->p < lx->end && is_space((unsigned char)*lx->p)) lx->p++;
    const char *s = lx->p;
    while (lx->p < lx->end && *lx->p != '\n' && *lx->p != '{') lx->p++;
    const char *e = lx->p;
    while (e > s && is_space((unsigned char)e[-1])) e--;
    *len = (size_t)(e - s);
    return s;
}

static int parse_hierarchy(lexer *lx, rv_clip *c)
{
    int cap = 0, rc, depth = 0, cur = -1;
    int *stack = NULL, stack_cap = 0;
    size_t len;
    const char *t;
    if ((rc = expect(lx, "HIERARCHY"))) return rc;
    if ((rc = expect(lx, "ROOT"))) return rc;
    t = rest_of_line(lx, &len);
    if (len == 0) return lex_fail(lx, "the root's name", t, len);
    if ((rc = add_node(c, &cap, -1, t, len, lx->err))) return rc;
    cur = 0;
    if ((rc = expect(lx, "{"))) return rc;
    int has_offset = 0;
    for (;;) {
        if (depth == stack_cap) {
            int ncap = stack_cap ? stack_cap * 2 : 32;
            int *ns = realloc(stack, (size_t)ncap * sizeof *ns);
            if (!ns) {
                rc = rv_seterr(lx->err, RV_ENOMEM, "out of memory reading the hierarchy");
                break;
            }
            stack = ns, stack_cap = ncap;
        }
        stack[depth] = cur;
        int line = lx->line;
        t = next_tok(lx, &len);
        rv_node *n = &c->nodes[cur];
        if (tok_is(t, len, "OFFSET")) {
            int k;
            for (k = 0; k < 3; k++)
                if ((rc = lex_number(lx, "a number (OFFSET x y z)", &n->offset[k]))) break;
            if (rc) break;
            has_offset = 1;
        } else if (tok_is(t, len, "CHANNELS")) {
            double d;
            if (n->joint < 0 || n->has_chan) {
                rc = rv_seterr(
                    lx->err, RV_EFORMAT, "%s:%d: expected %s, found a %s", lx->file, line,
                    n->joint < 0 ? "OFFSET or } in an End Site" : "one CHANNELS line per joint",
                    n->joint < 0 ? "CHANNELS line" : "second CHANNELS line");
                break;
            }
            n->has_chan = 1;
            if ((rc = lex_number(lx, "a channel count (0 to 6)", &d))) break;
            if (d != floor(d) || d < 0 || d > 6) {
                rc = rv_seterr(lx->err, RV_EFORMAT,
                               "%s:%d: expected a channel count from 0 to 6, found %g", lx->file,
                               lx->line, d);
                break;
            }
            n->nchan = (int)d;
            n->col = c->nchan;
            for (int k = 0; k < n->nchan && !rc; k++) {
                t = next_tok(lx, &len);
                int ch = -1;
                for (int q = 0; q < 6; q++)
                    if (tok_is(t, len, chan_name[q])) ch = q;
                if (ch < 0)
                    rc = lex_fail(lx, "a channel name (Xposition ... Zrotation)", t, len);
                else
                    n->chan[k] = (unsigned char)ch;
            }
            if (rc) break;
            c->nchan += n->nchan;
        } else if (tok_is(t, len, "JOINT") || tok_is(t, len, "End")) {
            int end = tok_is(t, len, "End");
            if (!has_offset) {
                rc = lex_fail(lx, "OFFSET before the first child", t, len);
                break;
            }
            if (n->joint < 0) {
                rc = lex_fail(lx, "OFFSET or } in an End Site", t, len);
                break;
            }
            if (end) {
                if ((rc = expect(lx, "Site"))) break;
                rc = add_node(c, &cap, cur, NULL, 0, lx->err);
            } else {
                t = rest_of_line(lx, &len);
                if (len == 0) {
                    rc = lex_fail(lx, "a joint name", t, len);
                    break;
                }
                rc = add_node(c, &cap, cur, t, len, lx->err);
            }
            if (rc) break;
            if ((rc = expect(lx, "{"))) break;
            cur = c->nnodes - 1;
            depth++;
            has_offset = 0;
        } else if (tok_is(t, len, "}")) {
            if (!has_offset) {
                rc = lex_fail(lx, "OFFSET", t, len);
                break;
            }
            if (depth == 0) break; /* the root is closed */
            depth--;
            cur = stack[depth];
            has_offset = 1;
        } else {
            rc = lex_fail(lx,
                          c->nodes[cur].joint < 0 ? "OFFSET or }"
                                                  : "OFFSET, CHANNELS, JOINT, End Site or }",
                          t, len);
            break;
        }
    }
    free(stack);
    if (rc) return rc;
    c->joint_node = malloc((size_t)c->njoints * sizeof *c->joint_node);
    if (!c->joint_node) return rv_seterr(lx->err, RV_ENOMEM, "out of memory");
    for (int i = 0; i < c->nnodes; i++) {
        rv_node_index(&c->nodes[i]);
        if (c->nodes[i].joint >= 0) c->joint_node[c->nodes[i].joint] = i;
    }
    return RV_OK;
}

static int parse_motion(lexer *lx, rv_clip *c)
{
    int rc;
    size_t len;
    const char *t = next_tok(lx, &len);
    if (tok_is(t, len, "ROOT"))
        return rv_seterr(lx->err, RV_EFORMAT,
                         "%s:%d: expected MOTION, found a second ROOT (one skeleton per file)",
                         lx->file, lx->line);
    if (!tok_is(t, len, "MOTION")) return lex_fail(lx, "MOTION", t, len);
    t = next_tok(lx, &len);
    if (tok_is(t, len, "Frames")) {
        if ((rc = expect(lx, ":"))) return rc;
    } else if (!tok_is(t, len, "Frames:"))
        return lex_fail(lx, "'Frames:'", t, len);
    double nf, ft;
    if ((rc = lex_number(lx, "the number of frames", &nf))) return rc;
    if (nf != floor(nf) || nf < 1 || nf > 1e8)
        return rv_seterr(lx->err, RV_EFORMAT, "%s:%d: expected a frame count >= 1, found %g",
                         lx->file, lx->line, nf);
    if ((rc = expect(lx, "Frame"))) return rc;
    t = next_tok(lx, &len);
    if (tok_is(t, len, "Time")) {
        if ((rc = expect(lx, ":"))) return rc;
    } else if (!tok_is(t, len, "Time:"))
        return lex_fail(lx, "'Time:'", t, len);
    if ((rc = lex_number(lx, "the frame time in seconds", &ft))) return rc;
    if (!(ft > 0))
        return rv_seterr(lx->err, RV_EFORMAT, "%s:%d: expected a frame time > 0, found %g",
                         lx->file, lx->line, ft);
    c->frame_time = ft;
    c->nframes = (int)nf;
    size_t total;
    if (!rv_mul_size((size_t)c->nframes, (size_t)(c->nchan ? c->nchan : 1), &total) ||
        (c->nchan > 0 && total > (size_t)(lx->end - lx->p)))
        return rv_seterr(lx->err, RV_EFORMAT,
                         "%s:%d: expected %d frames of %d values, but the file is too short "
                         "(truncated?)",
                         lx->file, lx->line, c->nframes, c->nchan);
    c->data = malloc((total ? total : 1) * sizeof *c->data);
    if (!c->data) return rv_seterr(lx->err, RV_ENOMEM, "out of memory for %d frames", c->nframes);
    /* the rest of the Frame Time line must be empty */
    while (lx->p < lx->end && is_space((unsigned char)*lx->p)) lx->p++;
    if (lx->p < lx->end && *lx->p != '\n') {
        t = next_tok(lx, &len);
        return lex_fail(lx, "the end of the 'Frame Time:' line", t, len);
    }
    for (int f = 0; f < c->nframes; f++) {
        /* find the next non-blank line */
        for (;;) {
            if (lx->p < lx->end && *lx->p == '\n') lx->p++, lx->line++;
            while (lx->p < lx->end && is_space((unsigned char)*lx->p)) lx->p++;
            if (lx->p >= lx->end || *lx->p != '\n') break;
        }
        if (lx->p >= lx->end)
            return rv_seterr(lx->err, RV_EFORMAT,
                             "%s:%d: expected %d frames, found %d (truncated file?)", lx->file,
                             lx->line, c->nframes, f);
        double *row = c->data + (size_t)f * (size_t)c->nchan;
        int k = 0;
        for (;;) {
            while (lx->p < lx->end && is_space((unsigned char)*lx->p)) lx->p++;
            if (lx->p >= lx->end || *lx->p == '\n') break;
            const char *s = lx->p;
            while (lx->p < lx->end && !is_space((unsigned char)*lx->p) && *lx->p != '\n') lx->p++;
            size_t n = (size_t)(lx->p - s);
            double v;
            if (!parse_number(lx, s, n, &v) || !isfinite(v))
                return rv_seterr(lx->err, RV_EFORMAT,
                                 "%s:%d: frame %d, value %d: expected a number, found '%.*s'",
                                 lx->file, lx->line, f + 1, k + 1, (int)(n > 40 ? 40 : n), s);
            if (k < c->nchan) row[k] = v;
            k++;
        }
        if (k != c->nchan)
            return rv_seterr(lx->err, RV_EFORMAT,
                             "%s:%d: frame %d has %d values, expected %d (the channels of the "
                             "hierarchy)%s",
                             lx->file, lx->line, f + 1, k, c->nchan,
                             lx->p >= lx->end && k < c->nchan ? " (truncated file?)" : "");
    }
    skip_ws(lx);
    if (lx->p < lx->end)
        return rv_seterr(lx->err, RV_EFORMAT,
                         "%s:%d: expected the end of the file after %d frames (the 'Frames:' "
                         "count), found more data",
                         lx->file, lx->line, c->nframes);
    return RV_OK;
}

rv_clip *rv_clip_parse(const char *text, size_t len, const char *name, const rv_clip_opts *o,
                       rv_error *err)
{
    rv_clip_opts def;
    if (!o) rv_clip_opts_init(&def), o = &def;
    if (!text) {
        rv_seterr(err, RV_EINVAL, "rv_clip_parse: no text");
        return NULL;
    }
    rv_clip *c = calloc(1, sizeof *c);
    if (!c) {
        rv_seterr(err, RV_ENOMEM, "out of memory");
        return NULL;
    }
    c->opts = *o;
    lexer lx = {text, text + len, name ? name : "(string)", 1, err, (locale_t)0, (locale_t)0};
    int rc = parse_hierarchy(&lx, c);
    if (!rc) rc = parse_motion(&lx, c);
    if (lx.cloc) {
        uselocale(lx.oldloc);
        freelocale(lx.cloc);
    }
    if (!rc) rc = rv_clip_prepare(c, err);
    if (rc) {
        rv_clip_free(c);
        return NULL;
    }
    return c;
}

rv_clip *rv_clip_load(const char *path, const rv_clip_opts *o, rv_error *err)
{
    if (!path) {
        rv_seterr(err, RV_EINVAL, "rv_clip_load: no path");
        return NULL;
    }
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        rv_seterr(err, RV_EIO, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, len = 0;
    char *buf = malloc(cap);
    while (buf) {
        if (len == cap) {
            char *nb = cap > SIZE_MAX / 2 ? NULL : realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb, cap *= 2;
        }
        size_t n = fread(buf + len, 1, cap - len, fp);
        len += n;
        if (n == 0) break;
    }
    int bad = ferror(fp);
    fclose(fp);
    if (!buf) {
        rv_seterr(err, RV_ENOMEM, "%s: out of memory reading the file", path);
        return NULL;
    }
    if (bad) {
        free(buf);
        rv_seterr(err, RV_EIO, "%s: read error", path);
        return NULL;
    }
    rv_clip *c = rv_clip_parse(buf, len, path, o, err);
    free(buf);
    return c;
}

/* --------------------------------------------------------------- writing */

typedef struct sbuf {
    char *p;
    size_t len, cap;
    int oom;
    locale_t cloc, oldloc;
} sbuf;

static char *sb_room(sbuf *b, size_t n)
{
    if (b->oom) return NULL;
    if (b->len + n + 1 > b->cap) {
        size_t nc = b->cap ? b->cap : 4096;
        while (nc < b->len + n + 1) nc *= 2;
        char *np = realloc(b->p, nc);
        if (!np) {
            b->oom = 1;
            return NULL;
        }
        b->p = np, b->cap = nc;
    }
    return b->p + b->len;
}

static void sb_puts(sbuf *b, const char *s)
{
    size_t n = strlen(s);
    char *o = sb_room(b, n);
    if (!o) return;
    memcpy(o, s, n);
    b->len += n;
}

/* |r| with k decimals (r an integer in a double, |r| < 2^53). */
static char *put_scaled(char *o, double r, int k)
{
    char tmp[32];
    int n = 0;
    if (r < 0) *o++ = '-', r = -r;
    uint64_t u = (uint64_t)r;
    do {
        tmp[n++] = (char)('0' + u % 10);
        u /= 10;
    } while (u);
    while (n <= k) tmp[n++] = '0';
    for (int i = n - 1; i >= 0; i--) {
        *o++ = tmp[i];
        if (i == k && k > 0) *o++ = '.';
    }
    return o;
}

/* Appends v: decimals < 0 exact (shortest up to 9 places, else 17 digits). */
static void sb_num(sbuf *b, double v, int decimals)
{
    char *o = sb_room(b, 40);
    if (!o) return;
    char *s = o;
    if (decimals >= 0) {
        double sc = v * p10[decimals > 22 ? 22 : decimals];
        if (fabs(sc) < 9e15) {
            double r = nearbyint(sc);
            if (r == 0) r = 0; /* no "-0.000" */
            o = put_scaled(o, r, decimals);
            b->len += (size_t)(o - s);
            return;
        }
    } else {
        if (v == 0) {
            if (signbit(v)) *o++ = '-';
            *o++ = '0';
            b->len += (size_t)(o - s);
            return;
        }
        for (int k = 0; k <= 9; k++) {
            double sc = v * p10[k];
            if (fabs(sc) >= 9e15) break;
            double r = nearbyint(sc);
            if (r / p10[k] == v) {
                o = put_scaled(o, r, k);
                b->len += (size_t)(o - s);
                return;
            }
        }
    }
    if (!b->cloc) {
        b->cloc = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
        if (b->cloc) b->oldloc = uselocale(b->cloc);
    }
    int n = snprintf(o, 40, "%.17g", v);
    b->len += (size_t)(n > 0 && n < 40 ? n : 0);
}

static void sb_tabs(sbuf *b, int n)
{
    char *o = sb_room(b, (size_t)n);
    if (!o) return;
    memset(o, '\t', (size_t)n);
    b->len += (size_t)n;
}

char *rv_clip_write(const rv_clip *c, int decimals, size_t *len, rv_error *err)
{
    if (!c) {
        rv_seterr(err, RV_EINVAL, "rv_clip_write: no clip");
        return NULL;
    }
    if (decimals > 15) decimals = 15;
    sbuf b = {0};
    int *depth = malloc((size_t)c->nnodes * sizeof *depth);
    if (!depth) {
        rv_seterr(err, RV_ENOMEM, "out of memory writing BVH");
        return NULL;
    }
    sb_puts(&b, "HIERARCHY\n");
    int open = 0; /* braces open */
    for (int i = 0; i < c->nnodes; i++) {
        const rv_node *n = &c->nodes[i];
        depth[i] = n->parent < 0 ? 0 : depth[n->parent] + 1;
        while (open > depth[i]) sb_tabs(&b, --open), sb_puts(&b, "}\n");
        sb_tabs(&b, depth[i]);
        if (n->parent < 0)
            sb_puts(&b, "ROOT "), sb_puts(&b, n->name);
        else if (n->name)
            sb_puts(&b, "JOINT "), sb_puts(&b, n->name);
        else
            sb_puts(&b, "End Site");
        sb_puts(&b, "\n");
        sb_tabs(&b, depth[i]), sb_puts(&b, "{\n");
        open = depth[i] + 1;
        sb_tabs(&b, open), sb_puts(&b, "OFFSET");
        for (int k = 0; k < 3; k++) sb_puts(&b, " "), sb_num(&b, n->offset[k], -1);
        sb_puts(&b, "\n");
        if (n->name) {
            char cnt[16];
            snprintf(cnt, sizeof cnt, "%d", n->nchan);
            sb_tabs(&b, open), sb_puts(&b, "CHANNELS "), sb_puts(&b, cnt);
            for (int k = 0; k < n->nchan; k++) sb_puts(&b, " "), sb_puts(&b, chan_name[n->chan[k]]);
            sb_puts(&b, "\n");
        }
    }
    while (open > 0) sb_tabs(&b, --open), sb_puts(&b, "}\n");
    free(depth);
    char head[64];
    snprintf(head, sizeof head, "MOTION\nFrames: %d\nFrame Time: ", c->nframes);
    sb_puts(&b, head);
    sb_num(&b, c->frame_time, -1);
    sb_puts(&b, "\n");
    for (int f = 0; f < c->nframes; f++) {
        const double *row = c->data + (size_t)f * (size_t)c->nchan;
        for (int k = 0; k < c->nchan; k++) {
            if (k) sb_puts(&b, " ");
            sb_num(&b, row[k], decimals);
        }
        sb_puts(&b, "\n");
    }
    if (b.cloc) {
        uselocale(b.oldloc);
        freelocale(b.cloc);
    }
    if (b.oom) {
        free(b.p);
        rv_seterr(err, RV_ENOMEM, "out of memory writing BVH");
        return NULL;
    }
    b.p[b.len] = '\0';
    if (len) *len = b.len;
    return b.p;
}

int rv_clip_save(const rv_clip *c, const char *path, int decimals, rv_error *err)
{
    if (!path) return rv_seterr(err, RV_EINVAL, "rv_clip_save: no path");
    size_t len;
    char *text = rv_clip_write(c, decimals, &len, err);
    if (!text) return err ? err->code : RV_ENOMEM;
    char *tmp;
    FILE *fp = rv_atomic_begin(path, &tmp, err);
    if (!fp) {
        free(text);
        return err ? err->code : RV_EIO;
    }
    int ok = fwrite(text, 1, len, fp) == len;
    free(text);
    return rv_atomic_end(fp, tmp, path, ok, err);
}
