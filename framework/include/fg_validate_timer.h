/*
 * fg_validate_timer.h — for benchmarks: how long each node's own checks
 * (ports() and validate()) take while fg_plan_build validates a graph, on
 * their first call (which is where lazy set-up inside a plugin shows).
 */
#ifndef FG_VALIDATE_TIMER_H
#define FG_VALIDATE_TIMER_H

typedef void (*fg_validate_timer_fn)(void *user, const char *node_id, const char *type, double ms);

/* Process-wide; fn NULL turns it off (the default: no clock is read). */
void fg_plan_set_validate_timer(fg_validate_timer_fn fn, void *user);

#endif
