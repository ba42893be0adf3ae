/*
 * tokenize.c -- numbers in profile files: the importers' tokenizer and the
 * writers' exact formatter.
 *
 * Reading.  dr_tok_parse turns complete lines of a byte buffer into records of
 * ncols doubles written column by column into caller-allocated arrays.  A value
 * is the double nearest to token x mul x 10^exp10 (the unit's exact decimal
 * factor), rounded once: integers of up to 2^53 scaled by an exact power of ten
 * take one IEEE multiplication or division (Clinger's fast path, exact operands,
 * so correctly rounded); anything else is rewritten as "<digits>e<exponent>"
 * (digits multiplied by mul exactly, no radix character, so no locale matters)
 * and handed to strtod, which is correctly rounded in glibc, musl and the BSDs.
 *
 * Writing.  dr_tok_format finds the shortest decimal that this parser reads back
 * as the given double: for a decimal unit the shortest round-trip digits of the
 * value in metres, with the exponent shifted (exact); for inches, feet and miles
 * the quotient's 15..17-digit forms, else a 19-digit decimal found by bisection
 * with the parser as oracle (monotone in the decimal).
 *
 * No allocation: every buffer is on the stack or the caller's.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dynrough.h"
#include "internal.h"

/* exact powers of ten, shared with format.c (internal.h) */
const double dr_pow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                               1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                               1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
const uint64_t dr_upow10[20] = {1ULL,
                                 10ULL,
                                 100ULL,
                                 1000ULL,
                                 10000ULL,
                                 100000ULL,
                                 1000000ULL,
                                 10000000ULL,
                                 100000000ULL,
                                 1000000000ULL,
                                 10000000000ULL,
                                 100000000000ULL,
                                 1000000000000ULL,
                                 10000000000000ULL,
                                 100000000000000ULL,
                                 1000000000000000ULL,
                                 10000000000000000ULL,
                                 100000000000000000ULL,
                                 1000000000000000000ULL,
                                 10000000000000000000ULL};
#define TWO53 9007199254740992ULL
#define MAX_MUL 100000000LL /* a unit factor's integer part, at most 8 digits */
#define EXP_CLAMP 100000    /* |exponent| beyond which every value is 0 or inf */

/* ------------------------------------------------------------------ */
/* decimal -> double                                                  */
/* ------------------------------------------------------------------ */

/* A scanned decimal token: value = S x 10^e10, S the digits from the first non-zero
 * one to the end of the mantissa (trailing zeros included), nd = len(S). */
typedef struct {
    int neg;
    int big;      /* 1: more than 19 digits, w is not the value; 2: more than the maximum */
    int64_t nd;   /* digits in S */
    uint64_t w;   /* S as an integer when !big */
    int64_t e10;  /* decimal exponent of the last digit of S */
    const char *mant, *mant_end; /* the mantissa characters, for the slow path */
} dec_t;

static inline int is_digit(int c) { return (unsigned)(c - '0') < 10u; }

/* Scan [+-]digits[.digits][(e|d)[+-]digits] at p; the end of it, or NULL. */
static inline const char *scan_number(const char *p, const char *end, int decimal, dec_t *d)
{
    int any = 0, frac = 0;
    uint64_t w = 0;
    int64_t nd = 0, e = 0;
    d->neg = 0;
    if (p < end && (*p == '+' || *p == '-')) {
        d->neg = *p == '-';
        p++;
    }
    d->mant = p;
    for (; p < end; p++) {
        unsigned dig = (unsigned)(*p - '0');
        if (dig < 10u) {
            any = 1;
            e -= frac;
            if (nd || dig) {
                if (nd < 19)
                    w = w * 10u + dig;
                nd++;
            }
            continue;
        }
        if (*p == decimal && !frac) {
            frac = 1;
            continue;
        }
        break;
    }
    d->mant_end = p;
    if (!any)
        return NULL;
    d->w = w;
    d->nd = nd;
    d->big = nd > DR_TOK_MAX_DIGITS ? 2 : nd > 19;
    if (p < end && (*p == 'e' || *p == 'E' || *p == 'd' || *p == 'D')) {
        const char *q = p + 1;
        int eneg = 0;
        if (q < end && (*q == '+' || *q == '-')) {
            eneg = *q == '-';
            q++;
        }
        if (!(q < end && is_digit(*q)))
            return NULL;
        int64_t x = 0;
        for (; q < end && is_digit(*q); q++)
            if (x < EXP_CLAMP)
                x = x * 10 + (*q - '0');
        e += eneg ? -x : x;
        p = q;
    }
    if (e > EXP_CLAMP)
        e = EXP_CLAMP;
    if (e < -EXP_CLAMP)
        e = -EXP_CLAMP;
    d->e10 = e;
    return p;
}

/* Write the decimal digits of the integer `digits` (len n, most significant first,
 * no leading zero) times mul into buf (room for n + 9), return the new length. */
