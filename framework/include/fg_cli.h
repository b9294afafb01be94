/*
 * fg_cli.h — the `facegraph` command line (the runner's main).
 */
#ifndef FG_CLI_H
#define FG_CLI_H

/* Exit codes: 0 ok, 1 a stage failed at run time, 2 invalid input or usage. */
enum { FG_EXIT_OK = 0, FG_EXIT_RUNTIME = 1, FG_EXIT_INVALID = 2 };

int fg_cli_main(int argc, char **argv);

#endif
