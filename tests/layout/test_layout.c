/* Region layouts (eq. 4-5), lib/layout alone:
 *  1. every preset against its weights written out by hand here (ramps
 *     multiplied along the tree): partition of unity, exactly 1 and 0 away
 *     from joints, linear across them;
 *  2. bad layouts: exact messages with their JSON paths.
 * The mixer's use of the layouts is tested in tests/deform/test_mix.c. */
#include "fg_check.h"
#include "fg_layout.h"
#include "layout_presets.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ---- 1. presets ----------------------------------------------------- */

static void test_presets(void) {
    for (int p = 0; p < 6; p++) {
        const preset_case *pc = &presets[p];
        char json[64];
        snprintf(json, sizeof json, "\"%s\"", pc->name);
        fg_layout_tree t;
        if (parse(json, &t)) continue;
        CHECK(t.region_count == pc->regions, "%s: %zu regions", pc->name, t.region_count);
        for (size_t r = 0; r < pc->regions && r < t.region_count; r++)
            CHECK(strcmp(t.region_names[r], pc->names[r]) == 0, "%s: region %zu is %s, expected %s", pc->name, r,
                  t.region_names[r], pc->names[r]);
        size_t exact = 0, ramped = 0, bad_sum = 0, bad_val = 0, bad_exact = 0;
        double worst = 0;
        /* A grid finer than the joints, past the face's edges too. */
        for (int i = 0; i <= 700; i++)
            for (int k = 0; k <= 700; k++) {
                double x = -0.2 + 1.4 * i / 700, y = -0.2 + 1.4 * k / 700;
                float w[FG_LAYOUT_MAX_REGIONS];
                double e[4];
                fg_layout_weights(&t, x, y, w);
                expected(p, x, y, e);
                double sum = 0;
                for (size_t r = 0; r < pc->regions; r++) {
                    sum += w[r];
                    bad_val += !(w[r] >= 0 && w[r] <= 1);
                    if (e[r] == 0 || e[r] == 1) {
                        exact++;
                        bad_exact += w[r] != (float)e[r]; /* exactly 0 or 1 */
                    } else {
                        ramped++;
                        worst = fmax(worst, fabs(w[r] - e[r]));
                    }
                }
                bad_sum += fabs(sum - 1) > 1e-6;
            }
        CHECK(bad_sum == 0, "%s: weights do not sum to 1 at %zu points", pc->name, bad_sum);
        CHECK(bad_val == 0, "%s: %zu weights outside [0, 1]", pc->name, bad_val);
        CHECK(bad_exact == 0, "%s: %zu weights away from joints are not exactly 0 or 1", pc->name, bad_exact);
        CHECK(worst <= 1e-6, "%s: across a joint the weight is %g off the linear ramp", pc->name, worst);
        CHECK(ramped > 1000 && exact > 100000, "%s: grid too coarse (%zu in joints)", pc->name, ramped);
        printf("layout %-27s %zu regions: sum 1 everywhere, %zu exact 0/1, %zu in joints within %.1g of eq. (5)\n",
               pc->name, t.region_count, exact, ramped, worst);
    }
    /* Nested splits multiply, at any depth: a user tree, three levels. */
    fg_layout_tree t;
    if (parse(
            "{\"split\":\"y\",\"at\":0.5,\"joint\":0.2,\"a\":\"chin\",\"b\":{\"split\":\"x\",\"at\":0.3,\"joint\":0.1,"
            "\"a\":\"r\",\"b\":{\"split\":\"y\",\"at\":0.8,\"joint\":0.06,\"a\":\"mid\",\"b\":\"top\"}}}",
            &t) == 0) {
        double worst = 0;
        for (int i = 0; i <= 200; i++)
            for (int k = 0; k <= 200; k++) {
                double x = i / 200.0, y = k / 200.0, a = ramp(y, 0.5, 0.2), b = ramp(x, 0.3, 0.1),
                       c = ramp(y, 0.8, 0.06);
                double e[4] = {a, (1 - a) * b, (1 - a) * (1 - b) * c, (1 - a) * (1 - b) * (1 - c)};
                float w[FG_LAYOUT_MAX_REGIONS];
                fg_layout_weights(&t, x, y, w);
                for (int r = 0; r < 4; r++) worst = fmax(worst, fabs(w[r] - e[r]));
            }
        CHECK(worst <= 1e-6, "three-level tree: %g off the product of ramps", worst);
    }
}

/* ---- 2. bad layouts --------------------------------------------------- */

static void expect_bad(const char *json, const char *want_path, const char *want_msg) {
    fg_layout_tree t;
    char path[256] = "", msg[400] = "";
    int rc = fg_layout_parse(json, "params.layout", &t, path, sizeof path, msg, sizeof msg);
    CHECK(rc == FG_EINVAL, "%s: accepted", json);
    CHECK(strcmp(path, want_path) == 0, "%s:\n  path %s, expected %s", json, path, want_path);
    CHECK(strcmp(msg, want_msg) == 0, "%s:\n  got      \"%s\"\n  expected \"%s\"", json, msg, want_msg);
    CHECK(t.region_count == 0 && t.node_count == 0, "%s: a failed parse leaves a tree", json);
}

