/*
 * Internal to the host layer: the host's clock and the helpers of the text formats that
 * other formats embed. Nothing declared here is exported from the shared library; the
 * diagnostics and the `key = value` reader every text format shares are public
 * (include/catacal/text.h).
 */
#ifndef CATACAL_HOST_H
#define CATACAL_HOST_H

#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include "catacal/common.h"
#include "catacal/text.h"

/* The reader and the diagnostics are public (include/catacal/text.h) since the firmware
 * uses them: the firmware reaches the library through its public headers only (DESIGN.md
 * 1). The host's older files still spell them with their internal names; these are the
 * same functions and types (to be renamed when those files are next edited). */
#define catacal__diag_set catacal_diag_set
#define catacal__diag_clear catacal_diag_clear
#define catacal__text_read catacal_text_read
#define catacal__kv_begin catacal_kv_begin
#define catacal__kv_next catacal_kv_next
#define catacal__kv_version catacal_kv_version
#define catacal__kv_double catacal_kv_double
#define catacal__kv_int catacal_kv_int
#define catacal__kv_bool catacal_kv_bool
#define catacal__kv_string catacal_kv_string
#define catacal__kv_double_in catacal_kv_double_in
#define catacal__kv_read_table catacal_kv_read_table
#define catacal__kv_first_key catacal_kv_first_key
#define catacal__kv_key catacal_kv_key
#define catacal__kv_table catacal_kv_table
#define catacal__kv_parse_fn catacal_kv_parse_fn
#define CATACAL__KV_CUSTOM CATACAL_KV_CUSTOM
#define CATACAL__KV_VERSION CATACAL_KV_VERSION
#define CATACAL__KV_INT CATACAL_KV_INT
#define CATACAL__KV_DOUBLE CATACAL_KV_DOUBLE
#define CATACAL__KV_BOOL CATACAL_KV_BOOL
#define CATACAL__KV_STRING CATACAL_KV_STRING
#define CATACAL__KV_REQUIRED CATACAL_KV_REQUIRED
#define CATACAL__KV_REPEAT CATACAL_KV_REPEAT

/** Seconds on the monotonic clock (CLOCK_MONOTONIC): the host's one clock, for timings
 *  and deadlines. catacal_detect_host_clock() is its public face. */
double catacal__now_s(void);

/* Text formats embedded in other files (the truth file holds a params and a pattern). */
struct catacal_params;
struct catacal_pattern;

/** Write the `*.params` text of a checked @p p to @p f. */
int catacal__params_format(FILE *f, const struct catacal_params *p);

/** Write the `*.pattern` text of a checked @p p to @p f. */
int catacal__pattern_format(FILE *f, const struct catacal_pattern *p);

/** 1 if @p key belongs to the `*.params` (resp. `*.pattern`) format, version key included. */
int catacal__params_is_key(const char *key);
int catacal__pattern_is_key(const char *key);

#endif /* CATACAL_HOST_H */
