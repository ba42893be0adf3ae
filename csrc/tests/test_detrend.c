/* test_detrend.c -- dr_detrend against closed forms. */
#include "check.h"
#include "dynrough.h"

int main(void)
{
    enum { N = 101 };
    double z[N], out[N];
    /* a line plus a zero-mean, zero-slope residual (a symmetric parabola minus its mean
     * has zero slope on a symmetric grid): linear detrend leaves exactly that residual */
    double c = 0.5 * (N - 1), pmean = 0.0;
    for (int i = 0; i < N; i++)
        pmean += (i - c) * (i - c) / N;
    for (int i = 0; i < N; i++)
        z[i] = 3.0 + 0.25 * i + ((i - c) * (i - c) - pmean) * 1e-3;
    CHECK_STATUS(dr_detrend(z, N, DR_DETREND_LINEAR, out), DR_OK);
    for (int i = 0; i < N; i++)
        CHECK_CLOSE(out[i], ((i - c) * (i - c) - pmean) * 1e-3, 1e-12, 1e-3);
    CHECK_STATUS(dr_detrend(z, N, DR_DETREND_CONSTANT, out), DR_OK);
    double s = 0.0;
    for (int i = 0; i < N; i++)
        s += out[i];
    CHECK_CLOSE(s, 0.0, 1e-12, 1.0);
    CHECK_STATUS(dr_detrend(z, N, DR_DETREND_NONE, out), DR_OK);
    CHECK(out[7] == z[7]);
    /* in place */
    CHECK_STATUS(dr_detrend(z, N, DR_DETREND_CONSTANT, z), DR_OK);
    CHECK_STATUS(dr_detrend(z, 1, DR_DETREND_LINEAR, out), DR_ERR_SIZE);
    CHECK_STATUS(dr_detrend(z, 0, DR_DETREND_CONSTANT, out), DR_ERR_SIZE);
    CHECK_STATUS(dr_detrend(z, N, 7, out), DR_ERR_ARG);
    /* finite elevations at the edge of the double range: the sum of the mean overflows */
    for (int i = 0; i < N; i++)
        z[i] = 1.5e308;
    CHECK_STATUS(dr_detrend(z, N, DR_DETREND_CONSTANT, out), DR_ERR_RANGE);
    CHECK_STATUS(dr_detrend(z, N, DR_DETREND_LINEAR, out), DR_ERR_RANGE);
    CHECK_STATUS(dr_detrend(z, N, DR_DETREND_NONE, out), DR_OK);
    return check_report("test_detrend");
}
