/* The scene lexer: token kinds, positions, numbers, strings, comments, errors. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "rib/lexer.h"

typedef struct lexed {
    coil_lexer lx;
    coil_token tok;
} lexed;

static void start(lexed *l, const char *text)
{
    coil_lexer_init(&l->lx, text, strlen(text));
}

static coil_token_kind next(lexed *l) { return coil_lexer_next(&l->lx, &l->tok); }

static void expect_name(lexed *l, const char *name, int line, int col)
{
    assert_int_equal(next(l), COIL_TOKEN_NAME);
    assert_int_equal(l->tok.length, strlen(name));
    assert_memory_equal(l->tok.text, name, strlen(name));
    assert_int_equal(l->tok.line, line);
    assert_int_equal(l->tok.col, col);
}

static void expect_number(lexed *l, double value, int line, int col)
{
    assert_int_equal(next(l), COIL_TOKEN_NUMBER);
    assert_true(fabs(l->tok.number - value) <= 1e-12 * fmax(1.0, fabs(value)));
    assert_int_equal(l->tok.line, line);
    assert_int_equal(l->tok.col, col);
}

static void test_kinds_and_positions(void **state)
{
    (void)state;
    lexed l;
    start(&l, "Translate 1 -2.5 3\n  Polygon \"P\" [0 0 0]\n");
    expect_name(&l, "Translate", 1, 1);
    expect_number(&l, 1.0, 1, 11);
    assert_true(l.tok.is_integer);
    expect_number(&l, -2.5, 1, 13);
    assert_false(l.tok.is_integer);
    expect_number(&l, 3.0, 1, 18);
    expect_name(&l, "Polygon", 2, 3);
    assert_int_equal(next(&l), COIL_TOKEN_STRING);
    assert_string_equal(l.tok.text, "P");
    assert_int_equal(l.tok.line, 2);
    assert_int_equal(l.tok.col, 11);
    assert_int_equal(next(&l), COIL_TOKEN_LBRACKET);
    assert_int_equal(l.tok.col, 15);
    expect_number(&l, 0.0, 2, 16);
    expect_number(&l, 0.0, 2, 18);
    expect_number(&l, 0.0, 2, 20);
    assert_int_equal(next(&l), COIL_TOKEN_RBRACKET);
    assert_int_equal(l.tok.col, 21);
    assert_int_equal(next(&l), COIL_TOKEN_EOF);
    assert_int_equal(l.tok.line, 3);
    assert_int_equal(next(&l), COIL_TOKEN_EOF);
    coil_lexer_free(&l.lx);
}

static void test_numbers(void **state)
{
    (void)state;
    lexed l;
    start(&l, "0 42 -7 +3 .5 -.25 5. 1e3 2.5E-2 -1e+2 0.000123 123456789012345678901234 3.14159265358979");
    expect_number(&l, 0.0, 1, 1);
    expect_number(&l, 42.0, 1, 3);
    expect_number(&l, -7.0, 1, 6);
    expect_number(&l, 3.0, 1, 9);
    expect_number(&l, 0.5, 1, 12);
    expect_number(&l, -0.25, 1, 15);
    expect_number(&l, 5.0, 1, 20);
    assert_false(l.tok.is_integer);
    expect_number(&l, 1000.0, 1, 23);
    assert_false(l.tok.is_integer);
    expect_number(&l, 0.025, 1, 27);
    expect_number(&l, -100.0, 1, 34);
    expect_number(&l, 0.000123, 1, 40);
    assert_int_equal(next(&l), COIL_TOKEN_NUMBER);
    assert_true(fabs(l.tok.number - 1.23456789012345678901234e23) < 1e9);
    assert_int_equal(next(&l), COIL_TOKEN_NUMBER);
    assert_true(fabs(l.tok.number - 3.14159265358979) < 1e-14);
    assert_int_equal(next(&l), COIL_TOKEN_EOF);
    coil_lexer_free(&l.lx);
}

/* Numbers may touch brackets and strings: "[1 2]" and RIB's "1\"s\"". */
static void test_delimiters(void **state)
{
    (void)state;
    lexed l;
    start(&l, "[1.5]\"a\"[\"b\" \"c\"]");
    assert_int_equal(next(&l), COIL_TOKEN_LBRACKET);
    expect_number(&l, 1.5, 1, 2);
    assert_int_equal(next(&l), COIL_TOKEN_RBRACKET);
    assert_int_equal(next(&l), COIL_TOKEN_STRING);
    assert_string_equal(l.tok.text, "a");
    assert_int_equal(l.tok.col, 6);
    assert_int_equal(next(&l), COIL_TOKEN_LBRACKET);
    assert_int_equal(next(&l), COIL_TOKEN_STRING);
    assert_string_equal(l.tok.text, "b");
    assert_int_equal(next(&l), COIL_TOKEN_STRING);
    assert_string_equal(l.tok.text, "c");
    assert_int_equal(next(&l), COIL_TOKEN_RBRACKET);
    assert_int_equal(next(&l), COIL_TOKEN_EOF);
    coil_lexer_free(&l.lx);
}

