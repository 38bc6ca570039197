/*
 * util.c - errors, the clock and machine facts shared by the core.
 */
#include "rv_internal.h"

#include <stdarg.h>
#include <stdio.h>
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
