/*
 * fg_cli.h — the `facegraph` command line (the runner's main).
 */
#ifndef FG_CLI_H
#define FG_CLI_H

#include "fg_exit.h"

int fg_cli_main(int argc, char **argv);

#endif
