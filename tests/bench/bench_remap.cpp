/*
 * Unwarping speed in one run: catacal's tables and kernels beside OpenCV 4
 * (cv::omnidir::initUndistortRectifyMap; cv::remap with CV_16SC2 and CV_32FC1 maps;
 * cv::cvtColor first for YUYV) and beside the practical limit of a table-driven remap,
 * a plain gather loop out[i] = src[idx[i]] (1, 3 or 4 bytes) over the same table. Every
 * figure is a median over rounds that visit all the contenders in turn, so a machine
 * that slows down mid-run slows them all: compare ratios within one run. Beside every
 * time, the instructions the kernel executes per output pixel (valgrind
 * --tool=callgrind on this program, one kernel per run), which do not depend on the
 * machine's load.
 *
 * Loop alignment: the plain gathers here and the remap kernels (src/core/remap*.c) are
 * both compiled with -falign-loops=32 (Makefile: REMAP_ALIGN), so neither side gains
 * from where its loop happens to start.
 *
 *   bench_remap              the tables (make bench)
 *   bench_remap --one NAME   run one kernel ONE_RUNS times (what callgrind measures)
 *   bench_remap --ir [S]     the instruction counts only (make bench-ir), of the 640x480
 *                            groups (those containing S)
 *   bench_remap --groups S   only the kernels whose group ("640x480 grey8 nearest") contains
 *                            S: their times, counts, targets (no table builds, no threads)
 *   bench_remap --memory     the nearest kernels against the stream floor (table in, output
 *                            out, no source read) and memcpy's bandwidth
 *   bench_remap --threads    the thread pool's figures only: the 2-thread speed-up and
 *                            the per-frame overhead, printed only when the machine was
 *                            quiet (other processes used <= 0.1 cores in the second
 *                            before and during the run, from /proc/stat); exit 3 when not
 *   CATACAL_BENCH_NO_CALLGRIND=1 bench_remap   the times only
 */
#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <unistd.h>

#include "bench.h"
#include "catacal.h"

static const double DEG = M_PI / 180.0;

/* the paper's mirror seen by a camera of the given width (640: DESIGN.md 5) */
static catacal_model model_for(int width)
{
	catacal_model m;
	double s = width / 640.0;

	catacal_model_default(&m);
	m.u0 = 319.68 * s;
	m.v0 = 235.86 * s;
	m.alpha = 391.44 * s;
	return m;
}

static catacal_view pano_view()
{
	catacal_view v;

	v.kind = CATACAL_VIEW_PANO;
	catacal_view_pano_default(&v.u.pano);
	v.u.pano.height = 360;
	return v;
}

static catacal_view persp_view()
{
	catacal_view v;

	v.kind = CATACAL_VIEW_PERSPECTIVE;
	catacal_view_perspective_default(&v.u.perspective);
	v.u.perspective.pitch = -25 * DEG;
	v.u.perspective.yaw = 30 * DEG;
	return v;
}

/* the plain gathers: the loops any table-driven remap is bounded by */
__attribute__((noinline)) static void plain_gather(const uint8_t *src, const int32_t *idx,
                                                   uint8_t *out, size_t n)
{
	for (size_t i = 0; i < n; i++)
		out[i] = src[idx[i]];
}

__attribute__((noinline)) static void plain_gather4(const uint8_t *src, const int32_t *idx,
                                                    uint8_t *out, size_t n)
{
	for (size_t i = 0; i < n; i++, out += 4)
		memcpy(out, src + 4 * (size_t)idx[i], 4);
}

/* the floors under any remap that reads a 4-byte table entry per pixel and writes the
 * pixel: the table streamed in, the output streamed out, no source read at all */
__attribute__((noinline)) static void stream_floor(const int32_t *idx, uint8_t *out, size_t n)
{
	for (size_t i = 0; i < n; i++)
		out[i] = (uint8_t)idx[i];
}

__attribute__((noinline)) static void stream_floor4(const int32_t *idx, uint8_t *out, size_t n)
{
	for (size_t i = 0; i < n; i++, out += 4)
		memcpy(out, &idx[i], 4);
}

__attribute__((noinline)) static void plain_gather3(const uint8_t *src, const int32_t *idx,
                                                    uint8_t *out, size_t n)
{
	for (size_t i = 0; i < n; i++, out += 3) {
		const uint8_t *p = src + 3 * (size_t)idx[i];

		out[0] = p[0];
		out[1] = p[1];
		out[2] = p[2];
	}
}

static catacal_view ground_view()
{
	catacal_view v;

	v.kind = CATACAL_VIEW_GROUND;
	catacal_view_ground_default(&v.u.ground);
	return v;
}

/* ---- OpenCV's description of the same views ------------------------------------------- */

/* Mei's frame is R_c turned by diag(1, -1, -1) (DESIGN.md 3) */
static const cv::Matx33d M(1, 0, 0, 0, -1, 0, 0, 0, -1);

static void omnidir_camera(const catacal_model &m, cv::Mat &K, cv::Mat &D, cv::Mat &xi)
{
	double x, g;

	catacal_model_to_unified(&m, &x, &g);
	K = (cv::Mat_<double>(3, 3) << g, 0, m.u0, 0, -g * m.aspect, m.v0, 0, 0, 1);
	D = cv::Mat::zeros(1, 4, CV_64F);
	xi = (cv::Mat_<double>(1, 1) << x);
}

/*
 * RECTIFY_CYLINDRICAL maps column j, row i to (cos theta, sin theta, h) with
 * (theta, h, 1) = P^-1 (j, i, 1), then turns it by R^-1: theta = azimuth, h = tan(elev)
 * and R = M give catacal's cylindrical panorama exactly.
 */
static void omnidir_pano(const catacal_view_pano &p, int h, cv::Mat &R, cv::Mat &P)
{
	double tmax = tan(p.elev_max), tmin = tan(p.elev_min);
	double a = -p.azimuth_range / p.width, b = p.azimuth_start + 0.5 * a;
	double c = -(tmax - tmin) / h, d = tmax + 0.5 * c;

	R = cv::Mat(M);
	P = (cv::Mat_<double>(3, 3) << 1 / a, 0, -b / a, 0, 1 / c, -d / c, 0, 0, 1);
}

