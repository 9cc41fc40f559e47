/* The lexer's number conversion against the one it replaced (kept here as
 * the reference, digit by digit), the array fast path
 * (coil_lexer_read_floats) against token-by-token lexing: the same values,
 * the same errors, the same positions; and a big array through the parser. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coil/coil.h"
#include "rib/lexer.h"
#include "scene/scene.h"

/* ---- the reference: the conversion as it was ---------------------------- */

enum { REF_OK, REF_BAD, REF_NONFINITE, REF_RANGE };

static const double ref_pow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                   1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

static double ref_scale(double v, int e)
{
    if (v == 0.0) return 0.0;
    if (e >= 0 && e <= 22) return v * ref_pow10[e];
    if (e < 0 && e >= -22) return v / ref_pow10[-e];
    if (e > 400) return HUGE_VAL;
    if (e < -400) return 0.0;
    return v * pow(10.0, e);
}

static int ref_digit(char c) { return c >= '0' && c <= '9'; }

/* The whole of s (one token) as the old lexer read a number. */
static int ref_number(const char *s, double *out)
{
    const char *p = s;
    int negative = 0;
    if (*p == '+' || *p == '-') negative = *p++ == '-';
    uint64_t mantissa = 0;
    int digits = 0, exp10 = 0, any = 0;
    for (; ref_digit(*p); p++) {
        any = 1;
        if (digits < 19) {
            mantissa = mantissa * 10 + (uint64_t)(*p - '0');
            if (mantissa) digits++;
        } else {
            exp10++;
        }
    }
    if (*p == '.') {
        for (p++; ref_digit(*p); p++) {
            any = 1;
            if (digits < 19) {
                mantissa = mantissa * 10 + (uint64_t)(*p - '0');
                if (mantissa) digits++;
                exp10--;
            }
        }
    }
    if (!any) return REF_BAD;
    if (*p == 'e' || *p == 'E') {
        p++;
        int eneg = 0, evalue = 0;
        if (*p == '+' || *p == '-') eneg = *p++ == '-';
        if (!ref_digit(*p)) return REF_BAD;
        for (; ref_digit(*p); p++)
            if (evalue < 100000) evalue = evalue * 10 + (*p - '0');
        exp10 += eneg ? -evalue : evalue;
    }
    if (*p) return REF_BAD;
    double v = ref_scale((double)mantissa, exp10);
    if (!(fabs(v) <= FLT_MAX)) return REF_NONFINITE;
    if (fabs(v) > 1e30) return REF_RANGE;
    *out = negative ? -v : v;
    return REF_OK;
}

/* ---- numbers to try ----------------------------------------------------- */

static uint64_t rng_state = 0x9E3779B97F4A7C15u;

static uint64_t rng(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}

static int below(int n) { return (int)(rng() % (uint64_t)n); }

/* A number as scene files and tools write them, or an odd one. */
static void make_number(char *s, size_t cap)
{
    int form = below(8);
    if (form == 0) {
        snprintf(s, cap, "%.9g", (double)(float)((double)(int64_t)rng() / 9.3e15));
    } else if (form == 1) {
        snprintf(s, cap, "%.17g", ldexp((double)(rng() >> 11), below(120) - 100));
    } else if (form == 2) {
        snprintf(s, cap, "%.4f", (double)(int64_t)(rng() >> 20) / 1e9);
    } else if (form == 3) {
        snprintf(s, cap, "%d", (int)(rng() % 2000001) - 1000000);
    } else {
        /* digits by hand: long mantissas, leading zeros, many places */
        size_t n = 0;
        int sign = below(3);
        if (sign == 1) s[n++] = '-';
        if (sign == 2) s[n++] = '+';
        int before = below(4) == 0 ? below(30) : below(4), after = below(3) == 0 ? -1 : below(4) == 0 ? below(30) : below(8);
        if (before == 0 && after <= 0) before = 1;
        for (int i = 0; i < before; i++) s[n++] = (char)('0' + (i == 0 && below(3) == 0 ? 0 : below(10)));
        if (after >= 0) {
            s[n++] = '.';
            for (int i = 0; i < after; i++) s[n++] = (char)('0' + below(10));
        }
        if (below(3) == 0) {
            s[n++] = below(2) ? 'e' : 'E';
            int es = below(3);
            if (es == 1) s[n++] = '-';
            if (es == 2) s[n++] = '+';
            n += (size_t)snprintf(s + n, cap - n, "%d", below(5) == 0 ? below(400) : below(40));
        }
        s[n] = '\0';
    }
}

