/*
 * fg_node_ports.h — the ports one node has with its current params: the
 * type's static ports, or what its ports() callback gives for the params
 * object written in the graph (a mixer's region inputs follow its layout).
 * For the editor, which shows ports as params change, without building a
 * whole plan.
 */
#ifndef FG_NODE_PORTS_H
#define FG_NODE_PORTS_H

#include <cjson/cJSON.h>

#include "fg_default_ports.h"

/* Fill p (free with fg_default_ports_free) with t's ports for `params`
 * (the node's "params" object, NULL for none: defaults apply).  base_dir
 * resolves relative PATH params.  Returns 0, or -1 with *why (malloc'ed,
 * one line naming the param at fault) when a param does not parse, a
 * required one is missing, or ports() refuses. */
int fg_node_ports_get(const fg_node_type *t, const cJSON *params, const char *base_dir, fg_default_ports *p,
                      char **why);

#endif