/* RECTIFY_PERSPECTIVE: ray = (P R)^-1 (j, i, 1) = R^-1 (a, b, 1), so R^-1 = M [r d f] */
static void omnidir_persp(const catacal_view_perspective &p, cv::Mat &R, cv::Mat &P)
{
	double cy = cos(p.yaw), sy = sin(p.yaw), cp = cos(p.pitch), sp = sin(p.pitch);
	double cr = cos(p.roll), sr = sin(p.roll), f = 0.5 * p.width / tan(0.5 * p.hfov);
	cv::Vec3d fwd(cp * cy, cp * sy, sp), r0(sy, -cy, 0), d0 = fwd.cross(r0);
	cv::Vec3d right = cr * r0 + sr * d0, down = cr * d0 - sr * r0;
	cv::Matx33d axes(right[0], down[0], fwd[0], right[1], down[1], fwd[1], right[2], down[2],
	                 fwd[2]);

	R = cv::Mat((M * axes).t());
	P = (cv::Mat_<double>(3, 3) << f, 0, 0.5 * (p.width - 1), 0, f, 0.5 * (p.height - 1), 0,
	     0, 1);
}

/*
 * The ground view's rays are affine in the output position too, ray = A (j, i, 1) with
 * A = [dx dy o] (catacal_view_ray() at (0, 0), (1, 0), (0, 1)): a pinhole camera whose
 * P R is (M A)^-1; RECTIFY_PERSPECTIVE with R = I and that P.
 */
static void omnidir_ground(const catacal_view &v, cv::Mat &R, cv::Mat &P)
{
	double r00[3], r10[3], r01[3];

	catacal_view_ray(&v, 0, 0, r00);
	catacal_view_ray(&v, 1, 0, r10);
	catacal_view_ray(&v, 0, 1, r01);
	cv::Matx33d A(r10[0] - r00[0], r01[0] - r00[0], r00[0], r10[1] - r00[1], r01[1] - r00[1],
	              r00[1], r10[2] - r00[2], r01[2] - r00[2], r00[2]);

	R = cv::Mat(cv::Matx33d::eye());
	P = cv::Mat((M * A).inv());
}

/* largest distance between a catacal table and OpenCV's float maps of the same view */
static double agreement(const catacal_lut &lut, const cv::Mat &mx, const cv::Mat &my, long *n)
{
	double worst = 0;

	*n = 0;
	for (int y = 0; y < lut.height; y++)
		for (int x = 0; x < lut.width; x++) {
			double px[2];

			if (!catacal_lut_decode(&lut, lut.entries[(size_t)y * lut.width + x], px))
				continue;
			worst = std::max(worst, std::hypot(px[0] - mx.at<float>(y, x),
			                                   px[1] - my.at<float>(y, x)));
			(*n)++;
		}
	return worst;
}

/* ---- contenders ---------------------------------------------------------------------- */

struct kernel {
	std::string name;
	std::string group;
	std::function<void()> run;
	std::vector<double> t;
};

struct scene {
	int sw, sh;
	catacal_model m;
	catacal_lut lut;
	cv::Mat grey, rgb, yuyv, out_grey, out_rgb, yuyv_grey, yuyv_rgb, rgbx, out_rgbx, out_yuyv;
	cv::Mat map1_lin, map2_lin, map1_nn, mapx, mapy;
	std::vector<int32_t> idx; /* nearest pixel's index, y width + x */
	catacal_image cs_grey, cs_rgb, cs_yuyv, cd_grey, cd_rgb, cs_rgbx, cd_rgbx, cd_yuyv;
};

static void wrap(catacal_image *v, cv::Mat &mat, catacal_pixfmt fmt, int w)
{
	if (catacal_image_view(v, fmt, w, mat.rows, (int)mat.step, mat.data) != CATACAL_OK)
		abort();
}

static void scene_make(scene &s, int sw)
{
	catacal_lut_source src;
	catacal_view v = pano_view();
	cv::RNG rng(7);
	size_t n;

	s.sw = sw;
	s.sh = sw * 3 / 4;
	s.m = model_for(sw);
	catacal_lut_source_default(&src, s.sw, s.sh);
	if (catacal_lut_make(&s.m, &src, &v, &s.lut) != CATACAL_OK)
		abort();
	n = (size_t)s.lut.width * s.lut.height;
	s.grey.create(s.sh, s.sw, CV_8UC1);
	s.rgb.create(s.sh, s.sw, CV_8UC3);
	s.yuyv.create(s.sh, s.sw, CV_8UC2);
	rng.fill(s.grey, cv::RNG::UNIFORM, 0, 256);
	rng.fill(s.rgb, cv::RNG::UNIFORM, 0, 256);
	rng.fill(s.yuyv, cv::RNG::UNIFORM, 0, 256);
	s.rgbx.create(s.sh, s.sw, CV_8UC4);
	rng.fill(s.rgbx, cv::RNG::UNIFORM, 0, 256);
	s.out_grey.create(s.lut.height, s.lut.width, CV_8UC1);
	s.out_rgb.create(s.lut.height, s.lut.width, CV_8UC3);
	s.out_rgbx.create(s.lut.height, s.lut.width, CV_8UC4);
	s.out_yuyv.create(s.lut.height, s.lut.width, CV_8UC2);
	wrap(&s.cs_grey, s.grey, CATACAL_PIXFMT_GREY8, s.sw);
	wrap(&s.cs_rgb, s.rgb, CATACAL_PIXFMT_RGB24, s.sw);
	wrap(&s.cs_yuyv, s.yuyv, CATACAL_PIXFMT_YUYV, s.sw);
	wrap(&s.cd_grey, s.out_grey, CATACAL_PIXFMT_GREY8, s.lut.width);
	wrap(&s.cd_rgb, s.out_rgb, CATACAL_PIXFMT_RGB24, s.lut.width);
	wrap(&s.cs_rgbx, s.rgbx, CATACAL_PIXFMT_RGBX32, s.sw);
	wrap(&s.cd_rgbx, s.out_rgbx, CATACAL_PIXFMT_RGBX32, s.lut.width);
	wrap(&s.cd_yuyv, s.out_yuyv, CATACAL_PIXFMT_YUYV, s.lut.width);

	/* the same table for the others: float maps -> OpenCV's fixed-point maps, and the
	 * nearest pixel's index for the plain gather */
	s.mapx.create(s.lut.height, s.lut.width, CV_32FC1);
	s.mapy.create(s.lut.height, s.lut.width, CV_32FC1);
	s.idx.resize(n);
	for (size_t i = 0; i < n; i++) {
		double px[2];
		int ok = catacal_lut_decode(&s.lut, s.lut.entries[i], px);

		s.mapx.at<float>((int)(i / s.lut.width), (int)(i % s.lut.width)) = ok ? (float)px[0] : -10;
		s.mapy.at<float>((int)(i / s.lut.width), (int)(i % s.lut.width)) = ok ? (float)px[1] : -10;
		s.idx[i] = ok ? (int32_t)(std::floor(px[1] + 0.5) * s.sw + std::floor(px[0] + 0.5)) : 0;
	}
	cv::convertMaps(s.mapx, s.mapy, s.map1_lin, s.map2_lin, CV_16SC2, false);
	cv::convertMaps(s.mapx, s.mapy, s.map1_nn, cv::noArray(), CV_16SC2, true);
}