static const char *const edge_cases[] = {
    "0", "-0", "+0", "0.", ".0", "-.5", "00000000000000000000000001", "1234567890123456789",
    "12345678901234567890", "9999999999999999999", "18446744073709551615", "18446744073709551616",
    "0.1234567890123456789", "0.12345678901234567891", "123456789.0123456789", "1e30", "1.0000001e30",
    "-1e30", "1e-45", "1.4e-45", "1e-46", "1e-320", "1e-400", "1e-100000", "3.4028234e38", "3.4028236e38",
    "1e39", "1e100000", "16777217", "0.1", "0.2", "0.3", "2.5e-2", "1E3", "4.9406564584124654e-324",
    "2.2250738585072014e-308", "0.00000000000000000000000000000000000000000000001", "1e22", "1e23",
    "123456789012345678901234", "3.14159265358979",
};

/* One token's value through coil_lexer_next, and its float through
 * coil_lexer_read_floats: both as the reference says. */
static void check_one(const char *s)
{
    double want = 0.0;
    int ref = ref_number(s, &want);
    coil_lexer lx;
    coil_token tok;
    coil_lexer_init(&lx, s, strlen(s));
    coil_token_kind k = coil_lexer_next(&lx, &tok);
    if (ref == REF_OK) {
        if (k != COIL_TOKEN_NUMBER || memcmp(&tok.number, &want, sizeof want) != 0) {
            fprintf(stderr, "'%s': want %.17g, got %.17g (kind %d)\n", s, want, tok.number, (int)k);
            fail();
        }
    } else {
        assert_int_equal(k, COIL_TOKEN_ERROR);
    }
    coil_lexer_free(&lx);

    float f = -1.0f;
    coil_lexer_init(&lx, s, strlen(s));
    size_t got = coil_lexer_read_floats(&lx, &f, 1);
    if (ref == REF_OK) {
        float wantf = (float)want;
        assert_int_equal(got, 1);
        assert_memory_equal(&f, &wantf, sizeof f);
    } else {
        assert_int_equal(got, 0);
        assert_int_equal(coil_lexer_next(&lx, &tok), COIL_TOKEN_ERROR); /* reported where it stopped */
    }
    coil_lexer_free(&lx);
}

static void test_same_as_reference(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof edge_cases / sizeof *edge_cases; i++) check_one(edge_cases[i]);
    char s[128];
    for (int i = 0; i < 60000; i++) {
        make_number(s, sizeof s);
        check_one(s);
    }
}

/* ---- the fast path against token-by-token lexing ------------------------ */

/* Numbers with spaces, tabs, newlines and comments between them, and now and
 * then a bad one; read both ways, the floats, the tokens the fast path
 * leaves and their positions agree. */
static void test_fast_path_same_as_tokens(void **state)
{
    (void)state;
    for (int round = 0; round < 60; round++) {
        size_t cap = 1 << 16, n = 0;
        char *text = malloc(cap);
        assert_non_null(text);
        int count = 1 + below(400);
        for (int i = 0; i < count && n + 200 < cap; i++) {
            char num[128];
            make_number(num, sizeof num);
            int r = below(40);
            if (r == 0) snprintf(num, sizeof num, "%s", below(2) ? "1.2.3" : "7x");
            else if (r == 1) snprintf(num, sizeof num, "\"s\"");
            else if (r == 2) snprintf(num, sizeof num, "]");
            n += (size_t)snprintf(text + n, cap - n, "%s", num);
            static const char *const gaps[] = {" ", "  ", "\t", "\n", "\r\n", " # note [1 2]\n", "\n\n  "};
            n += (size_t)snprintf(text + n, cap - n, "%s", gaps[below(7)]);
        }
        coil_lexer a, b;
        coil_token ta, tb;
        coil_lexer_init(&a, text, n);
        coil_lexer_init(&b, text, n);
        float out[16];
        for (;;) {
            size_t got = coil_lexer_read_floats(&a, out, (size_t)(1 + below(16)));
            for (size_t k = 0; k < got; k++) {
                assert_int_equal(coil_lexer_next(&b, &tb), COIL_TOKEN_NUMBER);
                float want = (float)tb.number;
                assert_memory_equal(&out[k], &want, sizeof want);
            }
            coil_token_kind ka = coil_lexer_next(&a, &ta), kb = coil_lexer_next(&b, &tb);
            assert_int_equal(ka, kb);
            if (ka == COIL_TOKEN_ERROR) {
                assert_string_equal(a.error, b.error);
            } else {
                assert_int_equal(ta.line, tb.line);
                assert_int_equal(ta.col, tb.col);
                assert_int_equal(ta.length, tb.length);
            }
            if (ka == COIL_TOKEN_NUMBER) assert_memory_equal(&ta.number, &tb.number, sizeof ta.number);
            if (ka == COIL_TOKEN_EOF || ka == COIL_TOKEN_ERROR) break;
        }
        coil_lexer_free(&a);
        coil_lexer_free(&b);
        free(text);
    }
}

