/* fg_espeak_ready — espeak-ng's synthesis program, started before the
 * graph is read (lib/speech/fg_espeak_child.h says how the speech plugin
 * takes it), so that loading and initialising espeak-ng overlaps with
 * reading and checking the graph instead of coming after it. */
#ifndef FG_ESPEAK_READY_H
#define FG_ESPEAK_READY_H

/* When the graph file names an espeak-ng node: start the program and name
 * it in the environment.  Nothing when the program is not found, cannot
 * start or FG_ESPEAK_CHILD says "fork": the plugin starts its own. */
void fg_espeak_ready_start(const char *graph_path);

/* After the run: stop the program if no node took it. */
void fg_espeak_ready_stop(void);

#endif
