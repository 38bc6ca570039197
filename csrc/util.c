/*
 * util.c - errors, the clock, machine facts and atomic file writes shared
 * by the core.
 */
#include "rv_internal.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

const char *rv_code_name(int code)
{
    switch (code) {
    case RV_OK:
        return "OK";
    case RV_EINVAL:
        return "InvalidInput";
    case RV_ENOMEM:
        return "OutOfMemory";
    case RV_EIO:
        return "IOError";
    case RV_EFORMAT:
        return "BadFile";
    case RV_ESOLVER:
        return "SolverError";
    case RV_ECALLBACK:
        return "CallbackError";
    case RV_ECANCELED:
        return "Canceled";
    default:
        return "UnknownError";
    }
}

int rv_seterr(rv_error *err, int code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        err->code = code;
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return code;
}

double rv_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

size_t rv_physical_memory(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || size <= 0) return 0;
    size_t out;
    return rv_mul_size((size_t)pages, (size_t)size, &out) ? out : SIZE_MAX;
}

int rv_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (n > 256 ? 256 : (int)n);
}

const char *rv_bytes_text(size_t bytes, char *buf, size_t len)
{
    static const char *const unit[] = {"bytes", "KB", "MB", "GB", "TB", "PB", "EB"};
    double v = (double)bytes;
    int u = 0;
    while (v >= 1000.0 && u < 6) v /= 1000.0, u++;
    if (u == 0)
        snprintf(buf, len, "%zu bytes", bytes);
    else
        snprintf(buf, len, "%.1f %s", v, unit[u]);
    return buf;
}

FILE *rv_atomic_begin(const char *path, char **tmp, rv_error *err)
{
    *tmp = NULL;
    if (!path || !*path) {
        rv_seterr(err, RV_EINVAL, "no file name given");
        return NULL;
    }
    size_t n = strlen(path);
    char *t = malloc(n + 12);
    if (!t) {
        rv_seterr(err, RV_ENOMEM, "out of memory");
        return NULL;
    }
    memcpy(t, path, n);
    memcpy(t + n, ".tmp-XXXXXX", 12);
    int fd = mkstemp(t);
    FILE *f = NULL;
    if (fd >= 0) {
        fchmod(fd, 0644); /* mkstemp makes the file private */
        if (!(f = fdopen(fd, "wb"))) {
            int e = errno;
            close(fd);
            unlink(t);
            errno = e;
        }
    }
    if (!f) {
        rv_seterr(err, RV_EIO, "cannot write '%s': %s", path, strerror(errno));
        free(t);
        return NULL;
    }
    *tmp = t;
    return f;
}

int rv_atomic_end(FILE *f, char *tmp, const char *path, int ok, rv_error *err)
{
    int e = ok ? 0 : errno;
    if (ok && (fflush(f) != 0 || fsync(fileno(f)) != 0)) ok = 0, e = errno;
    if (fclose(f) != 0 && ok) ok = 0, e = errno;
    if (ok && rename(tmp, path) != 0) ok = 0, e = errno;
    if (!ok) unlink(tmp);
    free(tmp);
    if (ok) return RV_OK;
    return rv_seterr(err, RV_EIO, "cannot write '%s': %s", path, strerror(e ? e : EIO));
}
