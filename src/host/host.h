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
