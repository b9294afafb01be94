/*
 * ck_descriptors.h — the descriptor checks of check-plugin: the framework's
 * own rules (fg_desc_check.h), every finding listed instead of the first.
 */
#ifndef CK_DESCRIPTORS_H
#define CK_DESCRIPTORS_H

#include "ck_report.h"

#include <facegraph/plugin.h>

/* The entry, every node and every command; file names the plugin. */
void ck_check_descriptors(ck_report *r, const fg_plugin_entry *e, const char *file);
/* A port list from ports(): 1 if it follows the rules (findings reported). */
int ck_check_port_list(ck_report *r, const char *subject, const char *kind, const fg_port_desc *a, size_t n, int input);

#endif