/* the ratio columns of a group: ref 1 and ref 2 are the names given here */
struct group_refs {
	const char *suffix, *ref1, *ref2;
};

static const group_refs refs[] = {
	{" grey8 nearest", "plain gather", "OpenCV remap"},
	{" grey8 bilinear", "OpenCV remap 16SC2", "OpenCV remap 32FC1"},
	{" rgb24 nearest", "plain gather", "OpenCV remap"},
	{" rgb24 bilinear", "OpenCV remap 16SC2", "OpenCV remap 32FC1"},
	{" yuyv->grey bilinear", "OpenCV cvtColor + remap 16SC2", ""},
	{" yuyv->rgb24 nearest", "OpenCV cvtColor + remap", ""},
	{" yuyv->rgb24 bilinear", "OpenCV cvtColor + remap 16SC2", ""},
	{" rgbx32 nearest", "plain gather", "OpenCV remap"},
	{" rgbx32 bilinear", "OpenCV remap 16SC2", "OpenCV remap 32FC1"},
	{" yuyv->yuyv nearest", "the YUYV->GREY8 view (default)", ""},
	{" yuyv->yuyv bilinear", "the YUYV->GREY8 view (default)", ""},
};

static void add_kernels(std::vector<kernel> &k, scene &s)
{
	const std::string g = std::to_string(s.sw) + "x" + std::to_string(s.sh);
	static const catacal_simd simds[] = {CATACAL_SIMD_NONE, CATACAL_SIMD_SSE2,
	                                     CATACAL_SIMD_AVX2};
	const catacal_simd best = catacal_simd_detect();
	scene *p = &s;
	size_t n = (size_t)s.lut.width * s.lut.height;
	struct fmt {
		const char *suffix;
		catacal_image *src, *dst;
		catacal_interp interp;
	} fmts[] = {
		{" grey8 nearest", &s.cs_grey, &s.cd_grey, CATACAL_INTERP_NEAREST},
		{" grey8 bilinear", &s.cs_grey, &s.cd_grey, CATACAL_INTERP_BILINEAR},
		{" rgb24 nearest", &s.cs_rgb, &s.cd_rgb, CATACAL_INTERP_NEAREST},
		{" rgb24 bilinear", &s.cs_rgb, &s.cd_rgb, CATACAL_INTERP_BILINEAR},
		{" yuyv->grey bilinear", &s.cs_yuyv, &s.cd_grey, CATACAL_INTERP_BILINEAR},
		{" yuyv->rgb24 nearest", &s.cs_yuyv, &s.cd_rgb, CATACAL_INTERP_NEAREST},
		{" yuyv->rgb24 bilinear", &s.cs_yuyv, &s.cd_rgb, CATACAL_INTERP_BILINEAR},
		{" rgbx32 nearest", &s.cs_rgbx, &s.cd_rgbx, CATACAL_INTERP_NEAREST},
		{" rgbx32 bilinear", &s.cs_rgbx, &s.cd_rgbx, CATACAL_INTERP_BILINEAR},
		{" yuyv->yuyv nearest", &s.cs_yuyv, &s.cd_yuyv, CATACAL_INTERP_NEAREST},
		{" yuyv->yuyv bilinear", &s.cs_yuyv, &s.cd_yuyv, CATACAL_INTERP_BILINEAR},
	};

	k.push_back({"plain gather", g + " grey8 nearest",
	             [p, n] { plain_gather(p->grey.data, p->idx.data(), p->out_grey.data, n); }, {}});
	k.push_back({"plain gather", g + " rgb24 nearest",
	             [p, n] { plain_gather3(p->rgb.data, p->idx.data(), p->out_rgb.data, n); }, {}});
	k.push_back({"plain gather", g + " rgbx32 nearest",
	             [p, n] { plain_gather4(p->rgbx.data, p->idx.data(), p->out_rgbx.data, n); }, {}});
	/* the YUYV view's reference: the gray view of the same frame (what it adds to it) */
	for (int bl = 0; bl < 2; bl++) {
		catacal_remap_options o;

		catacal_remap_options_default(&o);
		o.interp = bl ? CATACAL_INTERP_BILINEAR : CATACAL_INTERP_NEAREST;
		k.push_back({"the YUYV->GREY8 view (default)", g + (bl ? " yuyv->yuyv bilinear" : " yuyv->yuyv nearest"),
		             [p, o] { catacal_remap(&p->lut, &p->cs_yuyv, &p->cd_grey, &o); }, {}});
	}
	for (const fmt &f : fmts) {
		catacal_image *src = f.src, *dst = f.dst;
		catacal_remap_options o;

		/* the default call: the options as catacal_remap_options_default() leaves them */
		catacal_remap_options_default(&o);
		o.interp = f.interp;
		k.push_back({"catacal default", g + f.suffix,
		             [p, o, src, dst] { catacal_remap(&p->lut, src, dst, &o); }, {}});
		for (catacal_simd sd : simds) {
			if (sd == CATACAL_SIMD_AVX2 && best != CATACAL_SIMD_AVX2)
				continue;
			o.simd = sd;
			k.push_back({std::string("catacal ") + catacal_simd_name(sd), g + f.suffix,
			             [p, o, src, dst] { catacal_remap(&p->lut, src, dst, &o); }, {}});
		}
	}
	k.push_back({"OpenCV remap", g + " grey8 nearest",
	             [p] {
		             cv::remap(p->grey, p->out_grey, p->map1_nn, cv::noArray(), cv::INTER_NEAREST,
		                       cv::BORDER_CONSTANT);
	             },
	             {}});
	k.push_back({"OpenCV remap", g + " rgbx32 nearest",
	             [p] {
		             cv::remap(p->rgbx, p->out_rgbx, p->map1_nn, cv::noArray(), cv::INTER_NEAREST,
		                       cv::BORDER_CONSTANT);
	             },
	             {}});
	k.push_back({"OpenCV remap", g + " rgb24 nearest",
	             [p] {
		             cv::remap(p->rgb, p->out_rgb, p->map1_nn, cv::noArray(), cv::INTER_NEAREST,
		                       cv::BORDER_CONSTANT);
	             },
	             {}});
	for (int c = 0; c < 3; c++) {
		cv::Mat *img = c == 2 ? &s.rgbx : c ? &s.rgb : &s.grey;
		cv::Mat *out = c == 2 ? &s.out_rgbx : c ? &s.out_rgb : &s.out_grey;
		std::string grp = g + (c == 2 ? " rgbx32 bilinear" : c ? " rgb24 bilinear" : " grey8 bilinear");

		k.push_back({"OpenCV remap 16SC2", grp,
		             [p, img, out] {
			             cv::remap(*img, *out, p->map1_lin, p->map2_lin, cv::INTER_LINEAR,
			                       cv::BORDER_CONSTANT);
		             },
		             {}});
		k.push_back({"OpenCV remap 32FC1", grp,
		             [p, img, out] {
			             cv::remap(*img, *out, p->mapx, p->mapy, cv::INTER_LINEAR,
			                       cv::BORDER_CONSTANT);
		             },
		             {}});
	}
	/* OpenCV has no YUYV remap: what one would write, the conversion first */
	k.push_back({"OpenCV cvtColor + remap 16SC2", g + " yuyv->grey bilinear",
	             [p] {
		             cv::cvtColor(p->yuyv, p->yuyv_grey, cv::COLOR_YUV2GRAY_YUYV);
		             cv::remap(p->yuyv_grey, p->out_grey, p->map1_lin, p->map2_lin,
		                       cv::INTER_LINEAR, cv::BORDER_CONSTANT);
	             },
	             {}});
	k.push_back({"OpenCV cvtColor + remap", g + " yuyv->rgb24 nearest",
	             [p] {
		             cv::cvtColor(p->yuyv, p->yuyv_rgb, cv::COLOR_YUV2RGB_YUYV);
		             cv::remap(p->yuyv_rgb, p->out_rgb, p->map1_nn, cv::noArray(),
		                       cv::INTER_NEAREST, cv::BORDER_CONSTANT);
	             },
	             {}});
	k.push_back({"OpenCV cvtColor + remap 16SC2", g + " yuyv->rgb24 bilinear",
	             [p] {
		             cv::cvtColor(p->yuyv, p->yuyv_rgb, cv::COLOR_YUV2RGB_YUYV);
		             cv::remap(p->yuyv_rgb, p->out_rgb, p->map1_lin, p->map2_lin,
		                       cv::INTER_LINEAR, cv::BORDER_CONSTANT);
	             },
	             {}});
}

