/*
 * One job of catacal-robotd, stage by stage: capture, detection, calibration, acceptance,
 * tables, install (or a revert). Each stage logs what it found; a failure names its stage
 * and what to try, and leaves the installed set as it was.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "host.h"
#include "catacal/robotd.h"

#define DEG	       (180.0 / 3.14159265358979323846)
#define LOCK_WAIT_MS   5000
#define FAILED_CAPTURE "failed-capture.pgm"

/* ---- the log ------------------------------------------------------------------------------ */

void robotd_log(const struct robotd_log *l, int prio, const char *fmt, ...)
{
	static const char *const level[] = {"", "", "", "error", "warning", "notice", "info"};
	char line[1024], stamp[32];
	struct timespec ts;
	struct tm tm;
	va_list ap;
	int n;

	if (!l || !l->f)
		return;
	clock_gettime(CLOCK_REALTIME, &ts);
	localtime_r(&ts.tv_sec, &tm);
	strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S", &tm);
	if (prio < ROBOTD_ERR || prio > ROBOTD_INFO)
		prio = ROBOTD_ERR;
	/* journald takes a leading "<N>" as the priority */
	if (l->journal)
		n = snprintf(line, sizeof line, "<%d>%s.%03ld %s: ", prio, stamp,
			     ts.tv_nsec / 1000000L, level[prio]);
	else
		n = snprintf(line, sizeof line, "%s.%03ld %s: ", stamp, ts.tv_nsec / 1000000L,
			     level[prio]);
	va_start(ap, fmt);
	vsnprintf(line + n, sizeof line - (size_t)n - 1, fmt, ap);
	va_end(ap);
	strcat(line, "\n");
	fputs(line, l->f); /* one call per line: lines of two threads do not mix */
	fflush(l->f);
}

const char *robotd_stage_name(int stage)
{
	static const char *const names[] = {"ok",	   "camera",	 "detection",
					    "calibration", "acceptance", "tables",
					    "install",	   "revert",	 "stopped",
					    "poor fit"};

	return stage >= 0 && stage <= ROBOTD_STAGE_POOR_FIT ? names[stage] : "unknown";
}

static double now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int fail(struct robotd_outcome *out, int stage, int rc, const char *hint, const char *fmt,
		...) __attribute__((format(printf, 5, 6)));

static int fail(struct robotd_outcome *out, int stage, int rc, const char *hint, const char *fmt,
		...)
{
	va_list ap;

	out->stage = stage;
	out->rc = rc ? rc : CATACAL_E_INVAL;
	va_start(ap, fmt);
	vsnprintf(out->msg, sizeof out->msg, fmt, ap);
	va_end(ap);
	snprintf(out->hint, sizeof out->hint, "%s", hint ? hint : "");
	return stage;
}

static int stopping(const struct robotd_job_options *o)
{
	return o->flags && o->flags->stop;
}

/* ---- stage 1: the frames ------------------------------------------------------------------- */

static int capture(const struct robotd_config *c, const struct robotd_job_options *o,
		   struct catacal_image *img, struct catacal_diag *diag)
{
	struct catacal_grab_info info;
	catacal_grab *g;
	int rc, i;

