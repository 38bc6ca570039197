/*
 * modelfile.c - model files: everything needed to use a trained pose game
 * without its script (grid, both action sets with names and deltas, the
 * discount, the transition and builtin reward, the training info, the values
 * and optionally the reward table).
 *
 * Layout (little-endian):
 *   header, 48 bytes: magic "\x89RVM\r\n\x1a\n", u32 version, u32 kind,
 *     u64 payload size, u64 compressed size, u32 CRC-32 of the payload,
 *     u32 CRC-32 of the compressed bytes, 4 reserved bytes (0), u32 CRC-32
 *     of the 44 header bytes before it;
 *   the payload, zlib-compressed (see write_payload for its fields).
 * Saving writes a temporary file beside the target and renames it, so a
 * reader never sees a half-written model.  Loading checks every size against
 * the header and the file before allocating: a truncated, corrupted or
 * foreign file gives an error, never a crash.
 */
#include "rv_pose.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#define MAGIC "\x89RVM\r\n\x1a\n"
#define FORMAT_VERSION 1u
#define KIND_POSE 1u
#define HEADER_SIZE 48
#define MAX_STRING 4096
#define CHUNK 65536

static void put32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++) p[i] = (unsigned char)(v >> (8 * i));
}
static void put64(unsigned char *p, uint64_t v)
{
    for (int i = 0; i < 8; i++) p[i] = (unsigned char)(v >> (8 * i));
}
static uint32_t get32(const unsigned char *p)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; i++) v |= (uint32_t)p[i] << (8 * i);
    return v;
}
static uint64_t get64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int i = 0; i < 8; i++) v |= (uint64_t)p[i] << (8 * i);
    return v;
}

/* ---------------------------------------------------------------- writing */

typedef struct zw {
    FILE *f;
    z_stream z;
    unsigned char out[CHUNK];
    uLong crc, ccrc; /* of the payload, of the compressed bytes */
    uint64_t raw, comp;
    int failed;
} zw;

static void zw_flush(zw *w, int flush)
{
    int rc;
    do {
        w->z.next_out = w->out;
        w->z.avail_out = CHUNK;
        rc = deflate(&w->z, flush);
        if (rc == Z_STREAM_ERROR) {
            w->failed = 1;
            return;
        }
        size_t n = CHUNK - w->z.avail_out;
        if (n && fwrite(w->out, 1, n, w->f) != n) {
            w->failed = 1;
            return;
        }
        w->ccrc = crc32(w->ccrc, w->out, (uInt)n);
        w->comp += n;
    } while (w->z.avail_out == 0 || (flush == Z_FINISH && rc != Z_STREAM_END));
}

static void zw_bytes(zw *w, const void *p, size_t n)
{
    if (w->failed) return;
    const unsigned char *b = p;
    while (n > 0 && !w->failed) {
        uInt k = n > (1u << 30) ? (1u << 30) : (uInt)n;
        w->crc = crc32(w->crc, b, k);
        w->raw += k;
        w->z.next_in = (Bytef *)b;
        w->z.avail_in = k;
        while (w->z.avail_in > 0 && !w->failed) zw_flush(w, Z_NO_FLUSH);
        b += k, n -= k;
    }
}

static void zw_u32(zw *w, uint32_t v)
{
    unsigned char b[4];
    put32(b, v);
    zw_bytes(w, b, 4);
}
static void zw_u64(zw *w, uint64_t v)
{
    unsigned char b[8];
    put64(b, v);
    zw_bytes(w, b, 8);
}
static void zw_f64(zw *w, double d)
{
    uint64_t v;
    memcpy(&v, &d, 8);
    zw_u64(w, v);
}
static void zw_str(zw *w, const char *s)
{
    size_t n = strlen(s);
    if (n > MAX_STRING) n = MAX_STRING;
    zw_u32(w, (uint32_t)n);
    zw_bytes(w, s, n);
}
static void zw_f64s(zw *w, const double *d, size_t n)
{
    unsigned char buf[8 * 1024];
    while (n > 0) {
        size_t k = n > 1024 ? 1024 : n;
        for (size_t i = 0; i < k; i++) {
            uint64_t v;
            memcpy(&v, &d[i], 8);
            put64(buf + 8 * i, v);
        }
        zw_bytes(w, buf, 8 * k);
        d += k, n -= k;
    }
}

static void write_set(zw *w, const rv_actionset_def *s)
{
    zw_str(w, s->name);
    zw_u32(w, (uint32_t)s->n);
    zw_f64(w, s->duration);
    for (int i = 0; i < s->n; i++) {
        zw_str(w, s->names[i]);
        zw_f64(w, s->moves[i].dx);
        zw_f64(w, s->moves[i].dy);
        zw_f64(w, s->moves[i].dth);
    }
}

