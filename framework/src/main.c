#include "fg_cli.h"

int main(int argc, char **argv) { return fg_cli_main(argc, argv); }