	if (c->file_source) {
		/* test and bring-up source: every "frame" is the image in the file, as it is now */
		rc = catacal_image_read(c->device, CATACAL_WANT_GREY8, 0, img, diag);
		if (rc)
			return rc;
		if (c->grab.width &&
		    (img->width != c->grab.width || img->height != c->grab.height)) {
			snprintf(diag->msg, sizeof diag->msg,
				 "file:%s is %dx%d, but the configuration says size = %dx%d",
				 c->device, img->width, img->height, c->grab.width, c->grab.height);
			catacal_image_free(img);
			return CATACAL_E_GRAB_SIZE;
		}
		robotd_log(o->log, ROBOTD_INFO,
			   "camera: file:%s, %dx%d (a test source: skip and "
			   "average do not apply)",
			   c->device, img->width, img->height);
		return CATACAL_OK;
	}
	rc = catacal_grab_open(c->device, &g, diag);
	if (rc)
		return rc;
	for (i = 0; i < c->ncontrols; i++) {
		int64_t actual;

		rc = catacal_grab_set_control(g, c->control_name[i], c->control_value[i], &actual,
					      diag);
		if (rc)
			goto out;
	}
	rc = catacal_grab_configure(g, &c->grab, diag);
	if (rc == CATACAL_OK)
		rc = catacal_grab_start(g, diag);
	if (rc)
		goto out;
	catacal_grab_get_info(g, &info);
	rc = catacal_image_alloc(img, CATACAL_PIXFMT_GREY8, info.width, info.height);
	if (rc) {
		snprintf(diag->msg, sizeof diag->msg, "camera: out of memory");
		goto out;
	}
	rc = catacal_grab_average(g, c->average, img, diag);
	if (rc) {
		catacal_image_free(img);
		goto out;
	}
	catacal_grab_get_info(g, &info);
	robotd_log(o->log, ROBOTD_INFO,
		   "camera: %s (%s, %s): %dx%d %s, %d frame%s averaged after %d skipped (%lu "
		   "corrupt dropped)",
		   info.device, info.card, info.driver, info.width, info.height, info.fourcc_text,
		   c->average, c->average == 1 ? "" : "s", c->grab.skip, info.corrupted);
out:
	catacal_grab_close(g);
	return rc;
}

/* ---- the writers of the set ----------------------------------------------------------------- */

struct points_obj {
	const struct catacal_chain *ch;
	int width, height;
};

/* the calibration: the single-viewpoint record, or the quasi-central one (x->has_quasi) */
struct params_obj {
	struct catacal_params p;
	struct catacal_params_quasi x;
};

/* a table and the model that built it (the quasi-central model's tables are version 2) */
struct lut_obj {
	const struct catacal_lut *lut;
	const struct catacal_quasi *q;
};

static int write_params(const char *path, const void *obj, struct catacal_diag *diag)
{
	const struct params_obj *p = obj;

	return catacal_params_write_quasi(path, &p->p, &p->x, diag);
}

static int write_lut(const char *path, const void *obj, struct catacal_diag *diag)
{
	const struct lut_obj *l = obj;

	return catacal_lut_write_quasi(path, l->lut, l->q, diag);
}

/*
 * The reprojection errors of the quasi-central model @p q over the chain's points (the
 * chain's c->res are the single-viewpoint fit's). @return CATACAL_OK or the projection's
 * code for the first point that does not project.
 */
static int quasi_residuals(const struct catacal_chain *ch, const struct catacal_quasi *q,
			   struct catacal_residuals *res)
{
	double sum = 0.0, sum2 = 0.0;
	int i, rc;

	memset(res, 0, sizeof *res);
	for (i = 0; i < ch->n; i++) {
		double px[2], e;

		rc = catacal_quasi_project(q, ch->pts[i].pw, px);
		if (rc)
			return rc;
		e = hypot(px[0] - ch->pts[i].px[0], px[1] - ch->pts[i].px[1]);
		sum += e;
		sum2 += e * e;
		if (e > res->max_px) {
			res->max_px = e;
			res->worst = i;
		}
	}
	res->points = ch->n;
	if (ch->n > 0) {
		res->mean_px = sum / ch->n;
		res->rms_px = sqrt(sum2 / ch->n);
	}
	return CATACAL_OK;
}

static int write_points(const char *path, const void *obj, struct catacal_diag *diag)
{
	const struct points_obj *p = obj;

	return catacal_points_write(path, p->width, p->height, p->ch->pts, p->ch->n, diag);
}

static int write_pgm(const char *path, const void *obj, struct catacal_diag *diag)
{
	return catacal_pnm_write(path, obj, diag);
}

