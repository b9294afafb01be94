/*
 * fg_plugin_probe.h — reading a plugin file in a child process.
 *
 * A new or changed plugin file is dlopened first in a forked child (as
 * GStreamer's plugin scanner does), which reads its descriptors and sends
 * the facts back through a pipe.  A constructor that crashes, hangs or
 * calls exit() then costs only that file: the child dies, and the file is
 * refused with the reason ("crashed with SIGSEGV while loading", "did not
 * finish loading within 10 s", "called exit(0) while loading").
 *
 * The time allowed is FACEGRAPH_PLUGIN_PROBE_TIMEOUT seconds (default 10,
 * at most 600).
 */
#ifndef FG_PLUGIN_PROBE_H
#define FG_PLUGIN_PROBE_H

#include "fg_plugin_index.h"

/* What the child runs: fill f (types, commands, plugin, refused) from the
 * file; *cacheable = 0 when the outcome may change without the file
 * changing (a dependency missing). */
typedef void (*fg_probe_read_fn)(const char *path, fg_index_entry *f, int *cacheable);

/* Run read_facts(path, f, cacheable) in a child and copy what it found into f
 * (whose file and id the caller keeps).  Returns 0 when the child
 * reported; -1 when it crashed, hung, exited or could not be started:
 * f->refused then says so, and *cacheable says whether that outcome
 * belongs in the index (0 when no child could be started). */
int fg_plugin_probe(const char *path, fg_probe_read_fn read_facts, fg_index_entry *f, int *cacheable);

/* The same in two steps, so that several files are read at once: start
 * the child, then collect its result as fg_plugin_probe returns it (a
 * probe that could not start, or NULL, is reported by finish).  Every
 * started probe must be finished. */
typedef struct fg_probe fg_probe;
fg_probe *fg_plugin_probe_start(const char *path, fg_probe_read_fn read_facts);
int fg_plugin_probe_finish(fg_probe *p, fg_index_entry *f, int *cacheable);

#endif
