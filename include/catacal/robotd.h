/*
 * catacal-robotd, the onboard daemon, as a library of the firmware layer
 * (libcatacal-firmware.a, not installed): like gpio.h, a public header of that layer, for
 * the tool above it and the tests, so that nothing reaches into firmware/ by path. A push
 * button and an LED on the robot computer; a click captures the pattern, calibrates,
 * checks the result and installs the calibration with its unwarp tables
 * (robotd_install.h); a long press goes back to the previous set. tools/catacal-robotd.c
 * is its command line; the logic lives in firmware/ so that tests can drive it
 * (firmware/README.md for the robot builder).
 *
 *   robotd_config.c  the configuration file
 *   robotd_job.c     one calibration or revert, stage by stage; the log
 *   robotd_loop.c    the button / LED / signal loop, and the worker thread jobs run on
 */
#ifndef CATACAL_FIRMWARE_ROBOTD_H
#define CATACAL_FIRMWARE_ROBOTD_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include "catacal.h"
#include "chain.h"
#include "gpio.h"
#include "grab.h"
#include "robotd_install.h"

/* ---- configuration ----------------------------------------------------------------------- */

/** Version of the configuration format (`catacal_robotd = 1`, the first key). */
#define ROBOTD_CONFIG_VERSION 1
/** Most views (tables) one configuration builds. */
#define ROBOTD_MAX_VIEWS 8
/** Most camera controls one configuration sets. */
#define ROBOTD_MAX_CONTROLS 16
/** Longest path in a configuration, with its NUL. */
#define ROBOTD_PATH_MAX 256
/** Longest view label, with its NUL (the table is LABEL.lut). */
#define ROBOTD_LABEL_MAX 32
/** Default configuration file. */
#define ROBOTD_DEFAULT_CONFIG "/etc/catacal/robotd.conf"

/** A view to build a table for: `view.LABEL = KIND` and `view.LABEL.OPTION = VALUE`. */
struct robotd_view {
	char label[ROBOTD_LABEL_MAX];  /* [a-z0-9_-], the table is LABEL.lut */
	struct catacal_view view;      /* kind and options (lut.h) */
	struct catacal_lut_source src; /* rim and disc; the size is the capture's */
	int line;		       /* line of `view.LABEL = KIND` */
};

/**
 * A configuration file, parsed. Every key, its default and its range are in
 * firmware/robotd.conf.example; relative paths are relative to the file's directory.
 */
struct robotd_config {
	char path[ROBOTD_PATH_MAX]; /* the file read */
	/* camera */
	char device[ROBOTD_PATH_MAX];	  /* V4L2 node or index; or the file of file:PATH */
	int file_source;		  /* 1: device = file:PATH.pgm (test and bring-up) */
	struct catacal_grab_options grab; /* size, format, skip, timeout_s, buffers */
	int average;			  /* frames averaged, 1 .. 257; default 8 */
	int ncontrols;			  /* `control = NAME=VALUE` lines, in order */
	char control_name[ROBOTD_MAX_CONTROLS][48];
	char control_value[ROBOTD_MAX_CONTROLS][48];
	/* calibration */
	char pattern_path[ROBOTD_PATH_MAX]; /* the pattern file (required) */
	struct catacal_pattern pattern;	    /* its contents */
	struct catacal_chain_options chain; /* aspect, centre, psi, paper_only, huber_px,
					       crossval, jackknife, seed: catacal-calib's */
	/* acceptance */
	int min_points;		/* fewest points detected; default 30 */
	double max_rms_px;	/* largest RMS reprojection error; default 0.5 */
	double max_error_px;	/* largest single reprojection error; default 3 */
	double max_crossval_px; /* largest cross-validation test error; 0: not
				   checked (default) */
	/* button and LED */
	char button_chip[48], led_chip[48];
	struct catacal_gpio_options gpio; /* lines, polarity, bias, debounce, long press
					     (chip pointers unset: robotd_config_gpio()) */
	int result_s;			  /* seconds the result pattern shows; default 15 */
	/* install */
	char install_dir[ROBOTD_PATH_MAX]; /* required */
	int save_capture;		   /* keep capture.pgm and failed-capture.pgm;
					      default yes */
	/* views */
	int nviews;
	struct robotd_view views[ROBOTD_MAX_VIEWS];
};