/* Keep the image of a failed attempt for the user to look at. */
static void save_failed(const struct robotd_config *c, const struct robotd_job_options *o,
			const struct catacal_image *img)
{
	struct catacal_diag diag;
	char path[ROBOTD_PATH_MAX + 32];

	if (!c->save_capture || o->dry_run || !img->data)
		return;
	snprintf(path, sizeof path, "%s/%s", c->install_dir, FAILED_CAPTURE);
	if (install_prepare(c->install_dir, &diag) || catacal_pnm_write(path, img, &diag))
		robotd_log(o->log, ROBOTD_WARNING, "could not keep the failed capture: %s",
			   diag.msg);
	else
		robotd_log(o->log, ROBOTD_INFO,
			   "the failed capture is %s: 'catacal-calib --pattern %s --overlay "
			   "overlay.ppm %s' shows what was found",
			   path, c->pattern_path, path);
}

/* ---- the job ------------------------------------------------------------------------------- */

static const char hint_camera[] =
    "check the camera's cable and 'device' in the configuration ('catacal-grab -d DEVICE "
    "--list' shows what it offers); is another program using the camera?";
static const char hint_detect[] =
    "is the pattern wrapped around the mirror's glass, evenly lit, sharp, and did the robot "
    "stay still? Does 'pattern' in the configuration describe the printed one?";
static const char hint_aspect[] =
    "the pixel aspect could not be measured on the mirror rim: is the rim in the image, "
    "against a darker mount? Or give 'aspect = A' (1 for square pixels)";
static const char hint_solve[] =
    "the points found do not fit the camera model: check 'pattern' (diameter, numbers of "
    "lines, spacing) and what was detected (the overlay of the failed capture)";
static const char hint_accept[] =
    "check that the pattern lies flat on the glass without wrinkles, that nothing moved "
    "during the capture and that the image is sharp, then try again; relax the threshold in "
    "the configuration only if this camera cannot do better";
static const char hint_poor_fit[] =
    "the camera model does not explain what the camera sees: straighten the mirror on its "
    "mount (it must sit square above the lens, on its axis), check that the printed pattern "
    "is the one in 'pattern' (diameter, spacing, line counts), or measure the pixel aspect "
    "(aspect = rim); then calibrate again";
static const char hint_tables[] =
    "check the view's options in the configuration against this camera (catacal-lut --help)";
static const char hint_install[] =
    "is install_dir on a writable file system with free space? The installed calibration is "
    "unchanged";

int robotd_calibrate(const struct robotd_config *c, const struct robotd_job_options *o,
		     struct robotd_outcome *out)
{
	struct catacal_image img = {0};
	struct catacal_chain *ch = NULL;
	struct params_obj params;
	struct catacal_quasi quasi;
	struct catacal_residuals res;
	struct catacal_lut luts[ROBOTD_MAX_VIEWS];
	struct lut_obj lobj[ROBOTD_MAX_VIEWS];
	struct install_item items[ROBOTD_MAX_VIEWS + 3];
	char names[ROBOTD_MAX_VIEWS][ROBOTD_LABEL_MAX + 4];
	struct points_obj pobj;
	struct install_gen gen;
	struct catacal_diag diag;
	double t0 = now_s(), xi, gamma;
	int rc, i, n = 0, lock = -1;

	memset(out, 0, sizeof *out);
	memset(luts, 0, sizeof luts);
	diag.msg[0] = '\0';
	out->kind = ROBOTD_JOB_CALIBRATE;
	robotd_log(o->log, ROBOTD_NOTICE, "calibrating%s", o->dry_run ? " (dry run)" : "");

	/* Stage 1: the image */
	rc = capture(c, o, &img, &diag);
	if (rc) {
		fail(out, ROBOTD_STAGE_CAMERA, rc, hint_camera, "%s", diag.msg);
		goto done;
	}
	if (stopping(o)) {
		fail(out, ROBOTD_STAGE_STOPPED, CATACAL_E_INVAL, "", "stopped after the capture");
		goto done;
	}