static double median(std::vector<double> v)
{
	return bench_median(v.data(), (int)v.size());
}

/* ---- table builds -------------------------------------------------------------------- */

static void builds()
{
	const int rounds = 31;
	catacal_model m = model_for(640);
	catacal_lut_source src;
	cv::Mat K, D, xi, R, P, m1, m2, fx, fy;
	std::vector<uint32_t> buf(1440 * 480);
	catacal_view views[3] = {pano_view(), persp_view(), ground_view()};
	const char *names[3] = {"cylindrical panorama 1440x360", "perspective 640x480",
	                        "ground 400x400"};
	int flags[3] = {cv::omnidir::RECTIFY_CYLINDRICAL, cv::omnidir::RECTIFY_PERSPECTIVE,
	                cv::omnidir::RECTIFY_PERSPECTIVE};

	catacal_lut_source_default(&src, 640, 480);
	omnidir_camera(m, K, D, xi);
	printf("Table build, one thread, median of %d interleaved rounds (ms); 640x480 frames of "
	       "the paper's mirror\n\n",
	       rounds);
	printf("| view | catacal_lut_build | cv::omnidir::initUndistortRectifyMap (CV_16SC2) | "
	       "ratio | largest difference between the two maps |\n| --- | --- | --- | --- | --- |\n");
	for (int k = 0; k < 3; k++) {
		std::vector<double> tc, to;
		catacal_lut lut;
		int w, h;
		long n;
		double diff;

		catacal_view_size(&views[k], &w, &h);
		if (k == 0)
			omnidir_pano(views[0].u.pano, h, R, P);
		else if (k == 1)
			omnidir_persp(views[1].u.perspective, R, P);
		else
			omnidir_ground(views[2], R, P);
		for (int r = 0; r < rounds; r++) {
			double t0 = bench_now();

			catacal_lut_build(&m, &src, &views[k], buf.data(), buf.size() * 4, &lut);
			tc.push_back(bench_now() - t0);
			t0 = bench_now();
			cv::omnidir::initUndistortRectifyMap(K, D, xi, R, P, cv::Size(w, h), CV_16SC2, m1,
			                                     m2, flags[k]);
			to.push_back(bench_now() - t0);
		}
		cv::omnidir::initUndistortRectifyMap(K, D, xi, R, P, cv::Size(w, h), CV_32FC1, fx, fy,
		                                     flags[k]);
		diff = agreement(lut, fx, fy, &n);
		printf("| %s | %.3f | %.3f | %.1fx | %.4f px over %ld pixels |\n", names[k],
		       1e3 * median(tc), 1e3 * median(to), median(to) / median(tc), diff, n);
	}
	printf("\nThe difference column checks the geometry: OpenCV's unified-model maps of the same "
	       "views (xi, gamma from DESIGN.md 3; the ground view as the pinhole camera its affine "
	       "rays make) agree with catacal's tables to within their fixed-point step (1/64 px) "
	       "plus OpenCV's float32 rounding. The perspective and ground builds run 8 (AVX-512) or 4 (AVX2) pixels per "
	       "step in doubles where the CPU has them, bit-identical to the scalar loop.\n\n");
}

/* ---- throughput ---------------------------------------------------------------------- */

static const group_refs *refs_of(const std::string &group)
{
	for (const group_refs &r : refs)
		if (group.size() >= strlen(r.suffix) &&
		    group.compare(group.size() - strlen(r.suffix), std::string::npos, r.suffix) == 0)
			return &r;
	return nullptr;
}

