/*
 * png.c - a minimal PNG writer (8-bit RGB or RGBA, one IDAT chunk, filter
 * type 0 per row) with zlib, for value-function heatmaps.  The file is
 * written next to its destination under a temporary name and renamed, so a
 * failure never leaves a half-written picture behind.
 */
#include "rv_internal.h"

#include <stdio.h>
#include <string.h>
#include <zlib.h>

static void be32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24), p[1] = (uint8_t)(v >> 16), p[2] = (uint8_t)(v >> 8),
    p[3] = (uint8_t)v;
}

/* Writes one chunk: length, type, data, CRC over type and data. */
static int chunk(FILE *f, const char *type, const uint8_t *data, uint32_t len)
{
    uint8_t head[8], tail[4];
    be32(head, len);
    memcpy(head + 4, type, 4);
    uLong crc = crc32(0L, Z_NULL, 0);
    crc = crc32(crc, head + 4, 4);
    if (len) crc = crc32(crc, data, len);
    be32(tail, (uint32_t)crc);
    if (fwrite(head, 1, 8, f) != 8) return 0;
    if (len && fwrite(data, 1, len, f) != len) return 0;
    return fwrite(tail, 1, 4, f) == 4;
}

int rv_png_write(const char *path, int width, int height, int channels, const uint8_t *pixels,
                 rv_error *err)
{
    if (!path || !*path) return rv_seterr(err, RV_EINVAL, "png: no path given");
    if (width < 1 || height < 1 || width > 65536 || height > 65536)
        return rv_seterr(err, RV_EINVAL, "png: size %d x %d must be within 1..65536", width,
                         height);
    if (channels != 3 && channels != 4)
        return rv_seterr(err, RV_EINVAL, "png: channels must be 3 (RGB) or 4 (RGBA), got %d",
                         channels);
    size_t row = (size_t)width * (size_t)channels + 1, raw_len = row * (size_t)height;
    uint8_t *raw = malloc(raw_len);
    uLong zcap = compressBound((uLong)raw_len);
    uint8_t *z = raw ? malloc(zcap) : NULL;
    if (!z) {
        free(raw);
        return rv_seterr(err, RV_ENOMEM, "png: out of memory for %d x %d pixels", width, height);
    }
    for (int y = 0; y < height; y++) {
        uint8_t *r = raw + (size_t)y * row;
        r[0] = 0; /* filter: none */
        memcpy(r + 1, pixels + (size_t)y * (row - 1), row - 1);
    }
    uLongf zlen = zcap;
    int zr = compress2(z, &zlen, raw, (uLong)raw_len, 6);
    free(raw);
    if (zr != Z_OK || zlen > 0x7fffffffUL) {
        free(z);
        return rv_seterr(err, RV_ENOMEM, "png: zlib failed to compress (%d)", zr);
    }

    char *tmp;
    FILE *f = rv_atomic_begin(path, &tmp, err);
    if (!f) {
        free(z);
        return err ? err->code : RV_EIO;
    }
    static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    uint8_t ihdr[13];
    be32(ihdr, (uint32_t)width);
    be32(ihdr + 4, (uint32_t)height);
    ihdr[8] = 8;                        /* bit depth */
    ihdr[9] = channels == 3 ? 2 : 6;    /* colour type: truecolour (+alpha) */
    ihdr[10] = ihdr[11] = ihdr[12] = 0; /* deflate, adaptive filters, no interlace */
    int ok = fwrite(sig, 1, 8, f) == 8 && chunk(f, "IHDR", ihdr, 13) &&
             chunk(f, "IDAT", z, (uint32_t)zlen) && chunk(f, "IEND", NULL, 0);
    free(z);
    return rv_atomic_end(f, tmp, path, ok, err);
}