static size_t mul_digits(char *buf, size_t n, int64_t mul)
{
    if (mul == 1)
        return n;
    uint64_t carry = 0;
    for (size_t i = n; i-- > 0;) {
        uint64_t t = (uint64_t)(buf[i] - '0') * (uint64_t)mul + carry;
        buf[i] = (char)('0' + t % 10);
        carry = t / 10;
    }
    char head[24];
    size_t h = 0;
    while (carry) {
        head[h++] = (char)('0' + carry % 10);
        carry /= 10;
    }
    memmove(buf + h, buf, n);
    for (size_t i = 0; i < h; i++)
        buf[i] = head[h - 1 - i];
    return n + h;
}

/* strtod of "<digits>e<e10>": no radix character, so no locale is involved. */
static int digits_to_double(char *buf, size_t n, int64_t e10, int neg, double *v)
{
    /* trailing zeros into the exponent (keeps buf short) */
    while (n > 1 && buf[n - 1] == '0') {
        n--;
        e10++;
    }
    if (e10 > EXP_CLAMP)
        e10 = EXP_CLAMP;
    if (e10 < -EXP_CLAMP)
        e10 = -EXP_CLAMP;
    int k = snprintf(buf + n, 24, "e%lld", (long long)e10);
    (void)k;
    double x = strtod(buf, NULL);
    if (!isfinite(x))
        return DR_TOK_RANGE;
    *v = neg ? -x : x;
    return DR_TOK_OK;
}

#if LDBL_MANT_DIG == 64 && (defined(__x86_64__) || defined(__i386__)) && \
    !defined(DR_NO_LONG_DOUBLE)
#define DR_EXTENDED 1
/* x87 extended precision (64-bit significand, x86 and x86-64): 10^k is exact for k <= 27
 * (5^27 < 2^64).  W x 10^E (or W / 10^-E) is then one rounding to 64 bits, within half a
 * 64-bit ulp of the exact value; rounding that to double is the correctly rounded double
 * unless the 11 bits below the double's last one are exactly 10000000000 (the exact value
 * may lie on either side of a halfway point) -- or the result is not a normal double
 * (subnormals round at another bit).  Returns 1 with *v set, 0 to fall back. */
static const long double LP10[28] = {
    1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
    1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
    1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};

static int extended_path(uint64_t W, int64_t E, double *v)
{
    if (E < -27 || E > 27)
        return 0;
    long double r = E >= 0 ? (long double)W * LP10[E] : (long double)W / LP10[-E];
    long double m = r;
    if (!(m >= (long double)DBL_MIN && m <= (long double)DBL_MAX))
        return 0;
    uint64_t bits;                  /* x87 layout: the explicit 64-bit significand first */
    memcpy(&bits, &m, sizeof bits);
    if ((bits & 0x7ffu) == 0x400u)
        return 0;
    *v = (double)m;
    return 1;
}
#endif

/* The value of a scanned token in metres: token x mul x 10^exp10. */
static inline int dec_value(const dec_t *d, int64_t mul, int exp10, double *v)
{
    if (d->big == 2)
        return DR_TOK_DIGITS;
    if (d->nd == 0) {
        *v = d->neg ? -0.0 : 0.0;
        return DR_TOK_OK;
    }
    int64_t E = d->e10 + exp10;
    if (!d->big && (mul == 1 ? d->w <= TWO53 : d->w <= TWO53 / (uint64_t)mul)) {
        uint64_t W = d->w * (uint64_t)mul;
        double x;
        if (E >= 0 && E <= 22) {
            x = (double)W * dr_pow10[E];
            if (!isfinite(x))
                return DR_TOK_RANGE;
            *v = d->neg ? -x : x;
            return DR_TOK_OK;
        }
        if (E < 0 && E >= -22) {
            x = (double)W / dr_pow10[-E];
            *v = d->neg ? -x : x;
            return DR_TOK_OK;
        }
        if (E > 22 && E <= 22 + 18 && W <= TWO53 / dr_upow10[E - 22]) {
            x = (double)(W * dr_upow10[E - 22]) * 1e22;
            *v = d->neg ? -x : x;
            return DR_TOK_OK;
        }
    }
#ifdef DR_EXTENDED
    /* 16 to 19 digits (the shortest forms of most doubles): x87 extended precision */
    if (!d->big && d->w <= UINT64_MAX / (uint64_t)mul && extended_path(d->w * (uint64_t)mul, E, v)) {
        if (d->neg)
            *v = -*v;
        return DR_TOK_OK;
    }
#endif
    /* slow path: the digits of S, times mul, then strtod */
    char buf[DR_TOK_MAX_DIGITS + 64];
    size_t n = 0;
    for (const char *p = d->mant; p < d->mant_end && (int64_t)n < d->nd; p++) {
        if (!is_digit(*p))
            continue; /* the decimal mark */
        if (n == 0 && *p == '0')
            continue; /* leading zeros */
        buf[n++] = *p;
    }
    n = mul_digits(buf, n, mul);
    return digits_to_double(buf, n, E, d->neg, v);
}

