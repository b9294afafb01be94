/* The JSON position index: paths, line:col of keys and values, duplicate
 * keys, and syntax errors with their exact place. */
#include <stdlib.h>

#include "fg_json_pos.h"
#include "fg_check.h"

static void expect_error(const char *text, int line, int col, const char *msg) {
    fg_jpos jp;
    int l = 0, c = 0;
    char err[200];
    int rc = fg_jpos_build(&jp, text, strlen(text), &l, &c, err, sizeof err);
    CHECK(rc == -1);
    if (l != line || c != col || strcmp(err, msg) != 0) {
        fprintf(stderr, "for %s\n  expected %d:%d %s\n  got      %d:%d %s\n", text, line, col, msg, l, c, err);
        fg_check_failures++;
    }
    fg_jpos_free(&jp);
}

/* Every strict prefix of a valid text is a syntax error with a position
 * inside the text (and the full text is not). */
static void every_prefix_fails(const char *text) {
    size_t n = strlen(text);
    for (size_t k = 0; k < n; k++) {
        fg_jpos jp;
        int l = 0, c = 0;
        char err[200];
        int rc = fg_jpos_build(&jp, text, k, &l, &c, err, sizeof err);
        if (rc != -1 || l < 1 || c < 1 || !err[0]) {
            fprintf(stderr, "prefix of %zu bytes of %s: rc %d at %d:%d '%s'\n", k, text, rc, l, c, err);
            fg_check_failures++;
        }
        fg_jpos_free(&jp);
    }
    fg_jpos jp;
    CHECK(fg_jpos_build(&jp, text, n, NULL, NULL, NULL, 0) == 0);
    fg_jpos_free(&jp);
}