static void test_string_escapes(void **state)
{
    (void)state;
    lexed l;
    start(&l, "\"a\\nb\\t\\\"q\\\"\\\\ \\101\\x42\\\ncont\" \"two\nlines\" X");
    assert_int_equal(next(&l), COIL_TOKEN_STRING);
    assert_string_equal(l.tok.text, "a\nb\t\"q\"\\ ABcont");
    assert_int_equal(l.tok.length, strlen("a\nb\t\"q\"\\ ABcont"));
    assert_int_equal(next(&l), COIL_TOKEN_STRING);
    assert_string_equal(l.tok.text, "two\nlines");
    assert_int_equal(l.tok.line, 2);
    assert_int_equal(l.tok.col, 7);
    /* the escaped and the raw newline both count as lines */
    expect_name(&l, "X", 3, 8);
    coil_lexer_free(&l.lx);
}

static void test_comments(void **state)
{
    (void)state;
    lexed l;
    start(&l, "##RenderMan RIB\n# a comment \"not a string\" [\nSphere 1#trailing\n\t# indented\n  WorldEnd");
    expect_name(&l, "Sphere", 3, 1);
    expect_number(&l, 1.0, 3, 8);
    expect_name(&l, "WorldEnd", 5, 3);
    assert_int_equal(next(&l), COIL_TOKEN_EOF);
    coil_lexer_free(&l.lx);
}

static void expect_error(const char *text, const char *message, int line, int col)
{
    lexed l;
    start(&l, text);
    coil_token_kind k;
    while ((k = next(&l)) != COIL_TOKEN_ERROR && k != COIL_TOKEN_EOF) {
    }
    assert_int_equal(k, COIL_TOKEN_ERROR);
    assert_string_equal(l.lx.error, message);
    assert_int_equal(l.tok.line, line);
    assert_int_equal(l.tok.col, col);
    /* errors are sticky */
    assert_int_equal(next(&l), COIL_TOKEN_ERROR);
    coil_lexer_free(&l.lx);
}

static void test_errors(void **state)
{
    (void)state;
    expect_error("Surface \"plastic", "unterminated string", 1, 9);
    expect_error("A\n  \"ok\" \"bad\\q\"", "bad escape '\\q' in string", 2, 8);
    expect_error("Translate 1 2 3x", "bad number '3x'", 1, 15);
    expect_error("Translate 1.2.3 0 0", "bad number '1.2.3'", 1, 11);
    expect_error("Scale 1e 1 1", "bad number '1e'", 1, 7);
    expect_error("Scale - 1 1", "bad number '-'", 1, 7);
    expect_error("Scale nan 1 1", "non-finite number 'nan'", 1, 7);
    expect_error("Scale -Inf 1 1", "non-finite number '-Inf'", 1, 7);
    expect_error("Scale 1e39 1 1", "non-finite number '1e39'", 1, 7);
    expect_error("Sphere 1 -1 1 360 {", "unexpected character '{'", 1, 19);
    expect_error("\x80\x01", "unexpected byte 0x80 (binary RIB is not supported)", 1, 1);
    expect_error("Sph@re", "bad name 'Sph@re'", 1, 1);
}

static void test_empty(void **state)
{
    (void)state;
    lexed l;
    start(&l, "");
    assert_int_equal(next(&l), COIL_TOKEN_EOF);
    assert_int_equal(l.tok.line, 1);
    assert_int_equal(l.tok.col, 1);
    coil_lexer_free(&l.lx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kinds_and_positions), cmocka_unit_test(test_numbers),
        cmocka_unit_test(test_delimiters), cmocka_unit_test(test_string_escapes),
        cmocka_unit_test(test_comments), cmocka_unit_test(test_errors), cmocka_unit_test(test_empty),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