/**
 * Parse a configuration text. @p name is used in messages ("robotd.conf:12: ..."),
 * @p base_dir resolves relative paths; the pattern file is read.
 * @return CATACAL_OK, or CATACAL_E_PARSE, _KEY, _RANGE, _VERSION, a pattern file's code,
 *         with @p diag naming the file and the line.
 */
int robotd_config_parse(const char *text, const char *name, const char *base_dir,
			struct robotd_config *c, struct catacal_diag *diag);

/** Read and parse a configuration file of at most 1 MiB: relative paths in it against its
 *  folder; @p path "-" reads stdin (named "stdin" in messages, relative paths against the
 *  current directory). */
int robotd_config_read(const char *path, struct robotd_config *c, struct catacal_diag *diag);

/** The GPIO options of @p c, chips included (valid while @p c is). */
void robotd_config_gpio(const struct robotd_config *c, struct catacal_gpio_options *o);

/** 1 if the configuration names a button or an LED line. */
int robotd_config_has_gpio(const struct robotd_config *c);

/* ---- the log ------------------------------------------------------------------------------- */

/** Priorities (syslog's numbers). */
enum robotd_prio { ROBOTD_ERR = 3, ROBOTD_WARNING = 4, ROBOTD_NOTICE = 5, ROBOTD_INFO = 6 };

/** Where messages go: one line each, with the local time to the millisecond. */
struct robotd_log {
	FILE *f;     /* stderr in the daemon */
	int journal; /* 1: prefix "<N>" so that journald keeps the priority (stderr is the
			journal: $JOURNAL_STREAM is set) */
};