static void test_bad(void) {
    expect_bad("{\"split\":\"x\",\"at\":0.5,", "params.layout", "layout is not valid JSON");
    expect_bad("\"diagonal\"", "params.layout",
               "unknown layout preset \"diagonal\" (expected left_right, upper_lower, left_middle_right, "
               "upper_middle_lower, left_upperright_lowerright, quadrants, or a split object)");
    expect_bad("\"left\"", "params.layout",
               "unknown layout preset \"left\" (expected left_right, upper_lower, left_middle_right, "
               "upper_middle_lower, left_upperright_lowerright, quadrants, or a split object)");
    /* overlapping regions: one name on two leaves */
    expect_bad(
        "{\"split\":\"x\",\"at\":0.5,\"a\":\"face\",\"b\":{\"split\":\"y\",\"at\":0.5,\"a\":\"face\",\"b\":\"top\"}}",
        "params.layout.b.a", "region \"face\" appears twice (regions may not overlap)");
    /* empty regions */
    expect_bad("{\"split\":\"x\",\"at\":0.5,\"a\":\"\",\"b\":\"left\"}", "params.layout.a",
               "invalid region name \"\": expected [a-z][a-z0-9_]* (at most 31 bytes, not \"mesh\")");
    expect_bad("{\"split\":\"x\",\"at\":0.5,\"a\":\"right\",\"b\":{}}", "params.layout.b.split",
               "missing \"split\" (\"x\" or \"y\")");
    expect_bad("{\"split\":\"x\",\"at\":0.5,\"a\":\"right\",\"b\":null}", "params.layout.b",
               "expected a region name (string) or a split object {\"split\", \"at\", \"joint\", \"a\", \"b\"}");
    expect_bad("{\"split\":\"x\",\"at\":0.5,\"a\":\"right\"}", "params.layout.b",
               "missing \"b\" (a region name or a split)");
    expect_bad("{\"split\":\"x\",\"at\":0.5,\"a\":\"mesh\",\"b\":\"left\"}", "params.layout.a",
               "invalid region name \"mesh\": expected [a-z][a-z0-9_]* (at most 31 bytes, not \"mesh\")");
    /* joints wider than their region */
    expect_bad("{\"split\":\"x\",\"at\":0.5,\"joint\":1.2,\"a\":\"right\",\"b\":\"left\"}", "params.layout.joint",
               "joint 1.2 is wider than the region it splits: [-0.1, 1.1] must lie inside x (0, 1)");
    expect_bad("{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":{\"split\":\"x\",\"at\":0.4,\"joint\":0.2,\"a\":\"r\","
               "\"b\":\"m\"},\"b\":\"left\"}",
               "params.layout.a.joint",
               "joint 0.2 is wider than the region it splits: [0.3, 0.5] must lie inside x (0, 0.45)");
    expect_bad("{\"split\":\"y\",\"at\":0.5,\"joint\":0.1,\"a\":\"low\",\"b\":{\"split\":\"y\",\"at\":0.52,\"a\":\"m\","
               "\"b\":\"top\"}}",
               "params.layout.b.at", "\"at\" is 0.52, outside the region it splits (y from 0.55 to 1)");
    expect_bad("{\"split\":\"x\",\"at\":0.5,\"joint\":0,\"a\":\"right\",\"b\":\"left\"}", "params.layout.joint",
               "\"joint\" is 0; it must be > 0");
    /* non-finite and wrong types (JSON has no NaN: 1e999 parses as inf) */
    expect_bad("{\"split\":\"x\",\"at\":1e999,\"a\":\"right\",\"b\":\"left\"}", "params.layout.at",
               "\"at\" must be a finite number in (0, 1)");
    expect_bad("{\"split\":\"x\",\"at\":0.5,\"joint\":-1e999,\"a\":\"right\",\"b\":\"left\"}", "params.layout.joint",
               "\"joint\" must be a finite number > 0");
    expect_bad("{\"split\":\"x\",\"at\":NaN,\"a\":\"right\",\"b\":\"left\"}", "params.layout",
               "layout is not valid JSON");
    expect_bad("{\"split\":\"x\",\"at\":\"half\",\"a\":\"right\",\"b\":\"left\"}", "params.layout.at",
               "\"at\" must be a finite number in (0, 1)");
    expect_bad("{\"split\":\"z\",\"at\":0.5,\"a\":\"right\",\"b\":\"left\"}", "params.layout.split",
               "split axis must be \"x\" or \"y\"");
    expect_bad("{\"split\":\"x\",\"at\":0.5,\"a\":\"right\",\"b\":\"left\",\"width\":3}", "params.layout.width",
               "unknown key \"width\" (expected split, at, joint, a, b)");
    expect_bad("\"x\"", "params.layout",
               "unknown layout preset \"x\" (expected left_right, upper_lower, left_middle_right, "
               "upper_middle_lower, left_upperright_lowerright, quadrants, or a split object)");
}

int main(void) {
    test_presets();
    test_bad();
    TEST_DONE();
}
