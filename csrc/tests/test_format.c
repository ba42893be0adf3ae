/* test_format.c -- dr_format_fixed against printf's "%.*f" and its own size helper. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynrough.h"

/* Format one value alone; compare with printf (which rounds correctly) */
static void check_one(double v, int d)
{
    char buf[DR_FORMAT_FIELD_MAX + 2], ref[DR_FORMAT_FIELD_MAX + 2];
    size_t written = 0, rows = 0, bytes = 0;
    CHECK_STATUS(dr_format_fixed(&v, 1, 1, &d, ',', buf, sizeof buf, &written, &rows), DR_OK);
    CHECK_STATUS(dr_format_fixed_size(&v, 1, 1, &d, &bytes), DR_OK);
    CHECK(rows == 1 && written == bytes && buf[written - 1] == '\n');
    buf[written - 1] = '\0';
    snprintf(ref, sizeof ref, "%.*f", d, v);
    /* no minus sign on a value that rounds to zero ("-0.000" in printf) */
    const char *r = ref;
    if (ref[0] == '-' && strspn(ref + 1, "0.") == strlen(ref + 1))
        r = ref + 1;
    if (strcmp(buf, r) != 0) {
        /* allowed only at a half-integer tie of |v| 10^d, see dynrough.h */
        double a = fabs(v) * pow(10.0, d), frac = a - floor(a);
        CHECK(fabs(frac - 0.5) < 1e-15 * a + 1e-300);
        if (fabs(frac - 0.5) >= 1e-15 * a + 1e-300)
            fprintf(stderr, "  %.17g with %d decimals: got %s, printf %s\n", v, d, buf, ref);
    } else {
        CHECK(1);
    }
}

int main(void)
{
    /* fixed cases */
    check_one(0.0, 3);
    check_one(-0.0, 3);
    check_one(-0.0004, 3);   /* rounds to zero: no sign */
    check_one(-0.0006, 3);
    check_one(1234.5678, 2);
    check_one(0.125, 0);
    check_one(-7.0, 0);
    check_one(1e15, 0);
    check_one(4.5e15, 1);    /* above 2^52 / 10: the snprintf path */
    check_one(-1.7976931348623157e308, 17);
    check_one(5e-324, 17);
    check_one(478.25, 2);
    check_one(0.1 + 0.2, 17);

    /* pseudo-random values over magnitudes 1e-8 .. 1e16 and every decimal count */
    unsigned long long s = 88172645463325252ULL;
    for (int k = 0; k < 200000; k++) {
        s ^= s << 13; s ^= s >> 7; s ^= s << 17;
        double u = (double)(s >> 11) / 9007199254740992.0;      /* [0, 1) */
        double mag = pow(10.0, -8.0 + 24.0 * u);
        double v = ((s & 1) ? -1.0 : 1.0) * mag * (0.5 + u);
        check_one(v, (int)(s % 18));
    }

    /* a table: column-major input, row-major text, separators, sizes */
    double t[6] = {0.0, 0.25, 0.5, /* column 0 */ -1.5, 2.25, 1e-9 /* column 1 */};
    int dec[2] = {2, 3};
    char buf[256];
    size_t written, rows, bytes;
    CHECK_STATUS(dr_format_fixed_size(t, 2, 3, dec, &bytes), DR_OK);
    CHECK_STATUS(dr_format_fixed(t, 2, 3, dec, ';', buf, sizeof buf, &written, &rows), DR_OK);
    CHECK(rows == 3 && written == bytes);
    CHECK(written == strlen("0.00;-1.500\n0.25;2.250\n0.50;0.000\n") &&
          memcmp(buf, "0.00;-1.500\n0.25;2.250\n0.50;0.000\n", written) == 0);

    /* a buffer that holds one and a half rows: one complete row, then resume */
    CHECK_STATUS(dr_format_fixed(t, 2, 3, dec, ',', buf, 18, &written, &rows), DR_OK);
    CHECK(rows == 1 && written == 12 && memcmp(buf, "0.00,-1.500\n", 12) == 0);
    CHECK_STATUS(dr_format_fixed(t, 2, 3, dec, ',', buf, 5, &written, &rows), DR_ERR_SIZE);
    CHECK(rows == 0 && written == 0);

    /* refusals */
    int bad[2] = {2, 18};
    CHECK_STATUS(dr_format_fixed(t, 2, 3, bad, ',', buf, sizeof buf, &written, &rows), DR_ERR_ARG);
    CHECK_STATUS(dr_format_fixed_size(t, 2, 3, bad, &bytes), DR_ERR_ARG);
    CHECK_STATUS(dr_format_fixed(t, 0, 3, dec, ',', buf, sizeof buf, &written, &rows), DR_ERR_SIZE);
    CHECK_STATUS(dr_format_fixed(t, 2, 3, dec, '-', buf, sizeof buf, &written, &rows), DR_ERR_ARG);
    CHECK_STATUS(dr_format_fixed(t, 2, 3, dec, '7', buf, sizeof buf, &written, &rows), DR_ERR_ARG);
    double nf[4] = {NAN, 1.0, 2.0, 3.0};
    int d1[2] = {1, 1};
    CHECK_STATUS(dr_format_fixed(nf, 2, 2, d1, ',', buf, sizeof buf, &written, &rows),
                 DR_ERR_NONFINITE);
    CHECK(rows == 0 && written == 0);
    double nf2[4] = {1.0, 2.0, 3.0, INFINITY};
    CHECK_STATUS(dr_format_fixed(nf2, 2, 2, d1, ',', buf, sizeof buf, &written, &rows),
                 DR_ERR_NONFINITE);
    CHECK(rows == 1 && written == 8 && memcmp(buf, "1.0,3.0\n", 8) == 0);
    CHECK_STATUS(dr_format_fixed_size(nf2, 2, 2, d1, &bytes), DR_ERR_NONFINITE);
    /* zero rows */
    CHECK_STATUS(dr_format_fixed_size(t, 2, 0, dec, &bytes), DR_OK);
    CHECK(bytes == 0);
    return check_report("test_format");
}