static void throughput(std::vector<kernel> &k, size_t npx, const std::vector<double> &ir)
{
	const int rounds = 41;

	for (auto &kk : k)
		kk.run(); /* warm the caches and OpenCV's lazy init */
	/* each timed call follows an untimed call of the same contender, so every one runs with
	 * its own frame, table and output in the caches, as in a frame loop (without it the
	 * first contender of a group ran 20 - 50 % slower than the same code later in it) */
	for (int r = 0; r < rounds; r++)
		for (auto &kk : k) {
			double t0;

			kk.run();
			t0 = bench_now();
			kk.run();
			kk.t.push_back(bench_now() - t0);
		}
	printf("Remap throughput, one thread (cv::setNumThreads(1)), output 1440x360 cylindrical "
	       "panorama, Mpx/s of output, median of %d interleaved rounds (each timed call after "
	       "an untimed one of the same contender); instructions per output pixel from "
	       "callgrind; the ratios are against the group's references\n\n",
	       rounds);
	printf("| source, kernel | implementation | Mpx/s (median) | Mpx/s (best round) | "
	       "instructions / px | ratio to ref 1 | ratio to ref 2 |\n"
	       "| --- | --- | --- | --- | --- | --- | --- |\n");
	std::vector<std::string> groups;
	for (auto &kk : k)
		if (std::find(groups.begin(), groups.end(), kk.group) == groups.end())
			groups.push_back(kk.group);
	for (auto &g : groups) {
		const group_refs *gr = refs_of(g);
		double ref1 = 0, ref2 = 0, best = 0, def = 0, bestmin = 0, defmin = 0;

		for (auto &kk : k) {
			if (kk.group != g)
				continue;
			double mpx = npx / median(kk.t) / 1e6;
			double mpxmin = npx / *std::min_element(kk.t.begin(), kk.t.end()) / 1e6;

			if (gr && kk.name == gr->ref1)
				ref1 = mpx;
			if (gr && kk.name == gr->ref2)
				ref2 = mpx;
			if (kk.name == "catacal default") {
				def = mpx;
				defmin = mpxmin;
			} else if (kk.name.rfind("catacal", 0) == 0) {
				best = std::max(best, mpx);
				bestmin = std::max(bestmin, mpxmin);
			}
		}
		for (size_t i = 0; i < k.size(); i++) {
			const kernel &kk = k[i];
			double mpx;
			char irs[32] = "-", r1[32] = "", r2[32] = "";

			if (kk.group != g)
				continue;
			mpx = npx / median(kk.t) / 1e6;
			double mpxmin = npx / *std::min_element(kk.t.begin(), kk.t.end()) / 1e6;
			if (i < ir.size() && ir[i] >= 0)
				snprintf(irs, sizeof irs, "%.2f", ir[i]);
			if (ref1 > 0)
				snprintf(r1, sizeof r1, "%.2f", mpx / ref1);
			if (ref2 > 0)
				snprintf(r2, sizeof r2, "%.2f", mpx / ref2);
			printf("| %s | %s | %.0f | %.0f | %s | %s | %s |\n", g.c_str(), kk.name.c_str(), mpx,
			       mpxmin, irs, r1, r2);
		}
		printf("| %s | default / fastest catacal variant forced | %.3f | %.3f | | | |\n",
		       g.c_str(), best > 0 ? def / best : 0.0, bestmin > 0 ? defmin / bestmin : 0.0);
	}
	printf("\nReferences: ref 1 = %s; ref 2 = %s.\n\n",
	       "the plain gather (nearest), OpenCV 16SC2 maps (bilinear), cvtColor + remap (YUYV)",
	       "OpenCV remap (nearest), OpenCV 32FC1 maps (bilinear)");
}

/*
 * Speed of @p a over speed of @p b, robust to the machine's load: the two alternate call
 * by call and the figure is the median of the ratios of neighbours, so a slow stretch of
 * the machine slows both sides of a pair; which side runs first alternates too (the
 * second call of a pair runs measurably faster: warm caches, a settled core).
 */
static double pair_ratio(kernel &a, kernel &b, int pairs)
{
	std::vector<double> r;

	r.reserve(pairs);
	for (int i = 0; i < pairs; i++) {
		kernel *x = i % 2 ? &b : &a, *y = i % 2 ? &a : &b;
		double t0 = bench_now(), t1, t2;

		x->run();
		t1 = bench_now();
		y->run();
		t2 = bench_now();
		r.push_back(i % 2 ? (t1 - t0) / (t2 - t1) : (t2 - t1) / (t1 - t0));
	}
	return median(r);
}

static kernel *find(std::vector<kernel> &k, const std::string &group, const std::string &name)
{
	for (auto &kk : k)
		if (kk.group == group && kk.name == name)
			return &kk;
	return nullptr;
}

/* the targets, each a pair ratio (default call against its reference) */
static void targets(std::vector<kernel> &k)
{
	const int pairs = 201;
	static const struct {
		const char *suffix, *ref;
		double target;
	} t[] = {
		{" rgb24 bilinear", "OpenCV remap 16SC2", 2.0},
		{" rgb24 bilinear", "OpenCV remap 32FC1", 2.0},
		{" rgb24 nearest", "plain gather", 1.0},
		{" yuyv->rgb24 bilinear", "OpenCV cvtColor + remap 16SC2", 2.0},
		{" yuyv->rgb24 nearest", "OpenCV cvtColor + remap", 2.0},
		{" grey8 nearest", "plain gather", 1.1},
		{" grey8 bilinear", "OpenCV remap 16SC2", 1.5},
		{" rgbx32 bilinear", "OpenCV remap 16SC2", 2.0},
		{" rgbx32 nearest", "plain gather", 1.0},
	};

	printf("Targets: the default call against its reference, %d pairs per line (each pair's "
	       "order alternating), median of the pair ratios of speed\n\n"
	       "| source, kernel | reference | catacal default / reference | target |\n"
	       "| --- | --- | --- | --- |\n",
	       pairs);
	for (const char *src : {"640x480", "1280x960"})
		for (const auto &tt : t) {
			std::string g = std::string(src) + tt.suffix;
			kernel *d = find(k, g, "catacal default"), *r = find(k, g, tt.ref);

			if (d && r)
				printf("| %s | %s | %.2f | >= %.1f |\n", g.c_str(), tt.ref, pair_ratio(*d, *r, pairs),
				       tt.target);
		}
	printf("\n");
}

/* the default call against the fastest variant forced (the same code on this CPU) */
static void default_vs_forced(std::vector<kernel> &k)
{
	const int pairs = 201;

	printf("Default call (options from catacal_remap_options_default()) against the fastest "
	       "variant forced, %d pairs (each pair's order alternating), median of the pair ratios "
	       "(1.000 = the same speed)\n\n| source, kernel | fastest forced | default / forced |\n"
	       "| --- | --- | --- |\n",
	       pairs);
	for (auto &d : k) {
		kernel *best = nullptr;

		if (d.name != "catacal default")
			continue;
		for (auto &kk : k) /* the fastest forced variant of the throughput run */
			if (kk.group == d.group && kk.name.rfind("catacal ", 0) == 0 &&
			    kk.name != "catacal default" && (!best || median(kk.t) < median(best->t)))
				best = &kk;
		if (best)
			printf("| %s | %s | %.3f |\n", d.group.c_str(), best->name.c_str(),
			       pair_ratio(d, *best, pairs));
	}
	printf("\n");
}

