/* format.c -- fixed-decimal text tables (CSV time series of millions of rows).
 *
 * A value v with d decimals is written as round(|v| 10^d) split into its integer
 * and decimal digits, computed in integers when |v| 10^d < 2^52 (every value a
 * profile or a load takes), else by snprintf("%.*f").  Rounding is half away
 * from zero on the double |v| 10^d; it can differ from printf's correctly rounded
 * decimal only when |v| 10^d lies within its own rounding error (relative 1.1e-16)
 * of a half-integer.  A value that rounds to zero is written without a sign. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "dynrough.h"
#include "internal.h"

#define INT_PATH_MAX 4503599627370496.0 /* 2^52: |v| 10^d + 0.5 is exact below it */

/* Number of decimal digits of k (k >= 0; 0 has one digit). */
static int ndigits(uint64_t k)
{
    int n = 1;
    while (k >= 10) {
        k /= 10;
        n++;
    }
    return n;
}

/* Write one field at out (room for DR_FORMAT_FIELD_MAX bytes); return its length. */
static size_t field(double v, int d, char *out)
{
    double a = fabs(v) * dr_pow10[d];
    if (a < INT_PATH_MAX) {
        uint64_t k = (uint64_t)(a + 0.5);
        uint64_t ip = k / dr_upow10[d], fp = k % dr_upow10[d];
        char *p = out;
        if (v < 0.0 && k != 0)
            *p++ = '-';
        int ni = ndigits(ip);
        for (int i = ni - 1; i >= 0; i--) {
            p[i] = (char)('0' + ip % 10);
            ip /= 10;
        }
        p += ni;
        if (d > 0) {
            *p++ = '.';
            for (int i = d - 1; i >= 0; i--) {
                p[i] = (char)('0' + fp % 10);
                fp /= 10;
            }
            p += d;
        }
        return (size_t)(p - out);
    }
    int len = snprintf(out, DR_FORMAT_FIELD_MAX, "%.*f", d, v);
    return len > 0 ? (size_t)len : 0;
}

/* Length of one field without writing it. */
static size_t field_length(double v, int d)
{
    double a = fabs(v) * dr_pow10[d];
    if (a < INT_PATH_MAX) {
        uint64_t k = (uint64_t)(a + 0.5);
        return (size_t)((v < 0.0 && k != 0) + ndigits(k / dr_upow10[d]) + (d > 0 ? d + 1 : 0));
    }
    char tmp[DR_FORMAT_FIELD_MAX];
    int len = snprintf(tmp, sizeof tmp, "%.*f", d, v);
    return len > 0 ? (size_t)len : 0;
}

static int check_args(size_t ncol, const int *decimals)
{
    if (ncol < 1)
        return DR_ERR_SIZE;
    for (size_t j = 0; j < ncol; j++)
        if (decimals[j] < 0 || decimals[j] > DR_FORMAT_DECIMALS_MAX)
            return DR_ERR_ARG;
    return DR_OK;
}

int dr_format_fixed_size(const double *cols, size_t ncol, size_t n, const int *decimals,
                         size_t *bytes)
{
    int st = check_args(ncol, decimals);
    if (st != DR_OK)
        return st;
    size_t total = 0;
    for (size_t i = 0; i < n; i++) {
        if ((i & 0xFFFF) == 0 && DR_INTERRUPTED())
            return DR_ERR_INTERRUPTED;
        for (size_t j = 0; j < ncol; j++) {
            double v = cols[j * n + i];
            if (!isfinite(v))
                return DR_ERR_NONFINITE;
            total += field_length(v, decimals[j]) + 1; /* separator or newline */
        }
    }
    *bytes = total;
    return DR_OK;
}

int dr_format_fixed(const double *cols, size_t ncol, size_t n, const int *decimals,
                    char sep, char *buf, size_t cap, size_t *written, size_t *rows)
{
    *written = 0;
    *rows = 0;
    int st = check_args(ncol, decimals);
    if (st != DR_OK)
        return st;
    if (sep == '\n' || sep == '\0' || sep == '-' || sep == '.' || (sep >= '0' && sep <= '9'))
        return DR_ERR_ARG;
    size_t used = 0;
    char tmp[DR_FORMAT_FIELD_MAX];
    for (size_t i = 0; i < n; i++) {
        if ((i & 0xFFFF) == 0 && DR_INTERRUPTED())
            return DR_ERR_INTERRUPTED;
        size_t start = used;
        for (size_t j = 0; j < ncol; j++) {
            double v = cols[j * n + i];
            if (!isfinite(v)) {
                *written = start;
                return DR_ERR_NONFINITE;
            }
            size_t len = field(v, decimals[j], tmp);
            if (cap - used < len + 1) { /* the row does not fit: stop before it */
                *written = start;
                return i == 0 ? DR_ERR_SIZE : DR_OK;
            }
            memcpy(buf + used, tmp, len);
            used += len;
            buf[used++] = j + 1 < ncol ? sep : '\n';
        }
        *written = used;
        *rows = i + 1;
    }
    return DR_OK;
}
