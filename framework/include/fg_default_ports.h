/*
 * fg_default_ports.h — the ports of a node type whose port list depends on
 * its params (fg_node_desc.ports), as a node with every param at its
 * default would have them: what `facegraph inspect` shows for such a type.
 */
#ifndef FG_DEFAULT_PORTS_H
#define FG_DEFAULT_PORTS_H

#include "fg_registry.h"

typedef struct fg_default_ports {
    const fg_port_desc *inputs; /* read with fg_port_at                     */
    const fg_port_desc *outputs;
    size_t input_count, output_count;
    void **mem; /* what ports() allocated (freed with it)    */
    size_t mem_count;
} fg_default_ports;

/* Call t's ports() with the default params.  For a type with static ports,
 * gives those.  Returns 0, or -1 with *why (malloc'ed) saying why not: a
 * required param without a default, or ports() failing. */
int fg_default_ports_get(const fg_node_type *t, fg_default_ports *p, char **why);
void fg_default_ports_free(fg_default_ports *p);

#endif
