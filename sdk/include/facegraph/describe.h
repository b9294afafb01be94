/*
 * facegraph/describe.h — macros that write node descriptors, one line per
 * param or port, so every plugin declares them the same way.  Included by
 * facegraph/plugin.h; nothing here is ABI, only initializers of the structs
 * declared there.
 *
 *   static const char *const modes[] = {"fast", "exact", NULL};
 *   static const fg_param_desc smooth_params[] = {
 *       FG_PARAM_INT("window", "5", 1, 99, "frames", "Window length; odd."),
 *       FG_PARAM_ENUM("mode", "fast", modes, "Speed or exactness."),
 *       FG_PARAM_OUTPUT_REQUIRED("out", "The CSV to write."),
 *   };
 *   static const fg_port_desc smooth_inputs[] = {
 *       FG_INPUT("in", FG_TYPE_TRACK, "The signal."),
 *   };
 *
 * Defaults: numbers, booleans and JSON values (CURVE, LAYOUT, LIST) are
 * given as their JSON text ("0.5", "true", "[1, 2]"); STRING, PATH, OUTPUT
 * and ENUM defaults as the plain string literal ("en-us"), which the macro
 * quotes — so it must hold no '"' or '\'.  Ranges are inclusive; the
 * macros without one set min = 1, max = 0 ("no range").  struct_size is
 * filled in.  Each macro is a braced initializer: valid C11 and C++ (any
 * standard; before C++20 the fields are given by position, in order).
 */
#ifndef FACEGRAPH_DESCRIBE_H
#define FACEGRAPH_DESCRIBE_H

#include <facegraph/plugin.h>

/* A designator where the language has them, else the field's position. */
#if defined(__cplusplus) && __cplusplus < 202002L
#define FG_FIELD_(name)
#else
#define FG_FIELD_(name) .name =
#endif

/* Elements of a static array. */
#define FG_COUNT(array) (sizeof(array) / sizeof((array)[0]))

/* Every field of an fg_param_desc, in declaration order. */
#define FG_PARAM_DESC_(type_, id_, required_, default_, lo_, hi_, unit_, doc_, labels_)                          \
    {                                                                                                            \
        FG_FIELD_(struct_size)                                                                                   \
        sizeof(fg_param_desc), FG_FIELD_(id)(id_), FG_FIELD_(type)(type_), FG_FIELD_(required)(required_),       \
            FG_FIELD_(default_json)(default_), FG_FIELD_(min)(lo_), FG_FIELD_(max)(hi_), FG_FIELD_(unit)(unit_), \
            FG_FIELD_(doc)(doc_), FG_FIELD_(enum_labels)(labels_)                                                \
    }
/* A string literal as JSON text: "en-us" -> "\"en-us\"". */
#define FG_JSON_STRING_(literal) "\"" literal "\""

/* ---- params with a default (the graph may leave them out) ---- */
#define FG_PARAM_FLOAT(id, default_json, min, max, unit, doc) \
    FG_PARAM_DESC_(FG_PARAM_FLOAT, id, 0, default_json, min, max, unit, doc, NULL)
#define FG_PARAM_INT(id, default_json, min, max, unit, doc) \
    FG_PARAM_DESC_(FG_PARAM_INT, id, 0, default_json, min, max, unit, doc, NULL)
#define FG_PARAM_BOOL(id, default_json, doc) FG_PARAM_DESC_(FG_PARAM_BOOL, id, 0, default_json, 1, 0, NULL, doc, NULL)
/* labels: a NULL-terminated array of the labels; default_label one of them. */
#define FG_PARAM_ENUM(id, default_label, labels, doc) \
    FG_PARAM_DESC_(FG_PARAM_ENUM, id, 0, FG_JSON_STRING_(default_label), 1, 0, NULL, doc, labels)
#define FG_PARAM_STRING(id, default_string, doc) \
    FG_PARAM_DESC_(FG_PARAM_STRING, id, 0, FG_JSON_STRING_(default_string), 1, 0, NULL, doc, NULL)
/* default_path "" lets the node fall back on a built-in default. */
#define FG_PARAM_PATH(id, default_path, doc) \
    FG_PARAM_DESC_(FG_PARAM_PATH, id, 0, FG_JSON_STRING_(default_path), 1, 0, NULL, doc, NULL)