	/* Stages 2 and 3: the pattern's points, the solver chain, the validation (which only
	   reports) and catacal-calib's acceptance (catacal/chain.h), judged below */
	rc = catacal_calibrate_image(&img, &c->pattern, &c->chain, &ch, &diag);
	if (!ch) {
		fail(out, ROBOTD_STAGE_DETECT, CATACAL_E_NOMEM, "", "out of memory");
		goto done;
	}
	if (rc && ch->stage <= CATACAL_CHAIN_REDETECT) {
		if (ch->detect_step == CATACAL_CHAIN_ASPECT)
			fail(out, ROBOTD_STAGE_DETECT, rc, hint_aspect, "aspect = rim: %s",
			     diag.msg);
		else
			fail(out, ROBOTD_STAGE_DETECT, rc, hint_detect, "%s%s", diag.msg,
			     ch->detect_step == CATACAL_CHAIN_REDETECT ? " (detected again with the "
									 "aspect measured on the rim)"
								       : "");
		save_failed(c, o, &img);
		goto done;
	}
	if (c->chain.aspect_rim)
		robotd_log(o->log, ROBOTD_INFO, "aspect: %.6f, measured on the mirror rim",
			   ch->aspect);
	out->points = ch->n;
	{
		char line[256];

		robotd_log(o->log, ROBOTD_INFO, "detection: %s",
			   catacal_detect_describe(ch->det, line, sizeof line));
	}
	if (rc && ch->stage == CATACAL_CHAIN_SOLVE) {
		fail(out, ROBOTD_STAGE_SOLVE, rc, hint_solve, "%s", diag.msg);
		save_failed(c, o, &img);
		goto done;
	}
	if (ch->xval_note[0])
		robotd_log(o->log, ROBOTD_WARNING, "%s", ch->xval_note);
	if (ch->jk_note[0])
		robotd_log(o->log, ROBOTD_WARNING, "%s", ch->jk_note);
	/* the calibration: the single-viewpoint model, or the quasi-central one its F-test and
	   the acceptance kept (a tilted mirror, chain option mirror_c_mm) */
	catacal_chain_params_quasi(ch, img.width, img.height, &params.p, &params.x);
	catacal_params_quasi_model(&params.p, &params.x, &quasi);
	res = ch->res;
	if (params.x.has_quasi) {
		rc = quasi_residuals(ch, &quasi, &res);
		if (rc) {
			fail(out, ROBOTD_STAGE_SOLVE, rc, hint_solve,
			     "the quasi-central model does not image point %d: %s", res.worst,
			     catacal_strerror(rc));
			save_failed(c, o, &img);
			goto done;
		}
		robotd_log(o->log, ROBOTD_INFO,
			   "calibration: quasi-central model: the mirror is tilted %.3f deg towards "
			   "azimuth %.1f deg, pinhole offset (%.3f, %.3f) mm (foci %g mm apart; "
			   "F-test p = %.3g; the single-viewpoint model alone: RMS %.4f px)",
			   hypot(quasi.tilt[0], quasi.tilt[1]) * DEG,
			   atan2(-quasi.tilt[0], quasi.tilt[1]) * DEG, quasi.pinhole[0],
			   quasi.pinhole[1], quasi.c_mm, ch->qrep.p_value, ch->res.rms_px);
	} else if (ch->quasi_tried && ch->quasi_rc != CATACAL_OK) {
		robotd_log(o->log, ROBOTD_WARNING, "calibration: the mirror tilt fit failed: %s",
			   catacal_strerror(ch->quasi_rc));
	}
	out->rms_px = res.rms_px;
	out->max_px = res.max_px;
	catacal_model_to_unified(&params.p.model, &xi, &gamma);
	robotd_log(o->log, ROBOTD_INFO,
		   "calibration: u0 %.3f px, v0 %.3f px, k %.4f, alpha %.2f px (xi %.5f, gamma "
		   "%.2f px), Delta (%.3f, %.3f, %.3f) mm, psi %.3f deg",
		   params.p.model.u0, params.p.model.v0, params.p.model.k, params.p.model.alpha, xi,
		   gamma, params.p.model.dx, params.p.model.dy, params.p.model.dz,
		   params.p.model.psi * DEG);
	robotd_log(o->log, ROBOTD_INFO,
		   "calibration: reprojection RMS %.4f px, max %.4f px over %d points%s",
		   res.rms_px, res.max_px, res.points,
		   ch->has_xval ? "" : "; no cross-validation");
	if (ch->has_xval)
		robotd_log(
		    o->log, ROBOTD_INFO,
		    "calibration: cross-validation (fit %d, test %d, %d times): mean test error "
		    "%.4f px, largest %.4f px%s",
		    ch->xv.fit_points, ch->xv.test_points, ch->xv.repetitions, ch->xv.mean_test_px,
		    ch->xv.max_test_px,
		    params.x.has_quasi ? " (of the single-viewpoint model, not the quasi-central "
					 "one kept)"
				       : "");

