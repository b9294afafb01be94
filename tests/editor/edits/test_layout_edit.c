/* Region layout edits on the JSON tree: each op's result, the clamps that
 * keep every joint inside the core of the region it splits, the refusals
 * with their reasons.  Every tree returned must parse with lib/layout. */
#include <math.h>

#include "edits_test.h"
#include "fe_layout_edit.h"

#define LR "{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":\"right\",\"b\":\"left\"}"

/* The tree parses, and v is freed. */
static int parses(cJSON *v) {
    fg_layout_tree t;
    char why[256];
    int ok = v && fe_layout_read(v, &t, why, sizeof why) == 0;
    if (v && !ok) fprintf(stderr, "does not parse: %s\n", why);
    cJSON_Delete(v);
    return ok;
}

static double number_at(const cJSON *v, const char *key) {
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(v, key);
    return cJSON_IsNumber(n) ? n->valuedouble : NAN;
}

static void test_presets(void) {
    char why[256] = "";
    cJSON *lr = J("\"left_right\"");
    CHECK_JSON(fe_layout_expand(lr, why, sizeof why), LR);
    cJSON_Delete(lr);
    CHECK_JSON(fe_layout_preset("upper_middle_lower", why, sizeof why),
               "{\"split\":\"y\",\"at\":0.42,\"joint\":0.08,\"a\":\"lower\",\"b\":{\"split\":\"y\",\"at\":0.6,"
               "\"joint\":0.08,\"a\":\"middle\",\"b\":\"upper\"}}");
    for (int i = 0; fg_layout_presets[i]; i++) CHECK(parses(fe_layout_preset(fg_layout_presets[i], why, sizeof why)));
    CHECK_REFUSED(fe_layout_preset("thirds", why, sizeof why), why, "unknown layout preset \"thirds\"");
    cJSON *bad = J("\"thirds\"");
    CHECK_REFUSED(fe_layout_split(bad, "left", 0, NULL, why, sizeof why), why, "unknown layout preset");
    cJSON_Delete(bad);
}