/* ------------------------------------------------------------------ */
/* fields                                                             */
/* ------------------------------------------------------------------ */

static inline int is_blank(int c, int delim)
{
    return c == ' ' || (c == '\t' && delim != '\t') || c == '\r' || c == '\f' || c == '\v';
}

static inline int lower(int c) { return (c >= 'A' && c <= 'Z') ? c + 32 : c; }

/* Case-insensitive equality of [p, p+n) and the lower-case word w. */
static int word_is(const char *p, size_t n, const char *w)
{
    size_t k = strlen(w);
    if (n != k)
        return 0;
    for (size_t i = 0; i < k; i++)
        if (lower((unsigned char)p[i]) != w[i])
            return 0;
    return 1;
}

static int is_missing_word(const char *p, size_t n)
{
    if (n && (*p == '+' || *p == '-') && n > 1 && !(n == 2 && p[1] == '-')) {
        if (word_is(p + 1, n - 1, "nan"))
            return 1;
    }
    return word_is(p, n, "nan") || word_is(p, n, "na") || word_is(p, n, "n/a") ||
           word_is(p, n, "null") || word_is(p, n, "none") || word_is(p, n, "-") ||
           word_is(p, n, "--");
}

static int is_inf_word(const char *p, size_t n)
{
    if (n && (*p == '+' || *p == '-')) {
        p++;
        n--;
    }
    return word_is(p, n, "inf") || word_is(p, n, "infinity");
}

static int has_control(const char *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)p[i];
        if ((c < 0x20 && c != '\t' && c != '\r' && c != '\f' && c != '\v') || c == 0x7f)
            return 1;
    }
    return 0;
}

/* Character classes of one parse: a table, so the hot loops test one byte. */
enum { CL_BLANK = 1, CL_SEP = 2, CL_COMMENT = 4 };

static void make_classes(const dr_tok_opts *o, unsigned char cls[256])
{
    memset(cls, 0, 256);
    for (int c = 0; c < 256; c++)
        if (is_blank(c, o->delim))
            cls[c] |= CL_BLANK;
    if (o->free_format)
        cls[','] |= CL_SEP;
    else if (o->delim)
        cls[(unsigned char)o->delim] |= CL_SEP;
    if (o->comment)
        cls[(unsigned char)o->comment] |= CL_COMMENT;
}

/* Parse one value starting at p (blanks skipped, p < le, *p not a separator).
 * Returns the end of the token (after a closing quote), or NULL with *kind set;
 * tok and toklen give the token either way. */
static inline const char *parse_value(const dr_tok_opts *o, const unsigned char *cls,
                                      const char *p, const char *le, int64_t mul, int exp10,
                                      double *v, int *kind, const char **tok, size_t *toklen)
{
    dec_t d;
    if (*p != '"') {
        const char *q = scan_number(p, le, o->decimal, &d);
        *tok = p;
        if (q && (q == le || cls[(unsigned char)*q])) {
            *toklen = (size_t)(q - p);
            int k = dec_value(&d, mul, exp10, v);
            if (k == DR_TOK_OK)
                return q;
            *kind = k;
            return NULL;
        }
        /* not a plain number: the token runs to the next separator */
        const char *te = p;
        while (te < le && !cls[(unsigned char)*te])
            te++;
        *toklen = (size_t)(te - p);
        if (is_missing_word(p, *toklen)) {
            *v = NAN;
            return te;
        }
        *kind = is_inf_word(p, *toklen) ? DR_TOK_RANGE
                : has_control(p, *toklen) ? DR_TOK_BINARY
                                          : DR_TOK_NUMBER;
        return NULL;
    }
    /* quoted */
    const char *ts = p + 1;
    const char *te = memchr(ts, '"', (size_t)(le - ts));
    if (!te) { /* unterminated: the rest of the line is the token */
        *tok = p;
        *toklen = (size_t)(le - p);
        *kind = has_control(p, *toklen) ? DR_TOK_BINARY : DR_TOK_NUMBER;
        return NULL;
    }
    const char *a = ts, *b = te;
    while (a < b && (cls[(unsigned char)*a] & CL_BLANK))
        a++;
    while (b > a && (cls[(unsigned char)b[-1]] & CL_BLANK))
        b--;
    *tok = ts;
    *toklen = (size_t)(te - ts);
    if (a == b || is_missing_word(a, (size_t)(b - a))) {
        *v = NAN;
        return te + 1;
    }
    if (scan_number(a, b, o->decimal, &d) == b) {
        int k = dec_value(&d, mul, exp10, v);
        if (k == DR_TOK_OK)
            return te + 1;
        *kind = k;
        return NULL;
    }
    *kind = is_inf_word(a, (size_t)(b - a)) ? DR_TOK_RANGE
            : has_control(ts, *toklen)      ? DR_TOK_BINARY
                                            : DR_TOK_NUMBER;
    return NULL;
}