/* ---- memory --------------------------------------------------------------------------- */

/*
 * Whether the nearest kernels are bound by memory: the default call and the plain gather
 * against the stream floor of the same table and output (stream_floor*: what is left
 * when the source is not read at all), and the bytes each moves per output pixel beside
 * memcpy's bandwidth in this run. floor / plain gather is the most any table-driven
 * kernel can gain over the plain gather here.
 */
static void memory(std::vector<kernel> &k, scene &s640, scene &s1280)
{
	const int pairs = 201, rounds = 41;
	const size_t npx = (size_t)s640.lut.width * s640.lut.height;
	std::vector<uint8_t> a(64u << 20, 1), b(64u << 20);
	std::vector<double> tl2, tbig;

	/* memcpy: a buffer of the table's size (cache-resident like the table) and 64 MiB */
	for (int r = 0; r < rounds; r++) {
		double t0 = bench_now();

		memcpy(b.data(), a.data(), 4 * npx);
		tl2.push_back(bench_now() - t0);
		t0 = bench_now();
		memcpy(b.data(), a.data(), a.size());
		tbig.push_back(bench_now() - t0);
	}
	double bw = 2.0 * 4 * npx / median(tl2) / 1e9, bwbig = 2.0 * a.size() / median(tbig) / 1e9;

	printf("Memory: memcpy in this run, %.1f GB/s moved (read + write) for %.1f MiB (the table's "
	       "size), %.1f GB/s for 64 MiB; median of %d.\n\n",
	       bw, 4.0 * npx / 1048576.0, bwbig, rounds);
	printf("| source, kernel | contender | bytes moved / px (table + output + source once) | "
	       "GB/s moved (median) | speed / plain gather (pair ratio, %d pairs) |\n"
	       "| --- | --- | --- | --- | --- |\n",
	       pairs);
	for (scene *sc : {&s640, &s1280}) {
		scene *p = sc;
		const std::string g = std::to_string(sc->sw) + "x" + std::to_string(sc->sh);
		const double srcpx = (double)sc->sw * sc->sh / (double)npx;

		for (int bpp : {1, 4}) {
			std::string grp = g + (bpp == 1 ? " grey8 nearest" : " rgbx32 nearest");
			kernel *d = find(k, grp, "catacal default"), *pg = find(k, grp, "plain gather");
			kernel fl = {"stream floor (no source read)", grp,
			             bpp == 1 ? std::function<void()>([p, npx] {
				             stream_floor(p->idx.data(), p->out_grey.data, npx);
			             })
			                      : std::function<void()>([p, npx] {
				                        stream_floor4(p->idx.data(), p->out_rgbx.data, npx);
			                        }),
			             {}};

			if (!d || !pg)
				continue;
			for (kernel *kk : {d, pg, &fl}) {
				std::vector<double> t;
				double bytes = 4 + bpp + (kk == &fl ? 0.0 : srcpx * bpp);

				for (int r = 0; r < rounds; r++) {
					kk->run();
					double t0 = bench_now();
					kk->run();
					t.push_back(bench_now() - t0);
				}
				printf("| %s | %s | %.2f | %.1f | %.2f |\n", grp.c_str(), kk->name.c_str(),
				       bytes, bytes * npx / median(t) / 1e9,
				       kk == pg ? 1.0 : pair_ratio(*kk, *pg, pairs));
			}
		}
	}
	printf("\n");
}

/* ---- threads ------------------------------------------------------------------------- */