	/* Stage 4: good enough? */
	if (ch->n < c->min_points)
		fail(out, ROBOTD_STAGE_ACCEPT, CATACAL_E_RANGE, hint_accept,
		     "%d points detected, fewer than min_points = %d", ch->n, c->min_points);
	else if (res.rms_px > c->max_rms_px)
		fail(out, ROBOTD_STAGE_ACCEPT, CATACAL_E_RANGE, hint_accept,
		     "reprojection RMS %.4f px is above max_rms_px = %g", res.rms_px,
		     c->max_rms_px);
	else if (res.max_px > c->max_error_px)
		fail(out, ROBOTD_STAGE_ACCEPT, CATACAL_E_RANGE, hint_accept,
		     "largest reprojection error %.4f px (line %d, circle %d) is above "
		     "max_error_px = "
		     "%g",
		     res.max_px, ch->pts[res.worst].line, ch->pts[res.worst].circle,
		     c->max_error_px);
	else if (c->max_crossval_px > 0 && !ch->has_xval)
		fail(out, ROBOTD_STAGE_ACCEPT, CATACAL_E_RANGE, hint_accept,
		     "max_crossval_px = %g is set but there is no cross-validation (%s)",
		     c->max_crossval_px, ch->xval_note[0] ? ch->xval_note : "crossval = N,0");
	else if (c->max_crossval_px > 0 && params.x.has_quasi)
		/* the chain cross-validates the single-viewpoint model only: no figure to judge */
		fail(out, ROBOTD_STAGE_ACCEPT, CATACAL_E_RANGE, hint_accept,
		     "max_crossval_px = %g is set, but the cross-validation is of the "
		     "single-viewpoint model and the calibration kept is the quasi-central one "
		     "(mirror_c_mm): set max_crossval_px = 0 to calibrate a tilted mirror",
		     c->max_crossval_px);
	else if (c->max_crossval_px > 0 && ch->xv.mean_test_px > c->max_crossval_px)
		fail(out, ROBOTD_STAGE_ACCEPT, CATACAL_E_RANGE, hint_accept,
		     "cross-validation test error %.4f px is above max_crossval_px = %g",
		     ch->xv.mean_test_px, c->max_crossval_px);
	/* the acceptance rule of catacal-calib: plausible, and a fit that explains the data */
	if (!out->stage) {
		rc = ch->accept_rc;
		if (ch->fit.tested)
			robotd_log(o->log, ROBOTD_INFO,
				   "calibration: goodness of fit: residual %.4f px, measurement noise "
				   "%.4f px, %.3g times the noise, p = %.3g",
				   ch->fit.rms_px, ch->fit.noise_px, ch->fit.ratio, ch->fit.p_value);
		else if (ch->fit_note[0])
			robotd_log(o->log, ROBOTD_WARNING, "calibration: %s", ch->fit_note);
		if (rc == CATACAL_E_SOLVE_POOR_FIT)
			fail(out, ROBOTD_STAGE_POOR_FIT, rc, hint_poor_fit, "%s", ch->verdict_msg);
		else if (rc)
			fail(out, ROBOTD_STAGE_ACCEPT, rc, hint_solve, "%s", ch->verdict_msg);
	}
	if (out->stage) {
		save_failed(c, o, &img);
		goto done;
	}