/* Fields on a line [p, le) (for the DR_TOK_FIELDS message): a plain count. */
static int64_t count_fields(const dr_tok_opts *o, const char *p, const char *le)
{
    int64_t n = 0;
    if (o->comment) {
        const char *c = memchr(p, o->comment, (size_t)(le - p));
        if (c)
            le = c;
    }
    if (o->delim) {
        n = 1;
        for (; p < le; p++)
            n += *p == o->delim;
        return n;
    }
    int in = 0;
    for (; p < le; p++) {
        int blank = is_blank((unsigned char)*p, 0);
        if (!blank && !in)
            n++;
        in = !blank;
    }
    return n;
}

static void set_err(dr_tok_error *err, int kind, int64_t line, int64_t field, const char *buf,
                    const char *tok, size_t toklen)
{
    err->kind = kind;
    err->line = line;
    err->field = field;
    err->offset = (size_t)(tok - buf);
    err->length = toklen;
    err->count = 0;
}

/* ------------------------------------------------------------------ */
/* records                                                            */
/* ------------------------------------------------------------------ */

static int check_opts(const dr_tok_opts *o)
{
    if (!o || o->ncols < 1 || o->ncols > DR_TOK_MAX_COLS || o->max_line < 1)
        return 0;
    if (o->decimal != '.' && o->decimal != ',')
        return 0;
    if (o->delim == o->decimal || (o->delim && is_blank(o->delim, 0) && o->delim != '\t'))
        return 0;
    if (o->delim == '"' || (o->delim && is_digit(o->delim)) || o->delim == '+' ||
        o->delim == '-' || (o->comment && (o->comment == o->delim || o->comment == o->decimal ||
                                           is_digit(o->comment))))
        return 0;
    if (o->eol != '\n' && o->eol != '\r')
        return 0;
    if (o->free_format && o->decimal != '.')
        return 0;
    for (size_t c = 0; c < o->ncols; c++)
        if ((o->mul && (o->mul[c] < 1 || o->mul[c] > MAX_MUL)) ||
            (o->exp10 && (o->exp10[c] < -400 || o->exp10[c] > 400)))
            return 0;
    return 1;
}

/* A record whose first value is on `line` starts: does it need a map entry, and is
 * there room?  Returns 0 if the map is full and an entry is needed. */
static int map_record(dr_tok_state *s, int64_t line, int64_t *map_rec,
                      int64_t *map_line, int64_t map_cap)
{
    int need = s->nmap == 0 || s->last_line == 0 || line != s->last_line + 1;
    if (need) {
        if (s->nmap >= map_cap)
            return 0;
        map_rec[s->nmap] = s->record;
        map_line[s->nmap] = line;
        s->nmap++;
    }
    s->last_line = line;
    return 1;
}

