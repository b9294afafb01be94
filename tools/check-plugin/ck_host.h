/*
 * ck_host.h — the instrumented host check-plugin runs a node with: the
 * framework's own host (fg_host_ctx), its memory services wrapped to count
 * allocations, fail one on purpose, find leaks, and catch memory misuse:
 *  - every block from alloc/strdup and buffer_alloc/buffer_strdup sits
 *    between two guard zones, checked after each callback (and when a
 *    scratch block is freed): a write past either end is named;
 *  - free() of a pointer that is not a live block (freed twice, never
 *    allocated, inside a block) is named instead of corrupting the heap.
 */
#ifndef CK_HOST_H
#define CK_HOST_H

#include "ck_report.h"

#include "fg_host.h"

#define CK_FREED_RING 256

/* A block handed to the plugin: p is what the plugin got. */
typedef struct ck_block {
    unsigned char *p;
    size_t bytes;
    const fg_buffer *owner; /* buffer_alloc: the buffer; NULL for scratch */
} ck_block;

typedef struct ck_ctx {
    fg_host_ctx fw; /* first member: the plugin's h is &fw.host          */
    fg_host base;   /* the framework's own services, which we wrap       */
    ck_report *r;   /* where memory findings go, with subject subj      */
    const char *subj;
    const char *with; /* "" or " with param=value": appended to findings */
    long allocs;      /* allocation requests since the counter was reset   */
    long fail_at;     /* 1-based request that fails on purpose; 0: none    */
    int injected;     /* a request was failed on purpose                   */
    ck_block *live;   /* scratch blocks from alloc/strdup not yet freed    */
    size_t live_count, live_cap;
    ck_block *made; /* buffer_alloc blocks of the current call           */
    size_t made_count, made_cap;
    void *freed[CK_FREED_RING]; /* scratch pointers freed lately          */
    size_t freed_next;
    const char *call;     /* the callback running, e.g. "process()"          */
    int in_call;          /* between ck_call_begin and ck_call_end             */
    char pending[4][512]; /* findings made while the plugin's output is captured */
    size_t pending_count;
} ck_ctx;

void ck_init(ck_ctx *c, ck_report *r, const fg_node_type *t, const char *out_dir);
/* Frees scratch blocks still live from index `from` on (after the leak
 * check has looked). */
void ck_release_live(ck_ctx *c, size_t from);
void ck_cleanup(ck_ctx *c);

/* A FAIL line about c's node (with c->with appended), once per message
 * in a node's check; during a call it waits for ck_call_end, as the
 * plugin's stdout is captured then. */
void ck_finding(ck_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The buffer_alloc block of the current call that holds address p, or NULL. */
const ck_block *ck_block_holding(const ck_ctx *c, const void *p);
/* 1 if p lies in a live scratch block from alloc/strdup. */
int ck_scratch_holding(const ck_ctx *c, const void *p);

/* stdout/stderr of the plugin go to fd during calls (-1: not captured). */
void ck_capture_to(int fd);

typedef struct ck_call {
    int rc;
    int reported;      /* host->error was called                        */
    char error[512];   /* its message                                   */
    char printed[200]; /* what the plugin printed, if anything          */
    int left_open;     /* outputs begun and not committed               */
} ck_call;

/* Bracket one callback named what ("process()"). */
void ck_call_begin(ck_ctx *c, const char *what);
/* Ends it: checks the guard zones, then lets the host free the buffers
 * made in the call except keep[0..keep_count). */
void ck_call_end(ck_ctx *c, ck_call *k, fg_buffer *const *keep, size_t keep_count);
/* A failing call must have said why; a call must not print. */
void ck_judge_call(ck_report *r, const char *subj, const char *what, const ck_call *k);

/* The callback running now (for a signal handler); between callbacks
 * CK_CHECKER_RUNNING. */
extern const char *volatile ck_running_call;
extern const char CK_CHECKER_RUNNING[];

#endif