	/* Stage 5: the tables (of the quasi-central model: every ray traced) */
	for (i = 0; i < c->nviews; i++) {
		const struct robotd_view *v = &c->views[i];
		struct catacal_lut_source src = v->src;
		size_t k, cells, outside = 0;

		src.width = img.width;
		src.height = img.height;
		rc = catacal_lut_source_check(&src);
		if (rc == CATACAL_OK)
			rc = catacal_lut_make_quasi(&quasi, &src, &v->view, &luts[i]);
		if (rc) {
			fail(out, ROBOTD_STAGE_TABLES, rc, hint_tables,
			     "view '%s' (%s, %dx%d frames): %s", v->label,
			     catacal_view_kind_name(v->view.kind), img.width, img.height,
			     catacal_strerror(rc));
			goto done;
		}
		cells = (size_t)luts[i].width * (size_t)luts[i].height;
		for (k = 0; k < cells; k++)
			outside += luts[i].entries[k] == CATACAL_LUT_OUTSIDE;
		robotd_log(o->log, ROBOTD_INFO,
			   "table: %s.lut, %s %dx%d, %.1f %% outside the mirror%s", v->label,
			   catacal_view_kind_name(v->view.kind), luts[i].width, luts[i].height,
			   100.0 * (double)outside / (double)cells,
			   params.x.has_quasi ? " (quasi-central model, table format 2)" : "");
		if (outside == cells)
			robotd_log(
			    o->log, ROBOTD_WARNING,
			    "view '%s' shows nothing: every pixel is outside the mirror or the "
			    "frame (check its options)",
			    v->label);
	}

	/* Stage 6: the set, installed atomically */
	items[n++] = (struct install_item){"camera.params", write_params, &params};
	for (i = 0; i < c->nviews; i++) {
		snprintf(names[i], sizeof names[i], "%s.lut", c->views[i].label);
		lobj[i].lut = &luts[i];
		lobj[i].q = &quasi;
		items[n++] = (struct install_item){names[i], write_lut, &lobj[i]};
	}
	pobj.ch = ch;
	pobj.width = img.width;
	pobj.height = img.height;
	items[n++] = (struct install_item){"points.txt", write_points, &pobj};
	if (c->save_capture)
		items[n++] = (struct install_item){"capture.pgm", write_pgm, &img};
	if (o->dry_run) {
		snprintf(out->msg, sizeof out->msg,
			 "dry run: would install %d files (camera.params, "
			 "%d tables) into %s",
			 n, c->nviews, c->install_dir);
		robotd_log(o->log, ROBOTD_NOTICE, "%s", out->msg);
		goto done;
	}
	if (stopping(o)) {
		fail(out, ROBOTD_STAGE_STOPPED, CATACAL_E_INVAL, "",
		     "stopped before installing: the installed calibration is unchanged");
		goto done;
	}
	rc = install_prepare(c->install_dir, &diag);
	if (rc == CATACAL_OK)
		rc = install_lock(c->install_dir, LOCK_WAIT_MS, &lock, &diag);
	if (rc == CATACAL_OK)
		rc = install_commit(c->install_dir, items, n, -1, &gen, &diag);
	install_unlock(lock);
	if (rc) {
		fail(out, ROBOTD_STAGE_INSTALL, rc, hint_install, "%s", diag.msg);
		goto done;
	}
	snprintf(out->gen, sizeof out->gen, "%s", gen.name);
	snprintf(out->msg, sizeof out->msg, "installed %s/%s (%d files; previous: %s)",
		 c->install_dir, gen.name, gen.nfiles, gen.previous[0] ? gen.previous : "none");

done:
	out->seconds = now_s() - t0;
	if (out->stage == ROBOTD_STAGE_OK)
		robotd_log(o->log, ROBOTD_NOTICE, "calibration succeeded in %.2f s: %s",
			   out->seconds, out->msg);
	else
		robotd_log(o->log, out->stage == ROBOTD_STAGE_STOPPED ? ROBOTD_NOTICE : ROBOTD_ERR,
			   "calibration failed at the %s stage after %.2f s: %s%s%s",
			   robotd_stage_name(out->stage), out->seconds, out->msg,
			   out->hint[0] ? ". Try: " : "", out->hint);
	for (i = 0; i < ROBOTD_MAX_VIEWS; i++)
		catacal_lut_free(&luts[i]);
	catacal_chain_free(ch);
	catacal_image_free(&img);
	return out->stage;
}