int dr_tok_parse(const dr_tok_opts *o, dr_tok_state *s, const char *buf, size_t len,
                 int final, double *const *cols, int64_t row0, int64_t max_record,
                 int64_t *map_rec, int64_t *map_line, int64_t map_cap, size_t *consumed,
                 dr_tok_error *err)
{
    if (!s || !consumed || !err || !cols || !map_rec || !map_line || (!buf && len) ||
        !check_opts(o) || s->record > max_record || s->record < row0 || s->col < 0 ||
        (size_t)s->col >= o->ncols || map_cap < 1)
        return DR_ERR_ARG;
    memset(err, 0, sizeof *err);
    *consumed = 0;
    const char *pos = buf, *end = buf + len;
    const size_t nc = o->ncols;
    unsigned char cls[256];
    make_classes(o, cls);
    unsigned poll = 0;
    while (pos < end && s->record < max_record) {
        if ((++poll & 0xffffu) == 0 && DR_INTERRUPTED())
            return DR_ERR_INTERRUPTED;
        const char *nl = memchr(pos, o->eol, (size_t)(end - pos));
        const char *le = nl ? nl : end;
        if ((size_t)(le - pos) > o->max_line) {
            size_t n = (size_t)(le - pos);
            set_err(err, memchr(pos, 0, n) ? DR_TOK_BINARY : DR_TOK_LONG_LINE, s->line, 0, buf,
                    pos, n);
            break;
        }
        if (!nl && !final)
            break; /* an incomplete line: wait for more */
        const char *p = pos;
        int stop = 0;
        if (!o->free_format) {
            /* one record per line */
            while (p < le && (cls[(unsigned char)*p] & CL_BLANK))
                p++;
            if (p < le && !(o->comment && *p == o->comment)) {
                int64_t row = s->record - row0;
                size_t c = 0;
                for (;;) {
                    double v;
                    while (p < le && (cls[(unsigned char)*p] & CL_BLANK))
                        p++;
                    int at_end = p == le || (o->comment && *p == o->comment);
                    if (!o->delim && at_end)
                        break; /* whitespace: the last field was read */
                    if (at_end && c == nc && o->trailing_delim)
                        break; /* "1,2," */
                    if (c >= nc) {
                        set_err(err, DR_TOK_FIELDS, s->line, (int64_t)c, buf, pos,
                                (size_t)(le - pos));
                        err->count = count_fields(o, pos, le);
                        stop = 1;
                        break;
                    }
                    if (o->delim && (at_end || *p == o->delim)) {
                        v = NAN; /* an empty field */
                    } else {
                        int kind = 0;
                        const char *tok;
                        size_t tl;
                        const char *q = parse_value(o, cls, p, le, o->mul ? o->mul[c] : 1,
                                                    o->exp10 ? o->exp10[c] : 0, &v, &kind, &tok,
                                                    &tl);
                        if (q) {
                            p = q;
                            while (p < le && (cls[(unsigned char)*p] & CL_BLANK))
                                p++;
                            /* after a value: the end, a comment, the delimiter, or (blanks
                             * mode) a blank before the next value */
                            if (!(p == le || (o->comment && *p == o->comment) ||
                                  (o->delim ? *p == o->delim : p > q))) {
                                const char *te = p;
                                while (te < le && !(o->delim ? *te == o->delim
                                                             : is_blank((unsigned char)*te, 0)) &&
                                       !(o->comment && *te == o->comment))
                                    te++;
                                kind = has_control(tok, (size_t)(te - tok)) ? DR_TOK_BINARY
                                                                            : DR_TOK_NUMBER;
                                tl = (size_t)(te - tok);
                                q = NULL;
                            }
                        }
                        if (!q) {
                            set_err(err, kind, s->line, (int64_t)c, buf, tok, tl);
                            stop = 1;
                            break;
                        }
                    }
                    if (cols[c])
                        cols[c][row] = v;
                    c++;
                    if (o->delim) {
                        if (p < le && *p == o->delim)
                            p++; /* another field follows, possibly empty */
                        else
                            break;
                    }
                }
                if (stop)
                    break;
                if (c != nc) {
                    set_err(err, DR_TOK_FIELDS, s->line, (int64_t)c, buf, pos, (size_t)(le - pos));
                    err->count = count_fields(o, pos, le);
                    break;
                }
                if (!map_record(s, s->line, map_rec, map_line, map_cap))
                    break; /* map full: this line again next call */
                s->record++;
            }
        } else {
            /* free format: values separated by blanks and commas, records across lines */
            while (p < le && s->record < max_record) {
                while (p < le && (cls[(unsigned char)*p] & (CL_BLANK | CL_SEP)))
                    p++;
                if (p == le || (o->comment && *p == o->comment)) {
                    p = le;
                    break;
                }
                if (s->col == 0) {
                    if (!map_record(s, s->line, map_rec, map_line, map_cap)) {
                        stop = 2; /* map full */
                        break;
                    }
                }
                double v;
                int kind = 0;
                const char *tok;
                size_t tl;
                size_t c = (size_t)s->col;
                const char *q = parse_value(o, cls, p, le, o->mul ? o->mul[c] : 1,
                                            o->exp10 ? o->exp10[c] : 0, &v, &kind, &tok, &tl);
                if (!q || (q < le && !is_blank((unsigned char)*q, 0) && *q != ',' &&
                           !(o->comment && *q == o->comment))) {
                    if (q) { /* "1.5x" */
                        const char *te = q;
                        while (te < le && !is_blank((unsigned char)*te, 0) && *te != ',')
                            te++;
                        kind = has_control(tok, (size_t)(te - tok)) ? DR_TOK_BINARY : DR_TOK_NUMBER;
                        tl = (size_t)(te - tok);
                    }
                    set_err(err, kind, s->line, (int64_t)c, buf, tok, tl);
                    stop = 1;
                    break;
                }
                cols[c] ? (void)(cols[c][s->record - row0] = v) : (void)0;
                p = q;
                if (++s->col == (int64_t)nc) {
                    s->col = 0;
                    s->record++;
                }
            }
            if (stop == 1)
                break;
            if (stop == 2 || p < le) {
                *consumed = (size_t)(p - buf); /* stopped within the line */
                return DR_OK;
            }
        }
        pos = nl ? nl + 1 : end;
        if (nl)
            s->line++;
        *consumed = (size_t)(pos - buf);
    }
    return DR_OK;
}

