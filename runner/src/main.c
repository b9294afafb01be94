#include "fg_cli.h"
#include "fg_crash_guard.h"

int main(int argc, char **argv) {
    fg_crash_guard_install(); /* a crashing plugin is named, not silent */
    return fg_cli_main(argc, argv);
}