void robotd_log(const struct robotd_log *l, int prio, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* ---- jobs -------------------------------------------------------------------------------- */

/** What a job can fail at; also the number of blinks of the error pattern. */
enum robotd_stage {
	ROBOTD_STAGE_OK = 0,	  /* nothing failed */
	ROBOTD_STAGE_CAMERA = 1,  /* opening the camera or taking frames */
	ROBOTD_STAGE_DETECT = 2,  /* finding the pattern in the image */
	ROBOTD_STAGE_SOLVE = 3,	  /* the solver chain */
	ROBOTD_STAGE_ACCEPT = 4,  /* the result is worse than the thresholds */
	ROBOTD_STAGE_TABLES = 5,  /* building a table */
	ROBOTD_STAGE_INSTALL = 6, /* writing the set */
	ROBOTD_STAGE_REVERT = 7,  /* no previous set, or it is damaged */
	ROBOTD_STAGE_STOPPED = 8, /* SIGTERM or SIGINT arrived before the install */
	ROBOTD_STAGE_POOR_FIT = 9 /* the model does not explain the data: residuals far above
				     the detection noise (goodness-of-fit test, catacal/chain.h) */
};

/** "camera", "detection", ..., for messages. */
const char *robotd_stage_name(int stage);

/** Jobs. */
enum robotd_job_kind { ROBOTD_JOB_CALIBRATE = 1, ROBOTD_JOB_REVERT = 2 };

/** How a job ran. */
struct robotd_outcome {
	int kind;			 /* enum robotd_job_kind */
	int stage;			 /* ROBOTD_STAGE_OK or the stage that failed */
	int rc;				 /* CATACAL_OK or the failure's code */
	char msg[CATACAL_DIAG_MAX + 96]; /* what failed (or what was done) */
	char hint[320];			 /* what to try, "" if nothing */
	char gen[INSTALL_NAME_MAX];	 /* the generation installed or reverted to */
	int points;			 /* points detected */
	double rms_px, max_px;		 /* reprojection errors */
	double seconds;			 /* the job's wall-clock time */
};

/** Signals, as the daemon's handlers set them (the job reads stop). */
struct robotd_flags {
	volatile sig_atomic_t stop;	 /* SIGTERM, SIGINT: finish or abort, then exit */
	volatile sig_atomic_t calibrate; /* SIGUSR1: as a click */
	volatile sig_atomic_t revert;	 /* SIGUSR2: as a long press */
};

/** What a job needs besides the configuration. */
struct robotd_job_options {
	const struct robotd_log *log;
	int dry_run;			  /* do everything but write the install directory */
	const struct robotd_flags *flags; /* stop is checked between stages (may be NULL) */
};

/**
 * Capture, detect, calibrate, check the thresholds, build the tables and install the
 * set, logging each stage; on failure the installed set is untouched and the failed
 * capture is kept as INSTALL_DIR/failed-capture.pgm (save_capture).
 * @return @p out->stage (ROBOTD_STAGE_OK on success).
 */
int robotd_calibrate(const struct robotd_config *c, const struct robotd_job_options *o,
		     struct robotd_outcome *out);

/** Go back to the previous set (install_revert()). @return @p out->stage. */
int robotd_revert(const struct robotd_config *c, const struct robotd_job_options *o,
		  struct robotd_outcome *out);

/**
 * At start: create the install directory, remove what an interrupted install left and
 * log what is installed. @return 1 if a sound set is installed, 0 if none (or it is
 * damaged: logged), -1 if the directory cannot be used (logged).
 */
int robotd_startup(const struct robotd_config *c, const struct robotd_job_options *o);

/* ---- the loop ------------------------------------------------------------------------------ */

/** How jobs run: on a thread in the daemon (robotd_worker), simulated in the tests. */
struct robotd_jobs {
	void *ctx;
	/** Start a job in the background: 0, or -1 if it cannot start. */
	int (*start)(void *ctx, int kind);
	/** 1 once the job has finished (@p out filled), else 0. */
	int (*poll)(void *ctx, struct robotd_outcome *out);
};

/** Time, as the loop sees it (the GPIO handle has its own, the same in the daemon). */
struct robotd_clock {
	void *ctx;
	uint32_t (*now_ms)(void *ctx);
	void (*sleep_ms)(void *ctx, int ms); /* without GPIO; a signal may end it early */
};

/** The monotonic clock and nanosleep(). */
struct robotd_clock robotd_clock_real(void);

/** The loop: LED patterns, button events and signals to jobs. */
struct robotd_loop {
	const struct robotd_config *cfg;
	const struct robotd_log *log;
	struct catacal_gpio *gpio; /* the button and the LED, or NULL (--no-gpio) */
	struct robotd_jobs jobs;
	struct robotd_clock clock;
	struct robotd_flags *flags;
	int installed;		    /* a set is installed: idle is a heartbeat, else slow */
	int once;		    /* 0: run until stopped; else the enum robotd_job_kind to
				       run once, then return */
	int tick_ms;		    /* longest wait between looks at the flags; 100 */
	struct robotd_outcome last; /* out: the last job's outcome */
	int jobs_done;		    /* out: jobs finished */
};

/**
 * Run until flags->stop (waiting for a running job to end first), or until the one job
 * of @p l->once has ended. The LED is off when it returns.
 * @return 0 (stopped, or the once job succeeded), 1 (the once job failed), or -1 (the
 *         GPIO lines failed: logged).
 */
int robotd_loop_run(struct robotd_loop *l);

/** Jobs on a thread of their own (the daemon's robotd_jobs). */
struct robotd_worker;

/** A worker for @p c and @p o (both must outlive it); NULL if out of memory. */
struct robotd_worker *robotd_worker_new(const struct robotd_config *c,
					const struct robotd_job_options *o);
/** Wait for a running job, then free @p w (NULL is fine). */
void robotd_worker_free(struct robotd_worker *w);
/** The robotd_jobs of @p w. */
struct robotd_jobs robotd_worker_jobs(struct robotd_worker *w);

#endif /* CATACAL_FIRMWARE_ROBOTD_H */
