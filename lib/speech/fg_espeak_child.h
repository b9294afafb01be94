/* fg_espeak_child — one synthesis as a program of its own.
 *
 * A synthesis started ahead in a process that has not loaded libespeak-ng
 * (fg_espeak_begin in a fresh `facegraph run`) runs in this program,
 * started with posix_spawn, instead of in a fork of the process: a fork
 * write-protects every page the process has written, and the process then
 * takes a fault, and a copy while the child lives, for each such page it
 * writes next (the head read from the node cache while espeak-ng speaks
 * took ~350 faults and 4-6 ms instead of 1 fault and 0.2 ms).  The program
 * sits beside the file holding this code (the speech plugin, in the plugin
 * folder); FG_ESPEAK_CHILD names another, or "fork" forks as before, which
 * is also what happens where the program is missing.
 *
 * usage (for fg_espeak.c only): fg_espeak_child RATE PITCH VOICE FILE_ID TEXT
 * with the reply pipe on descriptor 3 and the samples pipe on 4. */
#ifndef FG_ESPEAK_CHILD_H
#define FG_ESPEAK_CHILD_H

#define FG_ESPEAK_CHILD_PROGRAM "fg_espeak_child"
#define FG_ESPEAK_CHILD_REPLY_FD 3
#define FG_ESPEAK_CHILD_AUDIO_FD 4

/* The synthesis of one line, its reply on fd and samples on audio_fd, as a
 * forked child runs it; exits the process. */
_Noreturn void fg_espeak_child_main(int fd, int audio_fd, const char *text, const char *voice, const char *file_id,
                                    int rate, int pitch);

#endif
