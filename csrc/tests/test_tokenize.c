/* test_tokenize.c -- the profile-file tokenizer and formatter: exact values against
 * strtod (glibc's is correctly rounded), record layouts, line numbers, every error
 * kind, and format -> parse bit-identity over random doubles in every unit. */
#include <float.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynrough.h"

static uint64_t rng_state = 0x9e3779b97f4a7c15ULL;
static uint64_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}

static int same(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

static dr_tok_opts csv_opts(int delim, size_t ncols)
{
    dr_tok_opts o;
    memset(&o, 0, sizeof o);
    o.delim = delim;
    o.decimal = '.';
    o.comment = '#';
    o.eol = '\n';
    o.ncols = ncols;
    o.max_line = 1000;
    return o;
}

#define MAXR 64
static double c0[MAXR], c1[MAXR], c2[MAXR];
static int64_t mrec[MAXR], mline[MAXR];

/* parse all of text in one call; returns records, err filled */
static int64_t parse(const dr_tok_opts *o, const char *text, int final, dr_tok_error *err,
                     size_t *consumed, dr_tok_state *s)
{
    double *cols[3] = {c0, c1, c2};
    memset(s, 0, sizeof *s);
    s->line = 1;
    int st = dr_tok_parse(o, s, text, strlen(text), final, cols, 0, MAXR, mrec, mline, MAXR,
                          consumed, err);
    CHECK(st == DR_OK);
    return s->record;
}

/* line of record r from the map */
static int64_t line_of(const dr_tok_state *s, int64_t r)
{
    int64_t k = 0;
    for (int64_t i = 0; i < s->nmap; i++)
        if (mrec[i] <= r)
            k = i;
    return mline[k] + r - mrec[k];
}

static void test_layouts(void)
{
    dr_tok_error err;
    dr_tok_state s;
    size_t used;
    dr_tok_opts o = csv_opts(',', 2);
    /* comments, blank lines, CRLF, trailing comment, quotes, missing markers */
    const char *t = "0,1.5\r\n\n# c\n0.25 , -2e-3 # note\n\"0.5\",\"\"\n0.75,NaN\n1.0,n/a\n1.25,-\n";
    CHECK(parse(&o, t, 1, &err, &used, &s) == 6);
    CHECK(err.kind == DR_TOK_OK && used == strlen(t));
    CHECK(c0[0] == 0.0 && c1[0] == 1.5 && c0[1] == 0.25 && c1[1] == -2e-3 && c0[2] == 0.5);
    CHECK(isnan(c1[2]) && isnan(c1[3]) && isnan(c1[4]) && isnan(c1[5]));
    CHECK(line_of(&s, 0) == 1 && line_of(&s, 1) == 4 && line_of(&s, 2) == 5 &&
          line_of(&s, 5) == 8);
    /* an empty field is missing; a trailing delimiter only when allowed */
    CHECK(parse(&o, "1,\n,2\n", 1, &err, &used, &s) == 2 && isnan(c1[0]) && isnan(c0[1]));
    CHECK(parse(&o, "1,2,\n", 1, &err, &used, &s) == 0 && err.kind == DR_TOK_FIELDS &&
          err.count == 3 && err.line == 1);
    o.trailing_delim = 1;
    CHECK(parse(&o, "1,2,\n3,4\n", 1, &err, &used, &s) == 2 && c1[0] == 2 && c1[1] == 4);
    /* blanks-separated, form feed and vertical tab are blanks, not line breaks */
    o = csv_opts(0, 3);
    CHECK(parse(&o, "1 2\t3\n 4\f5\v6 \n", 1, &err, &used, &s) == 2);
    CHECK(c2[0] == 3 && c0[1] == 4 && c1[1] == 5 && c2[1] == 6 && s.line == 3);
    CHECK(parse(&o, "1 2\n", 1, &err, &used, &s) == 0 && err.kind == DR_TOK_FIELDS &&
          err.count == 2);
    /* semicolon with decimal comma */
    o = csv_opts(';', 2);
    o.decimal = ',';
    CHECK(parse(&o, "0,25;-1,5\n", 1, &err, &used, &s) == 1 && c0[0] == 0.25 && c1[0] == -1.5);
    /* old-Mac line breaks */
    o = csv_opts(',', 1);
    o.eol = '\r';
    CHECK(parse(&o, "1\r2\r3", 1, &err, &used, &s) == 3 && c0[2] == 3 && s.line == 3);
    /* an incomplete last line waits unless final */
    o = csv_opts(',', 1);
    CHECK(parse(&o, "1\n2\n3", 0, &err, &used, &s) == 2 && used == 4 && err.kind == DR_TOK_OK);
    CHECK(parse(&o, "1\n2\n3", 1, &err, &used, &s) == 3 && used == 5);
    /* U+2028 is not a line break: inside a comment it is ignored, in a field an error */
    CHECK(parse(&o, "1 # a\xe2\x80\xa8 2\n2\n", 1, &err, &used, &s) == 2 && c0[1] == 2);
    CHECK(parse(&o, "1\xe2\x80\xa8\n", 1, &err, &used, &s) == 0 && err.kind == DR_TOK_NUMBER);
}

static void test_errors(void)
{
    dr_tok_error err;
    dr_tok_state s;
    size_t used;
    dr_tok_opts o = csv_opts(',', 2);
    const char *t = "1,2\n3,abc\n";
    CHECK(parse(&o, t, 1, &err, &used, &s) == 1);
    CHECK(err.kind == DR_TOK_NUMBER && err.line == 2 && err.field == 1 && err.length == 3 &&
          memcmp(t + err.offset, "abc", 3) == 0 && used == 4);
    CHECK(parse(&o, "1,2\n3,4,5\n", 1, &err, &used, &s) == 1 && err.kind == DR_TOK_FIELDS &&
          err.line == 2 && err.count == 3);
    CHECK(parse(&o, "1,2\n3\n", 1, &err, &used, &s) == 1 && err.kind == DR_TOK_FIELDS &&
          err.count == 1);
    CHECK(parse(&o, "1,inf\n", 1, &err, &used, &s) == 0 && err.kind == DR_TOK_RANGE);
    CHECK(parse(&o, "1,1e999\n", 1, &err, &used, &s) == 0 && err.kind == DR_TOK_RANGE);
    CHECK(parse(&o, "1,1e-999\n", 1, &err, &used, &s) == 1 && c1[0] == 0.0); /* underflow: 0 */
    CHECK(parse(&o, "1,1.5.2\n", 1, &err, &used, &s) == 0 && err.kind == DR_TOK_NUMBER);
    CHECK(parse(&o, "1,1.5 x\n", 1, &err, &used, &s) == 0 && err.kind == DR_TOK_NUMBER &&
          err.length == 5);
    CHECK(parse(&o, "1,0x10\n", 1, &err, &used, &s) == 0 && err.kind == DR_TOK_NUMBER);
    CHECK(parse(&o, "1,\"2\n", 1, &err, &used, &s) == 0 && err.kind == DR_TOK_NUMBER);
    const char bin[] = "1,2\n3,\x01\x02\n";
    CHECK(parse(&o, bin, 1, &err, &used, &s) == 1 && err.kind == DR_TOK_BINARY && err.line == 2);
    /* a NUL inside a line: the C string ends there, so test with an explicit length */
    {
        const char nul[] = "1,2\n3,4\0\0\n";
        double *cols[2] = {c0, c1};
        memset(&s, 0, sizeof s);
        s.line = 1;
        CHECK(dr_tok_parse(&o, &s, nul, sizeof nul - 1, 1, cols, 0, MAXR, mrec, mline, MAXR,
                           &used, &err) == DR_OK);
        CHECK(s.record == 1 && err.kind == DR_TOK_BINARY && err.line == 2);
    }
    /* too long a line, even before its end arrives */
    char longl[3000];
    memset(longl, '1', sizeof longl - 1);
    longl[sizeof longl - 1] = '\0';
    CHECK(parse(&o, longl, 0, &err, &used, &s) == 0 && err.kind == DR_TOK_LONG_LINE &&
          err.line == 1 && used == 0);
    /* too many digits */
    char digits[DR_TOK_MAX_DIGITS + 20] = "1,";
    memset(digits + 2, '7', DR_TOK_MAX_DIGITS + 5);
    digits[DR_TOK_MAX_DIGITS + 7] = '\n';
    digits[DR_TOK_MAX_DIGITS + 8] = '\0';
    o.max_line = 5000;
    CHECK(parse(&o, digits, 1, &err, &used, &s) == 0 && err.kind == DR_TOK_DIGITS);
    /* bad options */
    dr_tok_opts bad = csv_opts(',', 2);
    bad.decimal = ',';
    double *cols[2] = {c0, c1};
    CHECK_STATUS(dr_tok_parse(&bad, &s, "1", 1, 1, cols, 0, 1, mrec, mline, 1, &used, &err),
                 DR_ERR_ARG);
    bad = csv_opts(',', 0);
    CHECK_STATUS(dr_tok_parse(&bad, &s, "1", 1, 1, cols, 0, 1, mrec, mline, 1, &used, &err),
                 DR_ERR_ARG);
}

static void test_free_format(void)
{
    /* ERD data: 2 channels, values wrapping across lines, commas and blanks */
    dr_tok_opts o = csv_opts(0, 2);
    o.free_format = 1;
    dr_tok_error err;
    dr_tok_state s;
    size_t used;
    const char *t = "1 2 3\n4, 5\n\n6 7 8\n";
    double *cols[2] = {c0, c1};
    memset(&s, 0, sizeof s);
    s.line = 8;
    /* stop after 2 records: mid-line */
    CHECK(dr_tok_parse(&o, &s, t, strlen(t), 1, cols, 0, 2, mrec, mline, MAXR, &used,
                       &err) == DR_OK);
    CHECK(s.record == 2 && s.col == 0 && c0[0] == 1 && c1[0] == 2 && c0[1] == 3 && c1[1] == 4);
    CHECK(err.kind == DR_TOK_OK && used > 6 && used < 11 && s.line == 9);
    size_t u2;
    CHECK(s.nmap == 2 && mline[0] == 8 && mline[1] == 8); /* two records on line 8 */
    s.nmap = 0; /* a fresh map for the next call */
    CHECK(dr_tok_parse(&o, &s, t + used, strlen(t) - used, 1, cols, 0, MAXR, mrec, mline, MAXR,
                       &u2, &err) == DR_OK);
    /* values 5..8: records 2 and 3, the last line ended with a newline: line 12 next */
    CHECK(s.record == 4 && s.col == 0 && c0[2] == 5 && c1[2] == 6 && c0[3] == 7 && c1[3] == 8);
    CHECK(s.line == 12);
    /* records start on lines 9 (value 5) and 11 (value 7): the map of this call says so */
    CHECK(s.nmap == 2 && mrec[0] == 2 && mline[0] == 9 && mrec[1] == 3 && mline[1] == 11);
    /* a value that is not a number */
    memset(&s, 0, sizeof s);
    s.line = 1;
    CHECK(dr_tok_parse(&o, &s, "1 2 x3\n", 7, 1, cols, 0, MAXR, mrec, mline, MAXR, &used,
                       &err) == DR_OK);
    CHECK(err.kind == DR_TOK_NUMBER && err.line == 1 && s.record == 1 && err.length == 2);
}

static void test_map_full(void)
{
    /* one map entry per record (blank line between records); a map of 2 entries stops the
     * parse after 2 records; the caller continues with a fresh map */
    dr_tok_opts o = csv_opts(',', 1);
    dr_tok_error err;
    dr_tok_state s;
    size_t used;
    const char *t = "1\n\n2\n\n3\n";
    double *cols[1] = {c0};
    memset(&s, 0, sizeof s);
    s.line = 1;
    CHECK(dr_tok_parse(&o, &s, t, strlen(t), 1, cols, 0, MAXR, mrec, mline, 2, &used, &err) ==
          DR_OK);
    CHECK(s.record == 2 && s.nmap == 2 && mline[0] == 1 && mline[1] == 3 && used == 6);
    s.nmap = 0;
    size_t u2;
    CHECK(dr_tok_parse(&o, &s, t + used, strlen(t) - used, 1, cols, 2, MAXR, mrec, mline, 2,
                       &u2, &err) == DR_OK);
    CHECK(s.record == 3 && mrec[0] == 2 && mline[0] == 5 && c0[0] == 3);
}

/* dr_tok_number against strtod of the equivalent string */
static void test_numbers(void)
{
    double v;
    CHECK_STATUS(dr_tok_number("0.1", 3, '.', 1, 0, &v), DR_OK);
    CHECK(same(v, 0.1));
    CHECK_STATUS(dr_tok_number(" -0 ", 4, '.', 1, 0, &v), DR_OK);
    CHECK(v == 0.0 && signbit(v));
    CHECK_STATUS(dr_tok_number("1", 1, '.', 254, -4, &v), DR_OK); /* 1 inch */
    CHECK(same(v, 0.0254));
    CHECK_STATUS(dr_tok_number("0.25", 4, '.', 3048, -4, &v), DR_OK); /* 0.25 ft */
    CHECK(same(v, 0.0762));
    CHECK_STATUS(dr_tok_number("1,5", 3, ',', 1, -3, &v), DR_OK);
    CHECK(same(v, 0.0015));
    CHECK_STATUS(dr_tok_number("1e309", 5, '.', 1, -3, &v), DR_OK); /* 1e309 mm = 1e306 m */
    CHECK(same(v, 1e306));
    CHECK_STATUS(dr_tok_number("2e308", 5, '.', 1, 0, &v), DR_ERR_RANGE);
    CHECK_STATUS(dr_tok_number("-inf", 4, '.', 1, 0, &v), DR_ERR_RANGE);
    CHECK_STATUS(dr_tok_number("abc", 3, '.', 1, 0, &v), DR_ERR_ARG);
    CHECK_STATUS(dr_tok_number("NA", 2, '.', 1, 0, &v), DR_OK);
    CHECK(isnan(v));
    CHECK_STATUS(dr_tok_number("4.9e-324", 8, '.', 1, 0, &v), DR_OK);
    CHECK(same(v, 4.9e-324));
    CHECK_STATUS(dr_tok_number("1.7976931348623157e308", 22, '.', 1, 0, &v), DR_OK);
    CHECK(same(v, DBL_MAX));
    /* a halfway case that needs all its digits: 2^-1074 * (2k+1)/2 style ties */
    const char *tie = "9007199254740993"; /* 2^53 + 1: ties to even, 2^53 */
    CHECK_STATUS(dr_tok_number(tie, strlen(tie), '.', 1, 0, &v), DR_OK);
    CHECK(same(v, 9007199254740992.0));
    const char *tie2 = "9007199254740993.0000000000000000000000001";
    CHECK_STATUS(dr_tok_number(tie2, strlen(tie2), '.', 1, 0, &v), DR_OK);
    CHECK(same(v, 9007199254740994.0));
    /* random decimals in every form, in metres and millimetres, against strtod */
    char s[96], ref[128];
    int bad = 0;
    for (int i = 0; i < 200000; i++) {
        uint64_t r = rnd();
        int nd = 1 + (int)(r % 22), e = (int)((r >> 8) % 60) - 30, form = (int)((r >> 16) % 3);
        char dig[32];
        for (int k = 0; k < nd; k++)
            dig[k] = (char)('0' + (k == 0 ? 1 + rnd() % 9 : rnd() % 10));
        dig[nd] = '\0';
        if (form == 0)
            snprintf(s, sizeof s, "%s%se%d", (r >> 30) & 1 ? "-" : "", dig, e);
        else if (form == 1 && nd > 1)
            snprintf(s, sizeof s, "%.1s.%s", dig, dig + 1);
        else
            snprintf(s, sizeof s, "0.000%s", dig);
        double a, b;
        if (dr_tok_number(s, strlen(s), '.', 1, 0, &a) != DR_OK || !same(a, strtod(s, NULL)))
            bad++;
        /* the same token in mm: strtod of the token with the exponent lowered by 3 */
        snprintf(ref, sizeof ref, "%se-3", s);
        if (strchr(s, 'e')) {
            const char *ep = strchr(s, 'e');
            snprintf(ref, sizeof ref, "%.*se%d", (int)(ep - s), s, atoi(ep + 1) - 3);
        }
        if (dr_tok_number(s, strlen(s), '.', 1, -3, &b) != DR_OK || !same(b, strtod(ref, NULL)))
            bad++;
    }
    CHECK(bad == 0);
    if (bad)
        fprintf(stderr, "%d random decimals differ from strtod\n", bad);
    /* the tie region: 19-digit decimals at and beside the midpoint of two adjacent doubles
     * (where a double rounding would err), and the 17-digit forms writers print */
    int badtie = 0;
    for (int i = 0; i < 100000; i++) {
        double a;
        uint64_t b = rnd();
        memcpy(&a, &b, sizeof a);
        if (!isfinite(a) || fabs(a) < 1e-300 || fabs(a) > 1e300)
            continue;
        a = fabs(a);
        long double mid = ((long double)a + (long double)nextafter(a, HUGE_VAL)) / 2;
        for (int form = 0; form < 3; form++) {
            if (form == 0)
                snprintf(s, sizeof s, "%.18Le", mid);
            else if (form == 1)
                snprintf(s, sizeof s, "%.17Le", mid);
            else
                snprintf(s, sizeof s, "%.16e", a);
            double x;
            if (dr_tok_number(s, strlen(s), '.', 1, 0, &x) != DR_OK || !same(x, strtod(s, NULL)))
                badtie++;
        }
    }
    CHECK(badtie == 0);
    if (badtie)
        fprintf(stderr, "%d tie-region decimals differ from strtod\n", badtie);
}

/* format -> parse is bit-identical, in every unit, over random bit patterns */
static void test_format(void)
{
    static const int64_t mul[] = {1, 1, 1, 254, 3048, 1609344, 1};
    static const int ex[] = {0, -3, -6, -4, -4, -3, 3};
    char out[DR_TOK_FIELD_MAX];
    size_t len;
    double v;
    CHECK_STATUS(dr_tok_format(0.1, 1, 0, out, sizeof out, &len), DR_OK);
    CHECK(strcmp(out, "0.1") == 0);
    CHECK_STATUS(dr_tok_format(1e-6, 1, -3, out, sizeof out, &len), DR_OK);
    CHECK(strcmp(out, "0.001") == 0);
    CHECK_STATUS(dr_tok_format(0.0254, 254, -4, out, sizeof out, &len), DR_OK);
    CHECK(strcmp(out, "1") == 0);
    CHECK_STATUS(dr_tok_format(-0.0, 1, -3, out, sizeof out, &len), DR_OK);
    CHECK(strcmp(out, "-0") == 0);
    CHECK_STATUS(dr_tok_format(1e306, 1, -3, out, sizeof out, &len), DR_OK);
    CHECK(strcmp(out, "1e+309") == 0);
    CHECK_STATUS(dr_tok_format(1.0 / 3.0, 1, 0, out, sizeof out, &len), DR_OK);
    CHECK(strcmp(out, "0.3333333333333333") == 0);
    CHECK_STATUS(dr_tok_format(NAN, 1, 0, out, sizeof out, &len), DR_ERR_NONFINITE);
    CHECK_STATUS(dr_tok_format(1.0, 1, 0, out, 8, &len), DR_ERR_SIZE);
    int bad = 0, n = 0;
    for (int i = 0; i < 60000; i++) {
        uint64_t bits = rnd();
        double x;
        if (i % 3 == 0) { /* survey-like magnitudes */
            x = ((double)(int64_t)(rnd() >> 11) / 9007199254740992.0 - 0.5) * pow(10.0, (int)(rnd() % 12) - 6);
        } else {
            memcpy(&x, &bits, sizeof x);
        }
        if (!isfinite(x))
            continue;
        for (size_t u = 0; u < sizeof mul / sizeof *mul; u++) {
            n++;
            if (dr_tok_format(x, mul[u], ex[u], out, sizeof out, &len) != DR_OK ||
                len != strlen(out) || len >= DR_TOK_FIELD_MAX ||
                dr_tok_number(out, len, '.', mul[u], ex[u], &v) != DR_OK || !same(v, x)) {
                if (bad < 5)
                    fprintf(stderr, "format %.17g unit %d: '%s'\n", x, (int)u, out);
                bad++;
            }
        }
    }
    CHECK(bad == 0 && n > 300000);
    /* extremes */
    double ext[] = {DBL_MAX, -DBL_MAX, DBL_MIN, 4.9e-324, -4.9e-324, 1e-300, 123456789.0};
    for (size_t i = 0; i < sizeof ext / sizeof *ext; i++)
        for (size_t u = 0; u < sizeof mul / sizeof *mul; u++) {
            int st = dr_tok_format(ext[i], mul[u], ex[u], out, sizeof out, &len);
            CHECK(st == DR_OK && dr_tok_number(out, len, '.', mul[u], ex[u], &v) == DR_OK &&
                  same(v, ext[i]));
        }
    /* rows */
    double a[3] = {0.0, 0.25, 0.5}, b[3] = {1e-3, -2e-3, 1e306};
    const double *cols[2] = {a, b};
    int64_t m2[2] = {1, 1};
    int e2[2] = {0, -3};
    char buf[400];
    size_t rows, badc;
    CHECK_STATUS(dr_tok_format_rows(cols, 2, 3, m2, e2, ',', buf, sizeof buf, &len, &rows, &badc),
                 DR_OK);
    CHECK(rows == 3 && len == strlen("0,1\n0.25,-2\n0.5,1e+309\n") &&
          memcmp(buf, "0,1\n0.25,-2\n0.5,1e+309\n", len) == 0);
    CHECK_STATUS(dr_tok_format_rows(cols, 2, 3, m2, e2, ',', buf, 50, &len, &rows, &badc), DR_OK);
    CHECK(rows == 0 && len == 0); /* no room for one row of 2 x 41 + 1 bytes */
}

int main(void)
{
    test_layouts();
    test_errors();
    test_free_format();
    test_map_full();
    test_numbers();
    test_format();
    return check_report("test_tokenize");
}
