#include "ck_descriptors.h"

#include "fg_desc_check.h"

/* Every finding becomes a report line: what the runner refuses is a FAIL. */
typedef struct lines {
    ck_report *r;
    const char *file; /* subject of the entry's own findings */
} lines;

static int to_report(void *user, fg_desc_level level, const char *subject, const char *message) {
    lines *l = user;
    const char *s = subject ? subject : l->file;
    switch (level) {
    case FG_DESC_PASS: PASS(l->r, s, "%s", message); break;
    case FG_DESC_WARN: WARN(l->r, s, "%s", message); break;
    default: FAIL(l->r, s, "%s", message); break;
    }
    return 0;
}

void ck_check_descriptors(ck_report *r, const fg_plugin_entry *e, const char *file) {
    lines l = {r, file};
    fg_desc_sink sink = {to_report, &l};
    if (fg_desc_check_entry(e, &sink) != 0 &&
        (e->struct_size < sizeof(fg_plugin_entry) || e->abi_major != FG_ABI_MAJOR))
        return; /* the rest of the entry cannot be read */
    for (size_t i = 0; e->nodes && i < e->node_count; i++) fg_desc_check_node(e, i, &sink);
    for (size_t i = 0; e->commands && i < e->command_count; i++) fg_desc_check_command(e, i, &sink);
}

int ck_check_port_list(ck_report *r, const char *subject, const char *kind, const fg_port_desc *a, size_t n,
                       int input) {
    lines l = {r, subject};
    fg_desc_sink sink = {to_report, &l};
    return fg_desc_check_ports(subject, kind, a, n, input, &sink) == 0;
}