static void write_info(zw *w, const rv_train_info *i)
{
    zw_u32(w, (uint32_t)i->sweeps);
    zw_u32(w, (uint32_t)i->eval_sweeps);
    zw_u32(w, (uint32_t)i->fallbacks);
    zw_u32(w, (uint32_t)i->converged);
    zw_f64(w, i->residual);
    zw_f64(w, i->tolerance);
    zw_f64(w, i->train_seconds);
    zw_f64(w, i->compile_seconds);
    zw_f64(w, i->setup_seconds);
    zw_f64(w, i->lp_seconds);
    zw_f64(w, i->eval_seconds);
    zw_u32(w, (uint32_t)i->threads);
    zw_u32(w, (uint32_t)i->solver);
    zw_u32(w, (uint32_t)i->scheme);
    zw_u32(w, (uint32_t)i->gauss_seidel);
    zw_u64(w, (uint64_t)i->lp.solves);
    zw_u64(w, (uint64_t)i->lp.pure);
    zw_u64(w, (uint64_t)i->lp.support);
    zw_u64(w, (uint64_t)i->lp.simplex);
    zw_u64(w, (uint64_t)i->lp.glpk);
    zw_u64(w, (uint64_t)i->lp.exact);
}

static void write_payload(zw *w, const rv_model *m, int with_rewards)
{
    const rv_posegame *g = m->game;
    const rv_posegame_def *d = &g->def;
    zw_str(w, d->name);
    zw_f64(w, d->grid.radius);
    zw_u32(w, (uint32_t)d->grid.nx);
    zw_u32(w, (uint32_t)d->grid.ny);
    zw_u32(w, (uint32_t)d->grid.ntheta);
    zw_f64(w, d->discount);
    zw_u32(w, (uint32_t)d->transition);
    zw_u32(w, (uint32_t)d->builtin);
    zw_f64(w, d->builtin_param);
    write_set(w, &d->a);
    write_set(w, &d->b);
    write_info(w, &m->info);
    zw_u64(w, (uint64_t)g->ns);
    zw_f64s(w, m->V, (size_t)g->ns);
    zw_u32(w, with_rewards ? 1u : 0u);
    if (with_rewards) zw_f64s(w, g->R, (size_t)g->ns * (size_t)d->a.n * (size_t)d->b.n);
}

int rv_model_save(const rv_model *m, const char *path, int with_rewards, rv_error *err)
{
    if (!path || !*path) return rv_seterr(err, RV_EINVAL, "no file name given");
    if (with_rewards && !m->game->R)
        return rv_seterr(err, RV_EINVAL, "model has no reward table to save");
    zw w;
    memset(&w, 0, sizeof w);
    char *tmp;
    if (!(w.f = rv_atomic_begin(path, &tmp, err))) return err ? err->code : RV_EIO;
    unsigned char hdr[HEADER_SIZE] = {0};
    if (fwrite(hdr, 1, HEADER_SIZE, w.f) != HEADER_SIZE) w.failed = 1;
    if (deflateInit(&w.z, 6) != Z_OK) {
        rv_atomic_end(w.f, tmp, path, 0, NULL);
        return rv_seterr(err, RV_ENOMEM, "cannot start zlib compression");
    }
    w.crc = w.ccrc = crc32(0L, Z_NULL, 0);
    write_payload(&w, m, with_rewards);
    if (!w.failed) {
        w.z.next_in = Z_NULL;
        w.z.avail_in = 0;
        zw_flush(&w, Z_FINISH);
    }
    deflateEnd(&w.z);
    memcpy(hdr, MAGIC, 8);
    put32(hdr + 8, FORMAT_VERSION);
    put32(hdr + 12, KIND_POSE);
    put64(hdr + 16, w.raw);
    put64(hdr + 24, w.comp);
    put32(hdr + 32, (uint32_t)w.crc);
    put32(hdr + 36, (uint32_t)w.ccrc);
    put32(hdr + 44, (uint32_t)crc32(crc32(0L, Z_NULL, 0), hdr, 44));
    int ok = !w.failed && fseek(w.f, 0, SEEK_SET) == 0 &&
             fwrite(hdr, 1, HEADER_SIZE, w.f) == HEADER_SIZE;
    return rv_atomic_end(w.f, tmp, path, ok, err);
}

/* ---------------------------------------------------------------- reading */