int robotd_revert(const struct robotd_config *c, const struct robotd_job_options *o,
		  struct robotd_outcome *out)
{
	struct install_gen g;
	struct catacal_diag diag;
	double t0 = now_s();
	int rc, lock = -1;

	memset(out, 0, sizeof *out);
	out->kind = ROBOTD_JOB_REVERT;
	robotd_log(o->log, ROBOTD_NOTICE, "reverting to the previous calibration%s",
		   o->dry_run ? " (dry run)" : "");
	if (o->dry_run) {
		rc = install_current(c->install_dir, &g, &diag);
		if (rc == CATACAL_OK && !g.previous[0])
			rc = catacal__diag_set(&diag, CATACAL_E_NOENT,
					      "%s has no previous calibration", g.name);
		if (rc == CATACAL_OK)
			snprintf(out->msg, sizeof out->msg, "dry run: would revert from %s to %s",
				 g.name, g.previous);
	} else {
		rc = install_lock(c->install_dir, LOCK_WAIT_MS, &lock, &diag);
		if (rc == CATACAL_OK)
			rc = install_revert(c->install_dir, -1, &g, &diag);
		install_unlock(lock);
		if (rc == CATACAL_OK) {
			snprintf(out->gen, sizeof out->gen, "%s", g.name);
			snprintf(out->msg, sizeof out->msg,
				 "reverted to %s (installed %s); a long press again returns to %s",
				 g.name, g.created, g.previous);
		}
	}
	if (rc)
		fail(out, ROBOTD_STAGE_REVERT, rc,
		     rc == CATACAL_E_NOENT ? "there is nothing to go back to: calibrate (a click)"
					   : "the previous set cannot be used: calibrate again (a "
					     "click)",
		     "%s", diag.msg);
	out->seconds = now_s() - t0;
	if (out->stage == ROBOTD_STAGE_OK)
		robotd_log(o->log, ROBOTD_NOTICE, "%s", out->msg);
	else
		robotd_log(o->log, ROBOTD_ERR, "revert failed: %s. Try: %s", out->msg, out->hint);
	return out->stage;
}

int robotd_startup(const struct robotd_config *c, const struct robotd_job_options *o)
{
	struct install_gen g;
	struct catacal_diag diag;
	int rc, lock = -1, removed = 0;

	if (!o->dry_run) {
		rc = install_prepare(c->install_dir, &diag);
		if (rc) {
			robotd_log(o->log, ROBOTD_ERR, "install_dir: %s", diag.msg);
			return -1;
		}
		rc = install_lock(c->install_dir, LOCK_WAIT_MS, &lock, &diag);
		if (rc == CATACAL_OK)
			rc = install_cleanup(c->install_dir, &removed, &diag);
		install_unlock(lock);
		if (rc)
			robotd_log(o->log, ROBOTD_WARNING, "cleaning %s: %s", c->install_dir,
				   diag.msg);
		else if (removed)
			robotd_log(o->log, ROBOTD_NOTICE,
				   "removed %d entr%s an interrupted install or revert left in %s",
				   removed, removed == 1 ? "y" : "ies", c->install_dir);
	}
	rc = install_current(c->install_dir, &g, &diag);
	if (rc == CATACAL_OK) {
		robotd_log(o->log, ROBOTD_INFO, "installed: %s/%s (%s, %d files; previous: %s)",
			   c->install_dir, g.name, g.created, g.nfiles,
			   g.previous[0] ? g.previous : "none");
		return 1;
	}
	if (rc == CATACAL_E_NOENT)
		robotd_log(o->log, ROBOTD_NOTICE,
			   "no calibration installed yet in %s: a click (or SIGUSR1) calibrates",
			   c->install_dir);
	else
		robotd_log(o->log, ROBOTD_ERR,
			   "the installed calibration is damaged: %s; calibrate again (a click) or "
			   "revert (a long press)",
			   diag.msg);
	return 0;
}