static void test_split(void) {
    char why[256] = "", name[FG_LAYOUT_NAME_MAX] = "";
    cJSON *lr = J(LR);
    CHECK_JSON(fe_layout_split(lr, "left", 0, name, why, sizeof why),
               "{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":\"right\",\"b\":{\"split\":\"x\",\"at\":0.775,"
               "\"joint\":0.1,\"a\":\"left\",\"b\":\"left_left\"}}");
    CHECK_STR(name, "left_left");
    CHECK_JSON(fe_layout_split(lr, "right", 1, name, why, sizeof why),
               "{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":{\"split\":\"y\",\"at\":0.5,\"joint\":0.1,"
               "\"a\":\"right\",\"b\":\"right_upper\"},\"b\":\"left\"}");
    CHECK_STR(name, "right_upper");
    CHECK_REFUSED(fe_layout_split(lr, "nose", 0, name, why, sizeof why), why, "no region \"nose\"");

    /* Again in x: the core is narrower, so is the joint; the name is taken. */
    cJSON *two = fe_layout_split(lr, "left", 0, NULL, why, sizeof why);
    CHECK_JSON(fe_layout_split(two, "left", 0, name, why, sizeof why),
               "{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":\"right\",\"b\":{\"split\":\"x\",\"at\":0.775,"
               "\"joint\":0.1,\"a\":{\"split\":\"x\",\"at\":0.6375,\"joint\":0.0875,\"a\":\"left\",\"b\":\"left_2\"},"
               "\"b\":\"left_left\"}}");
    CHECK_STR(name, "left_2");
    cJSON_Delete(two);

    cJSON *narrow = J("{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":\"right\",\"b\":{\"split\":\"x\",\"at\":0.6,"
                      "\"joint\":0.08,\"a\":\"mid\",\"b\":\"left\"}}");
    CHECK_REFUSED(fe_layout_split(narrow, "mid", 0, name, why, sizeof why), why,
                  "region \"mid\" is too narrow to split in x (its core spans 0.55 to 0.56)");
    CHECK(parses(fe_layout_split(narrow, "mid", 1, name, why, sizeof why)));
    cJSON_Delete(narrow);

    /* Split until the layout is full: every tree valid, the 17th refused. */
    cJSON *t = cJSON_Duplicate(lr, 1);
    for (int round = 0; round < 40; round++) {
        fg_layout_tree tree;
        CHECK(fe_layout_read(t, &tree, why, sizeof why) == 0);
        cJSON *next = NULL;
        for (size_t r = 0; !next && r < tree.region_count; r++)
            for (int axis = 0; !next && axis < 2; axis++)
                next = fe_layout_split(t, tree.region_names[r], axis, NULL, why, sizeof why);
        if (!next) {
            CHECK(tree.region_count == FG_LAYOUT_MAX_REGIONS);
            CHECK(strstr(why, "at most 16 regions") != NULL);
            break;
        }
        cJSON_Delete(t);
        t = next;
    }
    cJSON_Delete(t);
    cJSON_Delete(lr);
}

static void test_merge(void) {
    char why[256] = "";
    cJSON *lmr = fe_layout_preset("left_middle_right", why, sizeof why);
    CHECK_JSON(fe_layout_merge(lmr, "middle", "left", why, sizeof why),
               "{\"split\":\"x\",\"at\":0.38,\"joint\":0.08,\"a\":\"right\",\"b\":\"middle\"}");
    CHECK_JSON(fe_layout_merge(lmr, "left", "middle", why, sizeof why),
               "{\"split\":\"x\",\"at\":0.38,\"joint\":0.08,\"a\":\"right\",\"b\":\"left\"}");
    CHECK_REFUSED(fe_layout_merge(lmr, "right", "left", why, sizeof why), why,
                  "regions \"right\" and \"left\" are not the two sides of one split");
    CHECK_REFUSED(fe_layout_merge(lmr, "right", "chin", why, sizeof why), why, "no region \"chin\"");
    cJSON_Delete(lmr);
    cJSON *lr = J(LR);
    CHECK_REFUSED(fe_layout_merge(lr, "left", "right", why, sizeof why), why, "would leave one");
    cJSON_Delete(lr);
}

static void test_at_joint(void) {
    char why[256] = "";
    double got = 0;
    cJSON *lr = J(LR);
    CHECK_JSON(fe_layout_set_at(lr, 0, 0.9, &got, why, sizeof why),
               "{\"split\":\"x\",\"at\":0.9,\"joint\":0.1,\"a\":\"right\",\"b\":\"left\"}");
    CHECK(got == 0.9);
    CHECK_JSON(fe_layout_set_at(lr, 0, 0.99, &got, why, sizeof why),
               "{\"split\":\"x\",\"at\":0.949,\"joint\":0.1,\"a\":\"right\",\"b\":\"left\"}");
    CHECK_JSON(fe_layout_set_at(lr, 0, -5, &got, why, sizeof why),
               "{\"split\":\"x\",\"at\":0.051,\"joint\":0.1,\"a\":\"right\",\"b\":\"left\"}");
    CHECK_REFUSED(fe_layout_set_at(lr, 1, 0.5, NULL, why, sizeof why), why, "node 1 of the layout is not a split");
    CHECK_REFUSED(fe_layout_set_at(lr, 7, 0.5, NULL, why, sizeof why), why, "not a split");
    CHECK_JSON(fe_layout_set_joint(lr, 0, 2, &got, why, sizeof why),
               "{\"split\":\"x\",\"at\":0.5,\"joint\":0.998,\"a\":\"right\",\"b\":\"left\"}");
    CHECK_JSON(fe_layout_set_joint(lr, 0, 0, &got, why, sizeof why),
               "{\"split\":\"x\",\"at\":0.5,\"joint\":0.01,\"a\":\"right\",\"b\":\"left\"}");
    cJSON_Delete(lr);

    /* Same-axis splits below bound a split's `at` and joint. */
    cJSON *lmr = fe_layout_preset("left_middle_right", why, sizeof why);
    cJSON *v = fe_layout_set_at(lmr, 0, 0.7, &got, why, sizeof why);
    CHECK(fabs(got - 0.539) < 1e-6 && fabs(number_at(v, "at") - 0.539) < 1e-6);
    CHECK(parses(v));
    v = fe_layout_set_at(lmr, 2, 0.3, &got, why, sizeof why);
    CHECK(fabs(got - 0.461) < 1e-6);
    CHECK(parses(v));
    v = fe_layout_set_joint(lmr, 0, 1, &got, why, sizeof why);
    CHECK(fabs(got - 0.398) < 2e-6 && got <= 0.398 + 1e-9);
    CHECK(parses(v));
    fg_layout_tree t;
    CHECK(fe_layout_read(lmr, &t, why, sizeof why) == 0);
    double lo, hi, jmax;
    CHECK(fe_layout_limits(&t, 2, &lo, &hi, &jmax) == 0);
    CHECK(fabs(lo - 0.461) < 1e-6 && fabs(hi - 0.959) < 1e-6 && fabs(jmax - 0.398) < 1e-6);
    CHECK(fe_layout_limits(&t, 1, &lo, &hi, &jmax) == -1);
    cJSON_Delete(lmr);

    /* A joint that already fills its room cannot move; one at the edge of its
     * core cannot widen to the narrowest joint. */
    cJSON *full = J("{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":\"right\",\"b\":{\"split\":\"x\",\"at\":0.6,"
                    "\"joint\":0.0995,\"a\":\"mid\",\"b\":{\"split\":\"x\",\"at\":0.7,\"joint\":0.0995,"
                    "\"a\":\"mid2\",\"b\":\"left\"}}}");
    CHECK_REFUSED(fe_layout_set_at(full, 2, 0.61, NULL, why, sizeof why), why, "split 2 cannot move");
    cJSON *edge = J("{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":\"right\",\"b\":{\"split\":\"x\",\"at\":0.555,"
                    "\"joint\":0.008,\"a\":\"mid\",\"b\":\"left\"}}");
    CHECK_REFUSED(fe_layout_set_joint(edge, 2, 0.2, NULL, why, sizeof why), why, "split 2 has no room for a joint");
    cJSON_Delete(edge);
    cJSON_Delete(full);
}

static void test_rename_geometry(void) {
    char why[256] = "";
    cJSON *lr = J(LR);
    CHECK_JSON(fe_layout_rename(lr, "left", "cheek", why, sizeof why),
               "{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":\"right\",\"b\":\"cheek\"}");
    CHECK_REFUSED(fe_layout_rename(lr, "left", "mesh", why, sizeof why), why, "invalid region name \"mesh\"");
    CHECK_REFUSED(fe_layout_rename(lr, "left", "Left", why, sizeof why), why, "invalid region name");
    CHECK_REFUSED(fe_layout_rename(lr, "left", "right", why, sizeof why), why, "a region \"right\" already exists");
    CHECK_REFUSED(fe_layout_rename(lr, "chin", "jaw", why, sizeof why), why, "no region \"chin\"");
    cJSON_Delete(lr);

    /* The demo's layout: lower half split in x, upper above. */
    cJSON *demo = J("{\"split\":\"y\",\"at\":0.5,\"joint\":0.12,\"a\":{\"split\":\"x\",\"at\":0.5,\"joint\":0.12,"
                    "\"a\":\"lower_right\",\"b\":\"lower_left\"},\"b\":\"upper\"}");
    fg_layout_tree t;
    CHECK(fe_layout_read(demo, &t, why, sizeof why) == 0);
    fe_layout_geom g[FG_LAYOUT_MAX_NODES];
    fe_layout_geometry(&t, g);
    CHECK(t.node_count == 5);
    CHECK(g[1].rect[1][0] == 0 && g[1].rect[1][1] == 0.5f && fabs(g[1].core[1][1] - 0.44) < 1e-6);
    CHECK(fabs(g[2].core[0][1] - 0.44) < 1e-6 && fabs(g[3].core[0][0] - 0.56) < 1e-6);
    CHECK(fabs(g[4].core[1][0] - 0.56) < 1e-6 && g[4].rect[0][1] == 1);
    cJSON_Delete(demo);
    CHECK(fe_layout_read(NULL, &t, why, sizeof why) == -1 && strstr(why, "no layout"));
    cJSON *bad = J("{\"split\":\"x\",\"at\":0.5,\"joint\":2,\"a\":\"right\",\"b\":\"left\"}");
    CHECK(fe_layout_read(bad, &t, why, sizeof why) == -1 && strstr(why, "layout.joint"));
    cJSON_Delete(bad);
}

int main(void) {
    test_presets();
    test_split();
    test_merge();
    test_at_joint();
    test_rename_geometry();
    TEST_DONE();
}