/* The fast path stops at a full buffer and at anything not a number, and
 * leaves lines counted. */
static void test_fast_path_stops(void **state)
{
    (void)state;
    const char *text = "1 2\n3 # c\n 4 \"s\" 5";
    coil_lexer lx;
    coil_token tok;
    coil_lexer_init(&lx, text, strlen(text));
    float out[4];
    assert_int_equal(coil_lexer_read_floats(&lx, out, 2), 2);
    assert_true(out[0] == 1.0f && out[1] == 2.0f);
    assert_int_equal(coil_lexer_read_floats(&lx, out, 4), 2);
    assert_true(out[0] == 3.0f && out[1] == 4.0f);
    assert_int_equal(coil_lexer_next(&lx, &tok), COIL_TOKEN_STRING);
    assert_int_equal(tok.line, 3);
    assert_int_equal(tok.col, 4);
    assert_int_equal(coil_lexer_read_floats(&lx, out, 4), 1);
    assert_true(out[0] == 5.0f);
    assert_int_equal(coil_lexer_next(&lx, &tok), COIL_TOKEN_EOF);
    coil_lexer_free(&lx);
}

/* ---- through the parser ------------------------------------------------- */

/* A Curves whose "P" has more numbers than the parser's first big block
 * holds (2 MiB of floats), so that its float buffer grows into blocks
 * twice: the scene holds the points as the reference converts them, and an
 * error after the array is still reported at its place. */
static coil_scene *load_curves(const char *text, coil_status want)
{
    coil_context *ctx = coil_context_new();
    assert_non_null(ctx);
    coil_scene *scene = NULL;
    coil_status st = coil_scene_load_string(ctx, text, "big", NULL, &scene);
    if (st != want) fprintf(stderr, "%s\n", coil_context_error(ctx));
    assert_int_equal(st, want);
    if (want != COIL_OK) assert_string_equal(coil_context_error(ctx), "big:4:1: error: bad number '4x'");
    coil_context_free(ctx);
    return scene;
}

static void test_big_array_loads(void **state)
{
    (void)state;
    const int curves = 3000, verts = 60, numbers = curves * verts * 3;
    size_t cap = (size_t)numbers * 24 + (size_t)curves * 4 + 1024, n = 0;
    char *text = malloc(cap);
    float *want = malloc((size_t)numbers * sizeof *want);
    assert_non_null(text);
    assert_non_null(want);
    n += (size_t)snprintf(text + n, cap - n, "WorldBegin\nCurves \"linear\" [");
    for (int i = 0; i < curves; i++) n += (size_t)snprintf(text + n, cap - n, " %d", verts);
    n += (size_t)snprintf(text + n, cap - n, "] \"nonperiodic\" \"P\" [");
    for (int i = 0; i < numbers; i++) {
        char num[128];
        make_number(num, sizeof num);
        double v;
        if (ref_number(num, &v) != REF_OK || fabs(v) > 1e6) v = i % 1000, snprintf(num, sizeof num, "%d", i % 1000);
        want[i] = (float)v;
        n += (size_t)snprintf(text + n, cap - n, "%s%s", num, i % 30 == 29 ? "\n" : " ");
    }
    assert_true(numbers > (2 << 20) / 4); /* past the first big block */
    snprintf(text + n, cap - n, "] \"constantwidth\" 0.01\nWorldEnd\n");
    coil_scene *scene = load_curves(text, COIL_OK);
    assert_int_equal(scene->nprims, 1);
    const coil_curves *c = scene->prims[0].u.curves;
    assert_int_equal(c->total_verts, curves * verts);
    for (int i = 0; i < curves * verts; i++) {
        /* the camera is the world here: points pass through unchanged (but -0 becomes 0) */
        assert_true(c->P[i].x == want[3 * i] && c->P[i].y == want[3 * i + 1] && c->P[i].z == want[3 * i + 2]);
    }
    coil_scene_free(scene);
    /* a bad number opening the array's third line (the file's fourth) */
    char *bad = strstr(strchr(strstr(text, "\"P\" ["), '\n') + 1, "\n") + 1;
    memset(bad, ' ', strcspn(bad, " \n"));
    memcpy(bad, "4x", 2);
    assert_null(load_curves(text, COIL_ERROR_INPUT));
    free(want);
    free(text);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_as_reference),
        cmocka_unit_test(test_fast_path_same_as_tokens),
        cmocka_unit_test(test_fast_path_stops),
        cmocka_unit_test(test_big_array_loads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