static double cpu_seconds()
{
	struct rusage ru;

	getrusage(RUSAGE_SELF, &ru);
	return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec +
	       1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

static std::string loadavg()
{
	char line[128] = "?";
	FILE *f = fopen("/proc/loadavg", "r");

	if (f) {
		if (!fgets(line, sizeof line, f))
			line[0] = 0;
		fclose(f);
	}
	line[strcspn(line, "\n")] = 0;
	return line;
}

/*
 * How busy the machine is, from /proc/stat: the CPU time all processes used (user, nice,
 * system, irq, softirq, steal) less this process's own (getrusage), in cores, over a
 * window. A speed-up on 2 threads means something only when nobody else wanted the cores.
 */
struct machine {
	double wall, busy, self; /* seconds: wall clock, the machine's busy CPU time, ours */
};

static int machine_now(machine &m)
{
	unsigned long long v[8] = {0};
	FILE *f = fopen("/proc/stat", "r");
	int n = 0;

	if (f) {
		n = fscanf(f, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &v[0], &v[1], &v[2],
		           &v[3], &v[4], &v[5], &v[6], &v[7]);
		fclose(f);
	}
	m.wall = bench_now();
	m.self = cpu_seconds();
	if (n != 8)
		return -1;
	/* user nice system idle iowait irq softirq steal: all but idle and iowait */
	m.busy = (double)(v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / (double)sysconf(_SC_CLK_TCK);
	return 0;
}

/* the other processes' CPU use between a and b, in cores (-1: unknown) */
static double others_cores(const machine &a, const machine &b, int ok)
{
	double w = b.wall - a.wall;

	if (!ok || w <= 0)
		return -1;
	return std::max(0.0, (b.busy - a.busy) - (b.self - a.self)) / w;
}

/* at most this many cores used by others, before and during the run, counts as quiet */
static const double QUIET_CORES = 0.10;

/* the pool's figures; 0 when measured on a quiet machine, 3 when refused (busy/unknown) */
static int threads(scene &s)
{
	const double min_seconds = 2.0; /* rounds until this much wall time: jiffies are coarse */
	const int min_rounds = 41;
	const long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
	catacal_remap_pool *pool1, *pool2;
	catacal_remap_options o;
	catacal_lut tiny = s.lut;
	catacal_image tdst_g, tdst_r;
	std::vector<uint8_t> tb(3 * s.lut.width * 2);
	struct run {
		const char *name;
		std::function<void()> f;
		std::vector<double> t;
	};
	std::vector<run> runs;
	double cpu2 = 0, wall2 = 0, before, during;
	machine m0, m1, m2;
	std::string la0 = loadavg();
	int ok, rounds = 0;

	catacal_remap_options_default(&o);
	if (catacal_remap_pool_open(&pool1, 1) || catacal_remap_pool_open(&pool2, 2))
		abort();
	/* a 2-row table: the frame's work is nothing, what remains is the pool's overhead */
	tiny.height = 2;
	wrap(&tdst_g, s.out_grey, CATACAL_PIXFMT_GREY8, s.lut.width);
	tdst_g.height = 2;
	tdst_r = tdst_g;
	if (catacal_image_view(&tdst_r, CATACAL_PIXFMT_RGB24, s.lut.width, 2, 0, tb.data()))
		abort();
	scene *p = &s;
	runs.push_back({"grey8 bilinear, catacal_remap", [p, o] { catacal_remap(&p->lut, &p->cs_grey, &p->cd_grey, &o); }, {}});
	runs.push_back({"grey8 bilinear, pool of 1", [p, o, pool1] { catacal_remap_pool_run(pool1, &p->lut, &p->cs_grey, &p->cd_grey, &o); }, {}});
	runs.push_back({"grey8 bilinear, pool of 2", [p, o, pool2] { catacal_remap_pool_run(pool2, &p->lut, &p->cs_grey, &p->cd_grey, &o); }, {}});
	runs.push_back({"rgb24 bilinear, catacal_remap", [p, o] { catacal_remap(&p->lut, &p->cs_rgb, &p->cd_rgb, &o); }, {}});
	runs.push_back({"rgb24 bilinear, pool of 2", [p, o, pool2] { catacal_remap_pool_run(pool2, &p->lut, &p->cs_rgb, &p->cd_rgb, &o); }, {}});
	runs.push_back({"yuyv->rgb24 bilinear, catacal_remap", [p, o] { catacal_remap(&p->lut, &p->cs_yuyv, &p->cd_rgb, &o); }, {}});
	runs.push_back({"yuyv->rgb24 bilinear, pool of 2", [p, o, pool2] { catacal_remap_pool_run(pool2, &p->lut, &p->cs_yuyv, &p->cd_rgb, &o); }, {}});
	catacal_lut *tl = &tiny;
	catacal_image *tg = &tdst_g;
	runs.push_back({"2-row table, catacal_remap", [p, o, tl, tg] { catacal_remap(tl, &p->cs_grey, tg, &o); }, {}});
	runs.push_back({"2-row table, pool of 2", [p, o, tl, tg, pool2] { catacal_remap_pool_run(pool2, tl, &p->cs_grey, tg, &o); }, {}});
	/* the machine idle under us: one second asleep */
	ok = machine_now(m0) == 0;
	usleep(1000000);
	ok = machine_now(m1) == 0 && ok;
	for (auto &r : runs)
		r.f();
	while (rounds < min_rounds || bench_now() - m1.wall < min_seconds) {
		for (auto &r : runs) {
			int two = strstr(r.name, "pool of 2") != nullptr && !strstr(r.name, "2-row");
			double c0 = cpu_seconds(), t0 = bench_now();

			r.f();
			r.t.push_back(bench_now() - t0);
			if (two) {
				cpu2 += cpu_seconds() - c0;
				wall2 += r.t.back();
			}
		}
		rounds++;
	}
	ok = machine_now(m2) == 0 && ok;
	before = others_cores(m0, m1, ok);
	during = others_cores(m1, m2, ok);
	bool quiet = ok && ncpu >= 2 && before <= QUIET_CORES && during <= QUIET_CORES;

	printf("Threads (catacal_remap_pool_run, workers started once), source %dx%d, output 1440x360, "
	       "default kernel (%s), median of %d interleaved rounds, wall time\n\n",
	       s.sw, s.sh, catacal_simd_name(o.simd), rounds);
	printf("Machine: %ld cores online; /proc/loadavg %s before, %s after; the other processes "
	       "used ",
	       ncpu, la0.c_str(), loadavg().c_str());
	if (ok)
		printf("%.3f cores in the second before (we slept) and %.3f cores during the %.1f s "
		       "run (/proc/stat less our getrusage; quiet: <= %.2f in both)",
		       before, during, m2.wall - m1.wall, QUIET_CORES);
	else
		printf("? cores (/proc/stat unreadable)");
	printf("; CPU time / wall time of the 2-thread frames %.2f (2.00 = both threads on a core "
	       "throughout).\n\n",
	       wall2 > 0 ? cpu2 / wall2 : 0.0);
	printf("| what | ms per frame | speed-up against catacal_remap |\n| --- | --- | --- |\n");
	double ref = 0;
	for (auto &r : runs) {
		double t = median(r.t);

		if (strstr(r.name, "catacal_remap"))
			ref = t;
		if (quiet)
			printf("| %s | %.4f | %.2f |\n", r.name, 1e3 * t, ref / t);
		else
			printf("| %s | %.4f | (busy) |\n", r.name, 1e3 * t);
	}
	if (quiet)
		printf("\nPool overhead per frame (2 threads: wake one worker, wait for it), from the "
		       "2-row table: %.1f us.\n\n",
		       1e6 * (median(runs[8].t) - median(runs[7].t)));
	else
		printf("\n**Machine busy: no speed-up and no pool overhead printed** (%s). Run "
		       "`bench_remap --threads` again when the other processes leave the cores "
		       "free.\n\n",
		       !ok ? "/proc/stat unreadable" : ncpu < 2 ? "fewer than 2 cores online"
		                                      : "other processes used the cores");
	catacal_remap_pool_close(pool1);
	catacal_remap_pool_close(pool2);
	return quiet ? 0 : 3;
}

/* ---- instructions -------------------------------------------------------------------- */

/* the work callgrind counts: ONE_RUNS runs of one kernel, only inside the named functions */
static const int ONE_RUNS = 5;

static int run_one(std::vector<kernel> &k, const std::string &name)
{
	for (auto &kk : k)
		if (kk.group + " / " + kk.name == name) {
			for (int i = 0; i < ONE_RUNS; i++)
				kk.run();
			return 0;
		}
	fprintf(stderr, "no kernel '%s'\n", name.c_str());
	return 1;
}

/* Ir of the functions matching @p collect in one run of one kernel, or -1 */
static double callgrind(const char *self, const std::string &name, const char *collect)
{
	char out[] = "/tmp/catacal-cg-XXXXXX";
	int fd = mkstemp(out);
	std::string cmd;
	double ir = -1;

	if (fd < 0)
		return -1;
	close(fd);
	/* @p collect: patterns separated by '|', none nested in another (a nested match would
	 * toggle the collection off again) */
	cmd = std::string("valgrind --tool=callgrind --callgrind-out-file=") + out;
	for (std::string c = collect;;) {
		size_t bar = c.find('|');

		cmd += " '--toggle-collect=" + c.substr(0, bar) + "'";
		if (bar == std::string::npos)
			break;
		c = c.substr(bar + 1);
	}
	cmd += std::string(" '") + self + "' --one '" + name + "' >/dev/null 2>&1";
	if (system(cmd.c_str()) == 0) {
		FILE *f = fopen(out, "r");
		char line[512];

		while (f && fgets(line, sizeof line, f))
			if (strncmp(line, "summary:", 8) == 0 || strncmp(line, "totals:", 7) == 0)
				ir = atof(strchr(line, ':') + 1);
		if (f)
			fclose(f);
	}
	unlink(out);
	return ir;
}

/* instructions per output pixel of every kernel (-1: not measured) */
static std::vector<double> instructions(const char *self, std::vector<kernel> &k, size_t npx)
{
	std::vector<double> ir(k.size(), -1);

	if (getenv("CATACAL_BENCH_NO_CALLGRIND")) {
		printf("Instructions per output pixel: CATACAL_BENCH_NO_CALLGRIND set, skipped\n\n");
		return ir;
	}
	if (system("command -v valgrind >/dev/null 2>&1") != 0) {
		printf("Instructions per output pixel: valgrind not installed, skipped\n\n");
		return ir;
	}
	for (size_t i = 0; i < k.size(); i++) {
		const kernel &kk = k[i];
		/* callgrind matches demangled names */
		const char *collect = kk.name == "plain gather"
		                              ? (kk.group.find("rgb24") != std::string::npos
		                                         ? "plain_gather3*"
		                                 : kk.group.find("rgbx32") != std::string::npos
		                                         ? "plain_gather4*"
		                                         : "plain_gather(*")
		                      : kk.name.rfind("OpenCV cvtColor", 0) == 0
		                              ? "cv::cvtColor(*|cv::remap(*"
		                      : kk.name.rfind("OpenCV", 0) == 0 ? "cv::remap(*"
		                                                        : "catacal_remap_rows";
		double v = callgrind(self, kk.group + " / " + kk.name, collect);

		ir[i] = v < 0 ? -1 : v / ONE_RUNS / (double)npx;
	}
	return ir;
}

int main(int argc, char **argv)
{
	std::vector<kernel> k;
	scene s640, s1280;

	cv::setNumThreads(1);
	if (argc == 3 && strcmp(argv[1], "--one") == 0) {
		int big = strncmp(argv[2], "1280", 4) == 0;

		scene_make(big ? s1280 : s640, big ? 1280 : 640);
		add_kernels(k, big ? s1280 : s640);
		return run_one(k, argv[2]);
	}
	scene_make(s640, 640);
	add_kernels(k, s640);
	if ((argc == 2 || argc == 3) && strcmp(argv[1], "--ir") == 0) { /* the counts alone */
		std::vector<double> ir;

		if (argc == 3) /* only the groups containing argv[2] */
			k.erase(std::remove_if(k.begin(), k.end(),
			                       [&](const kernel &kk) {
				                       return kk.group.find(argv[2]) == std::string::npos;
			                       }),
			        k.end());
		ir = instructions(argv[0], k, (size_t)s640.lut.width * s640.lut.height);

		printf("| source, kernel | implementation | instructions / px |\n| --- | --- | --- |\n");
		for (size_t i = 0; i < k.size(); i++)
			printf("| %s | %s | %.2f |\n", k[i].group.c_str(), k[i].name.c_str(), ir[i]);
		catacal_lut_free(&s640.lut);
		return 0;
	}
	if (argc == 2 && strcmp(argv[1], "--threads") == 0) {
		int rc = threads(s640);

		catacal_lut_free(&s640.lut);
		return rc;
	}
	scene_make(s1280, 1280);
	add_kernels(k, s1280);
	if (argc == 2 && strcmp(argv[1], "--memory") == 0) {
		printf("/proc/loadavg at the start: %s\n\n", loadavg().c_str());
		memory(k, s640, s1280);
		printf("/proc/loadavg at the end: %s\n", loadavg().c_str());
		catacal_lut_free(&s640.lut);
		catacal_lut_free(&s1280.lut);
		return 0;
	}
	if (argc == 3 && strcmp(argv[1], "--groups") == 0) {
		std::vector<kernel> sel;
		std::vector<double> ir;

		for (auto &kk : k)
			if (kk.group.find(argv[2]) != std::string::npos)
				sel.push_back(kk);
		printf("/proc/loadavg at the start: %s\n\n", loadavg().c_str());
		ir = instructions(argv[0], sel, (size_t)s640.lut.width * s640.lut.height);
		throughput(sel, (size_t)s640.lut.width * s640.lut.height, ir);
		targets(sel);
		default_vs_forced(sel);
		printf("/proc/loadavg at the end: %s\n", loadavg().c_str());
		catacal_lut_free(&s640.lut);
		catacal_lut_free(&s1280.lut);
		return 0;
	}

	printf("catacal unwarp benchmark: OpenCV %s, catacal kernels %s (CPU best: %s, default "
	       "options: %s)\nThis machine is shared and its load changes: read the ratios within "
	       "one run. /proc/loadavg at the start: %s\n\n",
	       CV_VERSION, "c, sse2, avx2", catacal_simd_name(catacal_simd_detect()),
	       [] {
		       catacal_remap_options o;
		       catacal_remap_options_default(&o);
		       return catacal_simd_name(o.simd);
	       }(),
	       loadavg().c_str());
	builds();
	std::vector<double> ir = instructions(argv[0], k, (size_t)s640.lut.width * s640.lut.height);
	throughput(k, (size_t)s640.lut.width * s640.lut.height, ir);
	targets(k);
	default_vs_forced(k);
	printf("Instructions: valgrind --tool=callgrind, %d remaps of the 1440x360 panorama, only "
	       "inside the remap function (catacal_remap_rows, cv::remap, cv::cvtColor, the plain "
	       "gathers); valgrind runs AVX2 but hides AVX-512, so OpenCV runs its AVX2 code "
	       "there.\n\n",
	       ONE_RUNS);
	threads(s640);
	printf("Memory per output pixel: catacal table 4 bytes (uint32: U, V with 6 fractional bits "
	       "for these sources); OpenCV CV_16SC2 + CV_16UC1 maps 6 bytes (bilinear) or\n"
	       "CV_16SC2 alone 4 bytes (nearest only), two CV_32FC1 maps 8 bytes; the plain gather's "
	       "int32 index 4 bytes (nearest only).\n");
	catacal_lut_free(&s640.lut);
	catacal_lut_free(&s1280.lut);
	return 0;
}