typedef struct zr {
    FILE *f;
    z_stream z;
    unsigned char in[CHUNK];
    uint64_t comp_left; /* compressed bytes not yet read from the file */
    uLong crc, ccrc;
    uint64_t raw;
    int ended, bad;
    const char *path;
    rv_error *err;
} zr;

static int zr_fail(zr *r, int code, const char *what)
{
    if (!r->bad) rv_seterr(r->err, code, "'%s' is not a valid model file: %s", r->path, what);
    r->bad = 1;
    return 0;
}

static int zr_bytes(zr *r, void *p, size_t n)
{
    if (r->bad) return 0;
    unsigned char *out = p;
    while (n > 0) {
        if (r->ended) return zr_fail(r, RV_EFORMAT, "the payload ends early");
        uInt k = n > (1u << 30) ? (1u << 30) : (uInt)n;
        r->z.next_out = out;
        r->z.avail_out = k;
        while (r->z.avail_out > 0 && !r->ended) {
            if (r->z.avail_in == 0) {
                size_t want = r->comp_left < CHUNK ? (size_t)r->comp_left : CHUNK;
                if (want == 0) return zr_fail(r, RV_EFORMAT, "the file is truncated");
                size_t got = fread(r->in, 1, want, r->f);
                if (got != want) return zr_fail(r, RV_EFORMAT, "the file is truncated");
                r->ccrc = crc32(r->ccrc, r->in, (uInt)got);
                r->comp_left -= got;
                r->z.next_in = r->in;
                r->z.avail_in = (uInt)got;
            }
            int rc = inflate(&r->z, Z_NO_FLUSH);
            if (rc == Z_STREAM_END)
                r->ended = 1;
            else if (rc == Z_MEM_ERROR)
                return zr_fail(r, RV_ENOMEM, "out of memory while decompressing");
            else if (rc != Z_OK)
                return zr_fail(r, RV_EFORMAT, "the compressed data is corrupted");
        }
        size_t got = k - r->z.avail_out;
        r->crc = crc32(r->crc, out, (uInt)got);
        r->raw += got;
        if (got < k) return zr_fail(r, RV_EFORMAT, "the payload ends early");
        out += k, n -= k;
    }
    return 1;
}

static uint32_t zr_u32(zr *r)
{
    unsigned char b[4] = {0};
    zr_bytes(r, b, 4);
    return get32(b);
}
static uint64_t zr_u64(zr *r)
{
    unsigned char b[8] = {0};
    zr_bytes(r, b, 8);
    return get64(b);
}
static double zr_f64(zr *r)
{
    uint64_t v = zr_u64(r);
    double d;
    memcpy(&d, &v, 8);
    return d;
}
static char *zr_str(zr *r)
{
    uint32_t n = zr_u32(r);
    if (r->bad) return NULL;
    if (n > MAX_STRING) return zr_fail(r, RV_EFORMAT, "a name is too long"), NULL;
    char *s = malloc(n + 1);
    if (!s) return zr_fail(r, RV_ENOMEM, "out of memory"), NULL;
    if (!zr_bytes(r, s, n)) {
        free(s);
        return NULL;
    }
    s[n] = 0;
    return s;
}
static void zr_f64s(zr *r, double *d, size_t n)
{
    unsigned char buf[8 * 1024];
    while (n > 0 && !r->bad) {
        size_t k = n > 1024 ? 1024 : n;
        if (!zr_bytes(r, buf, 8 * k)) return;
        for (size_t i = 0; i < k; i++) {
            uint64_t v = get64(buf + 8 * i);
            memcpy(&d[i], &v, 8);
        }
        d += k, n -= k;
    }
}

typedef struct set_buf {
    char *name;
    int n;
    double duration;
    char *names[64];
    rv_move moves[64];
} set_buf;

static void free_set(set_buf *s)
{
    free(s->name);
    for (int i = 0; i < s->n; i++) free(s->names[i]);
}

static int read_set(zr *r, set_buf *s)
{
    memset(s, 0, sizeof *s);
    s->name = zr_str(r);
    uint32_t n = zr_u32(r);
    if (r->bad) return 0;
    if (n < 1 || n > 64) return zr_fail(r, RV_EFORMAT, "an action set has a bad size");
    s->duration = zr_f64(r);
    for (uint32_t i = 0; i < n && !r->bad; i++) {
        s->names[i] = zr_str(r);
        s->n = (int)i + (s->names[i] ? 1 : 0);
        s->moves[i].dx = zr_f64(r);
        s->moves[i].dy = zr_f64(r);
        s->moves[i].dth = zr_f64(r);
    }
    return !r->bad;
}