int dr_tok_number(const char *s, size_t len, int decimal, int64_t mul, int exp10, double *v)
{
    if ((!s && len) || !v || (decimal != '.' && decimal != ',') || mul < 1 || mul > MAX_MUL ||
        exp10 < -400 || exp10 > 400)
        return DR_ERR_ARG;
    const char *a = s, *b = s + len;
    while (a < b && is_blank((unsigned char)*a, 0))
        a++;
    while (b > a && is_blank((unsigned char)b[-1], 0))
        b--;
    if (a < b && *a == '"' && b - a >= 2 && b[-1] == '"') {
        a++;
        b--;
    }
    if (a == b || is_missing_word(a, (size_t)(b - a))) {
        *v = NAN;
        return DR_OK;
    }
    dec_t d;
    if (scan_number(a, b, decimal, &d) != b)
        return is_inf_word(a, (size_t)(b - a)) ? DR_ERR_RANGE : DR_ERR_ARG;
    int k = dec_value(&d, mul, exp10, v);
    return k == DR_TOK_OK ? DR_OK : k == DR_TOK_DIGITS ? DR_ERR_SIZE : DR_ERR_RANGE;
}

/* ------------------------------------------------------------------ */
/* double -> decimal                                                  */
/* ------------------------------------------------------------------ */

/* Write the decimal digits[0..n) x 10^X (no leading or trailing zeros in digits) as
 * a plain number: positional when the exponent of its first digit is in [-5, 16),
 * else d.ddde+XX. Returns the length (out has room for DR_TOK_FIELD_MAX). */
static size_t emit(int neg, const char *digits, size_t n, int64_t X, char *out)
{
    size_t k = 0;
    if (neg)
        out[k++] = '-';
    int64_t sci = (int64_t)n - 1 + X;
    if (sci >= -5 && sci < 16) {
        if (X >= 0) {
            memcpy(out + k, digits, n);
            k += n;
            for (int64_t i = 0; i < X; i++)
                out[k++] = '0';
        } else if (sci >= 0) {
            size_t ip = (size_t)(sci + 1);
            memcpy(out + k, digits, ip);
            k += ip;
            out[k++] = '.';
            memcpy(out + k, digits + ip, n - ip);
            k += n - ip;
        } else {
            out[k++] = '0';
            out[k++] = '.';
            for (int64_t i = 0; i < -sci - 1; i++)
                out[k++] = '0';
            memcpy(out + k, digits, n);
            k += n;
        }
    } else {
        out[k++] = digits[0];
        if (n > 1) {
            out[k++] = '.';
            memcpy(out + k, digits + 1, n - 1);
            k += n - 1;
        }
        k += (size_t)snprintf(out + k, 12, "e%c%02lld", sci < 0 ? '-' : '+',
                              (long long)(sci < 0 ? -sci : sci));
    }
    out[k] = '\0';
    return k;
}

/* Significant digits and exponent of a %.*e string "d.ddde+XX": digits without the
 * point, trailing zeros removed; returns n, sets *X (value = digits x 10^X). */
static size_t sci_digits(const char *s, char *digits, int64_t *X)
{
    size_t n = 0;
    const char *p = s;
    if (*p == '-')
        p++;
    for (; *p && *p != 'e'; p++)
        if (is_digit(*p))
            digits[n++] = *p;
    long long e = *p == 'e' ? strtoll(p + 1, NULL, 10) : 0;
    while (n > 1 && digits[n - 1] == '0')
        n--;
    /* the first digit has exponent e */
    *X = (int64_t)e - (int64_t)(n - 1);
    return n;
}

/* value of digits[0..n) x 10^X in the unit, in metres (the parser's own arithmetic) */
static int read_back(const char *digits, size_t n, int64_t X, int neg, int64_t mul, int exp10,
                     double *v)
{
    char buf[DR_TOK_MAX_DIGITS + 64];
    memcpy(buf, digits, n);
    dec_t d;
    d.neg = neg;
    d.big = n > 19;
    d.nd = (int)n;
    d.w = 0;
    if (!d.big)
        for (size_t i = 0; i < n; i++)
            d.w = d.w * 10 + (uint64_t)(digits[i] - '0');
    d.e10 = X;
    d.mant = buf;
    d.mant_end = buf + n;
    return dec_value(&d, mul, exp10, v);
}

static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* Try the p-significant-digit form of q (p = 1..19) as a decimal in the unit. */
static int try_digits(double q, int p, double v, int64_t mul, int exp10, char *digits,
                      size_t *n, int64_t *X)
{
    char s[64];
    snprintf(s, sizeof s, "%.*e", p - 1, fabs(q));
    *n = sci_digits(s, digits, X);
    double back;
    return read_back(digits, *n, *X, signbit(v) != 0, mul, exp10, &back) == DR_TOK_OK &&
           same_bits(back, v);
}

static size_t u64_digits(uint64_t D, char *digits)
{
    char t[24];
    size_t n = 0;
    do {
        t[n++] = (char)('0' + D % 10);
        D /= 10;
    } while (D);
    for (size_t i = 0; i < n; i++)
        digits[i] = t[n - 1 - i];
    return n;
}

