/* fg_rewind — put a single-threaded process's memory back as it was.
 *
 * What a fork gives every child for free, without a new address space:
 * fg_rewind_mark copies the pages that have memory of every private
 * writable mapping of the process (the data of every library, the heap,
 * anonymous memory, the unused part of the calling thread's stack);
 * fg_rewind_back writes back each page that differs, zeroes the
 * anonymous pages that had no memory then and drops a file's (they read
 * as zeros, or the file, again), and returns the heap's break to where
 * it was.  A process
 * that serves one request after another (a synthesis that carries state
 * from call to call, say) so starts each request from the same memory, as
 * a child forked for each would, and pays neither the fork nor a fault
 * for every page it touches in a fresh address space.
 *
 * Only memory: descriptors, mappings shared with other processes and
 * the calling thread's live stack frames are not put back.  The caller
 * closes what a request opened.  Any other change to the process's
 * mappings (a library loaded, memory mapped or unmapped, protections
 * changed) makes fg_rewind_back fail: the process is then spoiled, and
 * must exit.  Mark and rewind from the same function, in a process with
 * one thread.
 *
 * Not under AddressSanitizer, whose shadow memory is terabytes of
 * private writable mappings: fg_rewind_mark then says no. */
#ifndef FG_REWIND_H
#define FG_REWIND_H
#include <stddef.h>

typedef struct fg_rewind fg_rewind;

/* 0 where fg_rewind_mark always says no (built with a sanitizer). */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FG_REWIND_AVAILABLE 0
#else
#define FG_REWIND_AVAILABLE 1
#endif

/* Copy the process's memory; NULL when it cannot (a sanitizer, no
 * memory) or should not: more than max_copy bytes to copy, or more than
 * FG_REWIND_SPAN_PER_COPY times that of private writable mappings to look
 * over.  Each rewind compares the copy and reads the state of every page
 * of those mappings, so the caller sets max_copy where that would cost
 * more than what the rewind spares it. */
fg_rewind *fg_rewind_mark(size_t max_copy);

/* Put the memory back as fg_rewind_mark found it: 0, or -1 when the
 * mappings changed (the memory is then as it was left). */
int fg_rewind_back(fg_rewind *r);

/* Pages fg_rewind_back wrote the last time (for tests and benchmarks). */
size_t fg_rewind_pages_written(const fg_rewind *r);

/* Forget the copy. */
void fg_rewind_free(fg_rewind *r);

#define FG_REWIND_SPAN_PER_COPY 16

#endif