static void read_info(zr *r, rv_train_info *i)
{
    i->sweeps = (int)zr_u32(r);
    i->eval_sweeps = (int)zr_u32(r);
    i->fallbacks = (int)zr_u32(r);
    i->converged = (int)zr_u32(r);
    i->residual = zr_f64(r);
    i->tolerance = zr_f64(r);
    i->train_seconds = zr_f64(r);
    i->compile_seconds = zr_f64(r);
    i->setup_seconds = zr_f64(r);
    i->lp_seconds = zr_f64(r);
    i->eval_seconds = zr_f64(r);
    i->threads = (int)zr_u32(r);
    i->solver = (rv_solver)zr_u32(r);
    i->scheme = (rv_scheme)zr_u32(r);
    i->gauss_seidel = (int)zr_u32(r);
    i->lp.solves = (long)zr_u64(r);
    i->lp.pure = (long)zr_u64(r);
    i->lp.support = (long)zr_u64(r);
    i->lp.simplex = (long)zr_u64(r);
    i->lp.glpk = (long)zr_u64(r);
    i->lp.exact = (long)zr_u64(r);
}

rv_model *rv_model_load(const char *path, rv_error *err)
{
    if (!path || !*path) {
        rv_seterr(err, RV_EINVAL, "no file name given");
        return NULL;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        rv_seterr(err, RV_EIO, "cannot open '%s': %s", path, strerror(errno));
        return NULL;
    }
    rv_model *m = NULL;
    rv_posegame *g = NULL;
    set_buf sa, sb;
    memset(&sa, 0, sizeof sa), memset(&sb, 0, sizeof sb);
    char *name = NULL;
    zr r;
    memset(&r, 0, sizeof r);
    r.f = f, r.path = path, r.err = err;
    int zinit = 0;

    unsigned char hdr[HEADER_SIZE];
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        rv_seterr(err, RV_EIO, "cannot read '%s': not a regular file", path);
        goto fail;
    }
    if (fread(hdr, 1, HEADER_SIZE, f) != HEADER_SIZE || memcmp(hdr, MAGIC, 8) != 0) {
        rv_seterr(err, RV_EFORMAT, "'%s' is not a rivals model file", path);
        goto fail;
    }
    if (get32(hdr + 44) != (uint32_t)crc32(crc32(0L, Z_NULL, 0), hdr, 44) || get32(hdr + 40)) {
        rv_seterr(err, RV_EFORMAT, "'%s' is not a valid model file: its header is corrupted", path);
        goto fail;
    }
    uint32_t version = get32(hdr + 8), kind = get32(hdr + 12);
    if (version != FORMAT_VERSION) {
        rv_seterr(err, RV_EFORMAT,
                  "'%s' has model format version %u; this library reads version %u", path, version,
                  FORMAT_VERSION);
        goto fail;
    }
    if (kind != KIND_POSE) {
        rv_seterr(err, RV_EFORMAT, "'%s' holds a model of unknown kind %u", path, kind);
        goto fail;
    }
    uint64_t raw = get64(hdr + 16), comp = get64(hdr + 24);
    uint32_t crc = get32(hdr + 32), ccrc = get32(hdr + 36);
    if (comp != (uint64_t)st.st_size - HEADER_SIZE) {
        rv_seterr(err, RV_EFORMAT, "'%s' is not a valid model file: it is %s (%llu of %llu bytes)",
                  path, comp > (uint64_t)st.st_size - HEADER_SIZE ? "truncated" : "too long",
                  (unsigned long long)((uint64_t)st.st_size - HEADER_SIZE),
                  (unsigned long long)comp);
        goto fail;
    }
    r.comp_left = comp;
    if (inflateInit(&r.z) != Z_OK) {
        rv_seterr(err, RV_ENOMEM, "cannot start zlib decompression");
        goto fail;
    }
    zinit = 1;
    r.crc = r.ccrc = crc32(0L, Z_NULL, 0);

    rv_posegame_def d;
    memset(&d, 0, sizeof d);
    name = zr_str(&r);
    d.grid.radius = zr_f64(&r);
    d.grid.nx = (int)zr_u32(&r);
    d.grid.ny = (int)zr_u32(&r);
    d.grid.ntheta = (int)zr_u32(&r);
    d.discount = zr_f64(&r);
    d.transition = (rv_transition_kind)zr_u32(&r);
    d.builtin = (rv_builtin_reward)zr_u32(&r);
    d.builtin_param = zr_f64(&r);
    if (!read_set(&r, &sa) || !read_set(&r, &sb)) goto fail;
    d.name = name;
    d.a.name = sa.name, d.a.n = sa.n, d.a.moves = sa.moves, d.a.duration = sa.duration;
    d.a.names = (const char *const *)sa.names;
    d.b.name = sb.name, d.b.n = sb.n, d.b.moves = sb.moves, d.b.duration = sb.duration;
    d.b.names = (const char *const *)sb.names;
    rv_train_info info;
    memset(&info, 0, sizeof info);
    read_info(&r, &info);
    uint64_t ns = zr_u64(&r);
    if (r.bad) goto fail;
    rv_error e2;
    if (!name || !sa.name || !sb.name || rv_posegame_estimate(&d, &(size_t){0}, &e2) != RV_OK) {
        zr_fail(&r, RV_EFORMAT, "its game description is inconsistent");
        goto fail;
    }
    if (ns != (uint64_t)rv_grid_cells(&d.grid)) {
        zr_fail(&r, RV_EFORMAT, "its value table does not match its grid");
        goto fail;
    }
    /* the payload is what the header says, and zlib cannot expand beyond
     * ~1032:1: refuse to allocate for a size the file cannot hold */
    double nab = (double)d.a.n * d.b.n, need = (double)r.raw + 8.0 * (double)ns + 4;
    if ((double)raw < need || (double)raw > need + 8.0 * (double)ns * nab ||
        (double)raw > 1100.0 * (double)comp + 4096) {
        zr_fail(&r, RV_EFORMAT, "its sizes are inconsistent");
        goto fail;
    }
    g = rv_posegame_alloc(&d, 0, err);
    if (!g) goto fail;
    m = calloc(1, sizeof *m);
    if (!m || !(m->V = calloc(g->vsize, sizeof(double)))) {
        rv_seterr(err, RV_ENOMEM, "out of memory for the model in '%s'", path);
        goto fail;
    }
    zr_f64s(&r, m->V, (size_t)ns);
    uint32_t has_r = zr_u32(&r);
    if (r.bad) goto fail;
    if (has_r > 1) {
        zr_fail(&r, RV_EFORMAT, "its reward flag is corrupted");
        goto fail;
    }
    if (has_r) {
        size_t n = (size_t)ns * (size_t)d.a.n * (size_t)d.b.n;
        if ((double)raw != (double)r.raw + 8.0 * (double)n) {
            zr_fail(&r, RV_EFORMAT, "its sizes are inconsistent");
            goto fail;
        }
        if (!(g->R = malloc(n * sizeof(double)))) {
            rv_seterr(err, RV_ENOMEM, "out of memory for the reward table in '%s'", path);
            goto fail;
        }
        zr_f64s(&r, g->R, n);
        g->compiled = 1;
    }
    if (r.bad) goto fail;
    /* the stream must end exactly here, with the right checksum */
    {
        unsigned char extra;
        if (!r.ended) {
            r.z.next_out = &extra;
            r.z.avail_out = 1;
            if (r.z.avail_in == 0 && r.comp_left > 0) {
                size_t want = r.comp_left < CHUNK ? (size_t)r.comp_left : CHUNK;
                size_t got = fread(r.in, 1, want, f);
                r.ccrc = crc32(r.ccrc, r.in, (uInt)got);
                r.comp_left -= got;
                r.z.next_in = r.in, r.z.avail_in = (uInt)got;
            }
            int rc = inflate(&r.z, Z_NO_FLUSH);
            if (rc != Z_STREAM_END || r.z.avail_out == 0) {
                zr_fail(&r, RV_EFORMAT, "the payload is longer than its description");
                goto fail;
            }
        }
        if (r.raw != raw || r.comp_left != 0 || r.z.avail_in != 0) {
            zr_fail(&r, RV_EFORMAT, "its sizes are inconsistent");
            goto fail;
        }
        if ((uint32_t)r.crc != crc || (uint32_t)r.ccrc != ccrc) {
            zr_fail(&r, RV_EFORMAT, "checksum mismatch (the file is corrupted)");
            goto fail;
        }
    }
    for (long c = 0; c < g->ns; c++)
        if (!isfinite(m->V[c])) {
            zr_fail(&r, RV_EFORMAT, "a value is not finite");
            goto fail;
        }
    rv_posegame_sync(g, m->V);
    m->game = g;
    m->info = info;
    g->compile_seconds = info.compile_seconds;
    inflateEnd(&r.z);
    fclose(f);
    free(name);
    free_set(&sa);
    free_set(&sb);
    return m;
fail:
    if (zinit) inflateEnd(&r.z);
    fclose(f);
    free(name);
    free_set(&sa);
    free_set(&sb);
    if (m) free(m->V);
    free(m);
    rv_posegame_release(g);
    return NULL;
}
