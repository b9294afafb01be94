/*
 * fg_exit.h — the exit codes of the `facegraph` commands (the runner's and batch's).
 */
#ifndef FG_EXIT_H
#define FG_EXIT_H

/* Exit codes: 0 ok, 1 a stage failed at run time, 2 invalid input or usage. */
enum { FG_EXIT_OK = 0, FG_EXIT_RUNTIME = 1, FG_EXIT_INVALID = 2 };

#endif