int main(void) {
    const char *t = "{\n  \"nodes\": {\n    \"mix\": {\"params\": {\"joint\": \"wide\", \"pos\": [1, [2, 3]]}},\n"
                    "    \"h\\u00e9\": 1\n  }\n}";
    fg_jpos jp;
    int l, c;
    char err[200];
    CHECK(fg_jpos_build(&jp, t, strlen(t), &l, &c, err, sizeof err) == 0);
    const fg_jpos_entry *e = fg_jpos_find(&jp, "nodes.mix.params.joint");
    CHECK(e && e->line == 3 && e->col == 33 && e->key_line == 3 && e->key_col == 24);
    if (e) CHECK(e->end - e->start == 6 && memcmp(t + e->start, "\"wide\"", 6) == 0);
    e = fg_jpos_find(&jp, "nodes.mix.params.pos[1][0]");
    CHECK(e && e->line == 3 && e->col == 53);
    e = fg_jpos_find(&jp, "nodes.mix.params.pos.1.1"); /* dotted indices, as plugins may write them */
    CHECK(e && e->col == 56);
    e = fg_jpos_find(&jp, "nodes.hé"); /* escapes are decoded in paths */
    CHECK(e && e->line == 4 && e->key_col == 5);
    e = fg_jpos_nearest(&jp, "nodes.mix.params.joint.deeper.still");
    CHECK(e && strcmp(e->path, "nodes.mix.params.joint") == 0);
    e = fg_jpos_nearest(&jp, "nothing.here");
    CHECK(e && e->path[0] == 0 && e->line == 1 && e->col == 1);
    CHECK(jp.dup_count == 0);
    fg_jpos_free(&jp);

    /* Duplicates, and the children of a repeated member do not collide. */
    const char *d = "{\"a\": {\"x\": 1}, \"b\": 2,\n \"a\": {\"x\": 3}}";
    CHECK(fg_jpos_build(&jp, d, strlen(d), &l, &c, err, sizeof err) == 0);
    CHECK(jp.dup_count == 1);
    if (jp.dup_count) {
        CHECK_STR(jp.dups[0].path, "a");
        CHECK(jp.dups[0].line == 2 && jp.dups[0].col == 2 && jp.dups[0].first_line == 1 && jp.dups[0].first_col == 2);
    }
    e = fg_jpos_find(&jp, "a.x");
    CHECK(e && e->line == 1); /* the first occurrence is the one indexed */
    fg_jpos_free(&jp);

    /* Columns count characters, not bytes. */
    const char *u = "{\"é\": \"ü\", \"k\": 1}";
    CHECK(fg_jpos_build(&jp, u, strlen(u), &l, &c, err, sizeof err) == 0);
    e = fg_jpos_find(&jp, "k");
    CHECK(e && e->col == 17);
    fg_jpos_free(&jp);

    expect_error("{\"a\": 1,}", 1, 9, "trailing comma before '}' (JSON allows none)");
    expect_error("[1, 2,]", 1, 7, "trailing comma before ']' (JSON allows none)");
    expect_error("{\"a\": 1 \"b\": 2}", 1, 9, "expected ',' or '}' after object member");
    expect_error("{\"a\" 1}", 1, 6, "expected ':' after object key");
    expect_error("{\n  \"a\": tru\n}", 2, 8,
                 "invalid value 'tru' (JSON literals are true, false and null; quote strings)");
    expect_error("{\"a\": 01}", 1, 8, "expected ',' or '}' after object member");
    expect_error("{\"a\": -}", 1, 7, "invalid number");
    expect_error("{\"a\": \"x\\q\"}", 1, 10, "invalid escape in string");
    expect_error("{\"a\": [1, 2}", 1, 12, "expected ',' or ']' after array element");
    expect_error("{\"a\": 1", 1, 8, "unexpected end of file in object (missing '}')");
    expect_error("", 1, 1, "empty file (expected a JSON object)");
    expect_error("{} {}", 1, 4, "unexpected text after the JSON value");
    expect_error("{\"a\": \"\x01\"}", 1, 8, "control character in string (write it as an escape like \\t)");
    expect_error("{\"a\": @}", 1, 7, "unexpected '@' (expected a value)");
    /* Nesting beyond the limit is an error, not a stack overflow. */
    size_t n = 3000;
    char *deep = malloc(2 * n + 1);
    for (size_t i = 0; i < n; i++) deep[i] = '[';
    for (size_t i = 0; i < n; i++) deep[n + i] = ']';
    deep[2 * n] = 0;
    CHECK(fg_jpos_build(&jp, deep, 2 * n, &l, &c, err, sizeof err) == -1);
    CHECK(strcmp(err, "nesting deeper than 1000 levels") == 0 && c == 1002);
    fg_jpos_free(&jp);
    free(deep);
    /* Strict text: UTF-8 only, no BOM, no NUL, no lone surrogates. */
    expect_error("\xEF\xBB\xBF{}", 1, 1, "the file starts with a byte order mark (save it as UTF-8 without BOM)");
    expect_error("\xFF\xFE{\0}\0", 1, 1, "the file looks like UTF-16 or UTF-32 (graph files are UTF-8)");
    expect_error("{\"a\": \"x\xFFy\"}", 1, 9, "invalid UTF-8 in string (byte 0xff) (graph files are UTF-8)");
    expect_error("{\"a\": \"\xC0\xAF\"}", 1, 8, "invalid UTF-8 in string (byte 0xc0) (graph files are UTF-8)");
    expect_error("{\"a\": \"\xED\xA0\x80\"}", 1, 8, "invalid UTF-8 in string (byte 0xed) (graph files are UTF-8)");
    expect_error("{\"a\": \"\xF4\x90\x80\x80\"}", 1, 8, "invalid UTF-8 in string (byte 0xf4) (graph files are UTF-8)");
    expect_error("{\"a\": \"\xE2\x82\"}", 1, 8, "invalid UTF-8 in string (byte 0xe2) (graph files are UTF-8)");
    expect_error("{\"k\xC3\x28\": 1}", 1, 4, "invalid UTF-8 in string (byte 0xc3) (graph files are UTF-8)");
    expect_error("{\"a\": \xC3\xA9}", 1, 7, "unexpected byte 0xc3 (expected a value)");
    expect_error("{\"a\": \"x\\u0000y\"}", 1, 15, "\\u0000 (NUL) is not allowed in strings");
    expect_error("{\"a\": \"\\ud83d\"}", 1, 14, "high surrogate not followed by a low surrogate \\uDC00-\\uDFFF");
    expect_error("{\"a\": \"\\ude00\"}", 1, 14, "lone low surrogate (\\uDC00-\\uDFFF) in string");
    expect_error("{\"a\": \"\\ud83d\\u0041\"}", 1, 20, "invalid surrogate pair in string");
    {
        /* Good UTF-8 of every length and a surrogate pair are fine; columns
         * count characters. */
        const char *u = "{\"a\": \"\xC3\xA9\xE2\x80\x94\xF0\x9F\x98\x80\\ud83d\\ude00\", \"b\": 1}";
        CHECK(fg_jpos_build(&jp, u, strlen(u), &l, &c, err, sizeof err) == 0);
        e = fg_jpos_find(&jp, "b");
        CHECK(e && e->line == 1 && e->col == 31);
        fg_jpos_free(&jp);
    }
    every_prefix_fails(
        "{\"facegraph\": 1, \"name\": \"caf\xC3\xA9 \xF0\x9F\x98\x80 \\\"q\\\" \\u00e9\\ud83d\\ude00\", "
        "\"nodes\": {\"a\": {\"type\": \"t.x/1\", \"params\": {\"v\": -1.5e-3, \"w\": [true, false, null, 0, "
        "{}, []]}}}, \"ui\": {\"pos\": [1E+2, 0.25]}}");
    TEST_DONE();
}
