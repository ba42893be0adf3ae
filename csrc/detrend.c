/* detrend.c -- removal of the mean or the least-squares line. */
#include "dynrough.h"
#include "internal.h"

int dr_detrend(const double *z, size_t n, int kind, double *out)
{
    if (n < 1 || (kind == DR_DETREND_LINEAR && n < 2))
        return DR_ERR_SIZE;
    if (kind != DR_DETREND_NONE && kind != DR_DETREND_CONSTANT && kind != DR_DETREND_LINEAR)
        return DR_ERR_ARG;
    double mean = 0.0;
    for (size_t i = 0; i < n; i++)
        mean += z[i];
    mean /= (double)n;
    if (kind == DR_DETREND_NONE) {
        for (size_t i = 0; i < n; i++)
            out[i] = z[i];
        return DR_OK;
    }
    if (kind == DR_DETREND_CONSTANT) {
        for (size_t i = 0; i < n; i++)
            out[i] = z[i] - mean;
        return dr_all_finite(out, n) ? DR_OK : DR_ERR_RANGE;
    }
    /* centred abscissa t_i = i - (n-1)/2: slope = sum t (z - mean) / sum t^2,
     * with sum t^2 = n (n^2 - 1) / 12 in closed form (no cancellation). */
    const double c = 0.5 * (double)(n - 1);
    double stz = 0.0;
    for (size_t i = 0; i < n; i++)
        stz += ((double)i - c) * (z[i] - mean);
    const double dn = (double)n;
    const double slope = stz / (dn * (dn * dn - 1.0) / 12.0);
    for (size_t i = 0; i < n; i++)
        out[i] = z[i] - mean - slope * ((double)i - c);
    return dr_all_finite(out, n) ? DR_OK : DR_ERR_RANGE;   /* |z| near the double range */
}
