#ifndef FG_CACHE_CMD_H
#define FG_CACHE_CMD_H
/* `facegraph cache info|clear`; argv[0] is "cache".  Returns the exit code. */
int fg_cache_cmd_main(int argc, char **argv);
#endif