/* f(D) = read-back of D x 10^k in the unit, for |v| (monotone non-decreasing in D) */
static double f_of(uint64_t D, int64_t k, int64_t mul, int exp10)
{
    char digits[24];
    size_t n = u64_digits(D, digits);
    int64_t X = k;
    while (n > 1 && digits[n - 1] == '0') {
        n--;
        X++;
    }
    double back = HUGE_VAL;
    if (read_back(digits, n, X, 0, mul, exp10, &back) != DR_TOK_OK)
        return HUGE_VAL;
    return back;
}

/* The p-digit decimal nearest to a (> 0), p <= 15, by integer arithmetic: D x 10^X with
 * D < 10^p; 1 if it reads back (in the unit) as v. */
static int try_int(double a, int p, double v, int64_t mul, int exp10, char *digits, size_t *n,
                   int64_t *X)
{
    int e = (int)floor(log10(a));
    for (int pass = 0; pass < 3; pass++) {
        int sh = p - 1 - e;
        double t = sh >= 0 ? (sh <= 22 ? a * dr_pow10[sh] : a * pow(10.0, sh))
                           : (sh >= -22 ? a / dr_pow10[-sh] : a / pow(10.0, -sh));
        if (!(t < 1e16))
            return 0;
        uint64_t D = (uint64_t)llround(t);
        if (D >= dr_upow10[p]) {
            e++;
            continue;
        }
        if (D < dr_upow10[p - 1]) {
            e--;
            continue;
        }
        *n = u64_digits(D, digits);
        *X = -sh;
        while (*n > 1 && digits[*n - 1] == '0') {
            (*n)--;
            (*X)++;
        }
        double back;
        return read_back(digits, *n, *X, signbit(v) != 0, mul, exp10, &back) == DR_TOK_OK &&
               same_bits(back, v);
    }
    return 0;
}

/* Shortest digits of up to 15 that read back as v: the length by bisection (if p digits
 * read back, so do p + 1: the nearer decimal is at least as near). 0 if none. */
static int shortest_int(double a, double v, int64_t mul, int exp10, char *digits, size_t *n,
                        int64_t *X)
{
    if (!(a > 1e-300 && a < 1e300) || !try_int(a, 15, v, mul, exp10, digits, n, X))
        return 0;
    int lo = 1, hi = 15;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (try_int(a, mid, v, mul, exp10, digits, n, X))
            hi = mid;
        else
            lo = mid + 1;
    }
    return try_int(a, lo, v, mul, exp10, digits, n, X);
}

int dr_tok_format(double v, int64_t mul, int exp10, char *out, size_t cap, size_t *len)
{
    if (!out || !len)
        return DR_ERR_ARG;
    if (cap < DR_TOK_FIELD_MAX)
        return DR_ERR_SIZE;
    if (mul < 1 || mul > MAX_MUL || exp10 < -400 || exp10 > 400)
        return DR_ERR_ARG;
    if (!isfinite(v))
        return DR_ERR_NONFINITE;
    int neg = signbit(v) != 0;
    if (v == 0.0) {
        *len = emit(neg, "0", 1, 0, out);
        return DR_OK;
    }
    char digits[32];
    size_t n;
    int64_t X;
    if (mul == 1) {
        /* shortest round-trip digits of v in metres, exponent shifted by -exp10 (exact) */
        int ok = shortest_int(fabs(v), v, 1, 0, digits, &n, &X);
        for (int p = 16; !ok && p <= 17; p++)
            ok = try_digits(v, p, v, 1, 0, digits, &n, &X);
        if (ok) {
            double back;
            if (read_back(digits, n, X - exp10, neg, 1, exp10, &back) == DR_TOK_OK &&
                same_bits(back, v)) {
                *len = emit(neg, digits, n, X - exp10, out);
                return DR_OK;
            }
        }
    }
    /* the quotient in the unit, then its neighbours */
    double c = (double)mul * pow(10.0, exp10);
    double q = v / c;
    if (isfinite(q) && q != 0.0) {
        if (shortest_int(fabs(q), v, mul, exp10, digits, &n, &X)) {
            *len = emit(neg, digits, n, X, out);
            return DR_OK;
        }
        for (int p = 16; p <= 17; p++)
            if (try_digits(q, p, v, mul, exp10, digits, &n, &X)) {
                *len = emit(neg, digits, n, X, out);
                return DR_OK;
            }
        double nb[2] = {nextafter(q, HUGE_VAL), nextafter(q, -HUGE_VAL)};
        for (int i = 0; i < 2; i++)
            if (isfinite(nb[i]) && try_digits(nb[i], 17, v, mul, exp10, digits, &n, &X)) {
                *len = emit(neg, digits, n, X, out);
                return DR_OK;
            }
    }
    /* bisection over 19-digit decimals D x 10^k around |v| / c */
    double a = fabs(v);
    int64_t k;
    uint64_t D0;
    {
        /* |q| as 19 significant digits; if q overflowed, from a / mul and exp10 apart */
        double qq = a / (double)mul;
        int64_t shift = -exp10;
        if (a < 1e-280) { /* keep the estimate normal */
            qq = a * 1e40 / (double)mul;
            shift -= 40;
        }
        char s[64];
        snprintf(s, sizeof s, "%.18e", qq);
        char d19[32];
        int64_t Xs;
        size_t m = 0;
        for (const char *p = s; *p && *p != 'e'; p++)
            if (is_digit(*p))
                d19[m++] = *p;
        Xs = strtoll(strchr(s, 'e') + 1, NULL, 10) - 18;
        D0 = 0;
        for (size_t i = 0; i < m; i++)
            D0 = D0 * 10 + (uint64_t)(d19[i] - '0');
        k = Xs + shift;
    }
    uint64_t lo = D0 > (1ULL << 24) ? D0 - (1ULL << 24) : 1, hi = D0 + (1ULL << 24);
    if (!(f_of(lo, k, mul, exp10) <= a && f_of(hi, k, mul, exp10) >= a))
        return DR_ERR_RANGE;
    while (hi - lo > 1) {
        uint64_t mid = lo + (hi - lo) / 2;
        if (f_of(mid, k, mul, exp10) < a)
            lo = mid;
        else
            hi = mid;
    }
    if (!same_bits(f_of(hi, k, mul, exp10), a)) {
        if (!same_bits(f_of(lo, k, mul, exp10), a))
            return DR_ERR_RANGE;
        hi = lo;
    }
    /* shorten: the fewest digits that still read back as v */
    uint64_t best = hi;
    int64_t bk = k;
    for (int t = 1; t <= 4; t++) {
        uint64_t Dt = (hi + dr_upow10[t] / 2) / dr_upow10[t];
        if (same_bits(f_of(Dt, k + t, mul, exp10), a)) {
            best = Dt;
            bk = k + t;
        }
    }
    n = u64_digits(best, digits);
    X = bk;
    while (n > 1 && digits[n - 1] == '0') {
        n--;
        X++;
    }
    double back;
    if (read_back(digits, n, X, neg, mul, exp10, &back) != DR_TOK_OK || !same_bits(back, v))
        return DR_ERR_RANGE;
    *len = emit(neg, digits, n, X, out);
    return DR_OK;
}

