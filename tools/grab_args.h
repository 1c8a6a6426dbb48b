/*
 * catacal-grab's command line, parsed into a config struct without exiting (so that the
 * unit tests can exercise it): libgpiod's parse_config() pattern.
 */
#ifndef CATACAL_GRAB_ARGS_H
#define CATACAL_GRAB_ARGS_H

#include <stddef.h>
#include <stdio.h>

#include "catacal/grab.h"

/** Most --control options one command line may give. */
#define GRAB_MAX_CONTROLS 16

/** What catacal-grab was asked to do. */
struct grab_config {
	const char *device;       /**< -d: path or index; default "/dev/video0" */
	struct catacal_grab_options opt; /**< size, format, buffers, skip, timeout */
	int average;              /**< -a: frames averaged into each image; default 1 */
	int count;                /**< -n: images saved; default 1 */
	const char *output;       /**< -o: the PGM (one image) */
	const char *output_dir;   /**< -O: directory for frame-NNNN.pgm */
	int list;                 /**< -l: print formats, sizes, controls and exit */
	int quiet;                /**< -q: no summary on stderr */
	const char *json;         /**< -j: the summary as JSON ("-": stdout), or NULL */
	int ncontrols;            /**< number of --control options */
	const char *control_name[GRAB_MAX_CONTROLS];  /**< NAME of each NAME=VALUE ... */
	const char *control_value[GRAB_MAX_CONTROLS]; /**< ... and its VALUE */
	char control_buf[GRAB_MAX_CONTROLS][96];      /**< storage for the split strings */
};

/** Results of grab_parse_args(). */
enum grab_args_result {
	GRAB_ARGS_ERROR = -1,  /**< bad command line; the reason is in err */
	GRAB_ARGS_RUN = 0,     /**< capture (or list) as configured */
	GRAB_ARGS_HELP = 1,    /**< --help was given */
	GRAB_ARGS_VERSION = 2  /**< --version was given */
};

/**
 * Fill @p cfg with the defaults, then from the command line; check the combination
 * (an output unless --list; --count above 1 needs --output-dir; -o and --output-dir
 * not together). Resets getopt (optind) first, so it can be called more than once.
 */
enum grab_args_result grab_parse_args(int argc, char **argv, struct grab_config *cfg,
                                      char *err, size_t errsize);

/** Print the --help text (aligned options with their defaults). */
void grab_usage(FILE *f, const char *prog);

#endif /* CATACAL_GRAB_ARGS_H */