/* default_path "" means: write nothing. */
#define FG_PARAM_OUTPUT(id, default_path, doc) \
    FG_PARAM_DESC_(FG_PARAM_OUTPUT, id, 0, FG_JSON_STRING_(default_path), 1, 0, NULL, doc, NULL)
#define FG_PARAM_CURVE(id, default_json, doc) FG_PARAM_DESC_(FG_PARAM_CURVE, id, 0, default_json, 1, 0, NULL, doc, NULL)
#define FG_PARAM_LAYOUT(id, default_json, doc) \
    FG_PARAM_DESC_(FG_PARAM_LAYOUT, id, 0, default_json, 1, 0, NULL, doc, NULL)
/* ABI 1.3: numbers, each in [min, max]; read them with fg_param_list(). */
#define FG_PARAM_LIST(id, default_json, min, max, unit, doc) \
    FG_PARAM_DESC_(FG_PARAM_LIST, id, 0, default_json, min, max, unit, doc, NULL)

/* ---- required params: the graph must give them (no default) ---- */
#define FG_PARAM_STRING_REQUIRED(id, doc) FG_PARAM_DESC_(FG_PARAM_STRING, id, 1, NULL, 1, 0, NULL, doc, NULL)
#define FG_PARAM_PATH_REQUIRED(id, doc) FG_PARAM_DESC_(FG_PARAM_PATH, id, 1, NULL, 1, 0, NULL, doc, NULL)
#define FG_PARAM_OUTPUT_REQUIRED(id, doc) FG_PARAM_DESC_(FG_PARAM_OUTPUT, id, 1, NULL, 1, 0, NULL, doc, NULL)
#define FG_PARAM_FLOAT_REQUIRED(id, min, max, unit, doc) \
    FG_PARAM_DESC_(FG_PARAM_FLOAT, id, 1, NULL, min, max, unit, doc, NULL)
#define FG_PARAM_INT_REQUIRED(id, min, max, unit, doc) \
    FG_PARAM_DESC_(FG_PARAM_INT, id, 1, NULL, min, max, unit, doc, NULL)

/* ---- ports ---- */
#define FG_PORT_DESC_(id_, type_, optional_, doc_)                                                        \
    {                                                                                                     \
        FG_FIELD_(struct_size)                                                                            \
        sizeof(fg_port_desc), FG_FIELD_(id)(id_), FG_FIELD_(type)(type_), FG_FIELD_(optional)(optional_), \
            FG_FIELD_(doc)(doc_)                                                                          \
    }
#define FG_INPUT(id, type, doc) FG_PORT_DESC_(id, type, 0, doc)
/* May be left unconnected: process() then gets NULL for it. */
#define FG_INPUT_OPTIONAL(id, type, doc) FG_PORT_DESC_(id, type, 1, doc)
#define FG_OUTPUT(id, type, doc) FG_PORT_DESC_(id, type, 0, doc)

/* ---- nodes (C, or C++20 with the rest in declaration order) ----
 *   static const fg_node_desc smooth_node = FG_NODE(
 *       "my.smooth", 1, 0, "Smooth", "signal", "Moving average of a track.",
 *       FG_NODE_PARAMS(smooth_params), FG_NODE_INPUTS(smooth_inputs),
 *       FG_NODE_OUTPUTS(smooth_outputs), .validate = smooth_validate,
 *       .process = smooth_process);
 * The trailing arguments are designated initializers of fg_node_desc. */
#define FG_NODE(id_, major_, minor_, name_, category_, doc_, ...)                                               \
    {                                                                                                           \
        .struct_size = sizeof(fg_node_desc), .id = (id_), .version_major = (major_), .version_minor = (minor_), \
        .name = (name_), .category = (category_), .doc = (doc_), __VA_ARGS__                                    \
    }
#define FG_NODE_PARAMS(array) .param_count = FG_COUNT(array), .params = (array)
#define FG_NODE_INPUTS(array) .input_count = FG_COUNT(array), .inputs = (array)
#define FG_NODE_OUTPUTS(array) .output_count = FG_COUNT(array), .outputs = (array)

#endif /* FACEGRAPH_DESCRIBE_H */