int dr_tok_format_rows(const double *const *cols, size_t ncols, size_t n, const int64_t *mul,
                       const int *exp10, int delim, char *out, size_t cap, size_t *len,
                       size_t *rows, size_t *bad_col)
{
    if (!cols || !out || !len || !rows || !bad_col || ncols < 1 || ncols > DR_TOK_MAX_COLS ||
        delim == '\n' || delim == 0)
        return DR_ERR_ARG;
    for (size_t c = 0; c < ncols; c++)
        if (!cols[c])
            return DR_ERR_ARG;
    size_t need = ncols * (DR_TOK_FIELD_MAX + 1) + 1, k = 0;
    *rows = 0;
    *bad_col = 0;
    *len = 0;
    for (size_t i = 0; i < n; i++) {
        if (cap - k < need)
            break;
        for (size_t c = 0; c < ncols; c++) {
            size_t l;
            int st = dr_tok_format(cols[c][i], mul ? mul[c] : 1, exp10 ? exp10[c] : 0, out + k,
                                   cap - k, &l);
            if (st != DR_OK) {
                *bad_col = c;
                return st;
            }
            k += l;
            out[k++] = (char)(c + 1 < ncols ? delim : '\n');
        }
        *rows = i + 1;
        *len = k;
    }
    return DR_OK;
}

/* ------------------------------------------------------------------ */
/* stations                                                           */
/* ------------------------------------------------------------------ */

int dr_tok_stations(const double *x, size_t n, double prev, double x0, double dx, int64_t i0,
                    int grid, dr_tok_grid *g)
{
    if (!g || (!x && n))
        return DR_ERR_ARG;
    g->first_nan = g->first_step = n;
    g->step_at = g->drift_at = 0;
    g->dmin = HUGE_VAL;
    g->dmax = -HUGE_VAL;
    g->step_dev = g->drift = 0.0;
    double last = prev;
    for (size_t i = 0; i < n; i++) {
        double xi = x[i];
        if (isnan(xi)) {
            g->first_nan = i;
            return DR_OK;
        }
        if (!isnan(last)) {
            if (!(xi > last)) {
                g->first_step = i;
                return DR_OK;
            }
            if (grid) {
                double d = xi - last, dev = fabs(d - dx);
                if (d < g->dmin)
                    g->dmin = d;
                if (d > g->dmax)
                    g->dmax = d;
                if (dev > g->step_dev) {
                    g->step_dev = dev;
                    g->step_at = i;
                }
            }
        }
        if (grid) {
            double dev = fabs(xi - (x0 + dx * (double)(i0 + (int64_t)i)));
            if (dev > g->drift) {
                g->drift = dev;
                g->drift_at = i;
            }
        }
        last = xi;
    }
    return DR_OK;
}
