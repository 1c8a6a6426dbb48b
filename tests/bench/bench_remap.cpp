/*
 * Unwarping speed, one thread, in one run: catacal's tables and kernels beside
 * OpenCV 4 (cv::omnidir::initUndistortRectifyMap, cv::remap with CV_16SC2 maps) and beside
 * the practical limit of a table-driven remap, a plain int32-index gather loop
 * out[i] = src[idx[i]] over the same table. Every figure is a median over rounds that
 * visit all the contenders in turn, so a machine that slows down mid-run slows them all:
 * compare ratios within one run. Then the instructions each kernel executes per output
 * pixel (valgrind --tool=callgrind on this program, one kernel per run), which do not
 * depend on the machine's load, and the memory per output pixel.
 *
 *   bench_remap              the tables (make bench)
 *   bench_remap --one NAME   run one kernel 20 times (what callgrind measures)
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

/* the plain gather: the loop any table-driven remap is bounded by */
__attribute__((noinline)) static void plain_gather(const uint8_t *src, const int32_t *idx,
                                                   uint8_t *out, size_t n)
{
	for (size_t i = 0; i < n; i++)
		out[i] = src[idx[i]];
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
	cv::Mat grey, rgb, yuyv, out_grey, out_rgb, yuyv_grey;
	cv::Mat map1_lin, map2_lin, map1_nn, mapx, mapy;
	std::vector<int32_t> idx;
	catacal_image cs_grey, cs_rgb, cs_yuyv, cd_grey, cd_rgb;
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
	s.out_grey.create(s.lut.height, s.lut.width, CV_8UC1);
	s.out_rgb.create(s.lut.height, s.lut.width, CV_8UC3);
	wrap(&s.cs_grey, s.grey, CATACAL_PIXFMT_GREY8, s.sw);
	wrap(&s.cs_rgb, s.rgb, CATACAL_PIXFMT_RGB24, s.sw);
	wrap(&s.cs_yuyv, s.yuyv, CATACAL_PIXFMT_YUYV, s.sw);
	wrap(&s.cd_grey, s.out_grey, CATACAL_PIXFMT_GREY8, s.lut.width);
	wrap(&s.cd_rgb, s.out_rgb, CATACAL_PIXFMT_RGB24, s.lut.width);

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

static void add_kernels(std::vector<kernel> &k, scene &s)
{
	const std::string g = std::to_string(s.sw) + "x" + std::to_string(s.sh);
	static const catacal_simd simds[] = {CATACAL_SIMD_NONE, CATACAL_SIMD_SSE2,
	                                     CATACAL_SIMD_AVX2};
	const catacal_simd best = catacal_simd_detect();
	scene *p = &s;
	size_t n = (size_t)s.lut.width * s.lut.height;

	k.push_back({"plain int32 gather", g + " grey8 nearest",
	             [p, n] { plain_gather(p->grey.data, p->idx.data(), p->out_grey.data, n); }, {}});
	for (catacal_simd sd : simds) {
		if (sd == CATACAL_SIMD_AVX2 && best != CATACAL_SIMD_AVX2)
			continue;
		for (int interp = 0; interp < 2; interp++) {
			catacal_remap_options o;

			catacal_remap_options_default(&o);
			o.simd = sd;
			o.interp = (catacal_interp)interp;
			k.push_back({std::string("catacal ") + catacal_simd_name(sd),
			             g + (interp ? " grey8 bilinear" : " grey8 nearest"),
			             [p, o] { catacal_remap(&p->lut, &p->cs_grey, &p->cd_grey, &o); }, {}});
		}
		catacal_remap_options o;

		catacal_remap_options_default(&o);
		o.simd = sd;
		k.push_back({std::string("catacal ") + catacal_simd_name(sd), g + " rgb24 bilinear",
		             [p, o] { catacal_remap(&p->lut, &p->cs_rgb, &p->cd_rgb, &o); }, {}});
		k.push_back({std::string("catacal ") + catacal_simd_name(sd), g + " yuyv->grey bilinear",
		             [p, o] { catacal_remap(&p->lut, &p->cs_yuyv, &p->cd_grey, &o); }, {}});
	}
	k.push_back({"OpenCV remap", g + " grey8 nearest",
	             [p] {
		             cv::remap(p->grey, p->out_grey, p->map1_nn, cv::noArray(), cv::INTER_NEAREST,
		                       cv::BORDER_CONSTANT);
	             },
	             {}});
	k.push_back({"OpenCV remap", g + " grey8 bilinear",
	             [p] {
		             cv::remap(p->grey, p->out_grey, p->map1_lin, p->map2_lin, cv::INTER_LINEAR,
		                       cv::BORDER_CONSTANT);
	             },
	             {}});
	k.push_back({"OpenCV remap", g + " rgb24 bilinear",
	             [p] {
		             cv::remap(p->rgb, p->out_rgb, p->map1_lin, p->map2_lin, cv::INTER_LINEAR,
		                       cv::BORDER_CONSTANT);
	             },
	             {}});
	/* OpenCV has no YUYV remap: what one would write, Y extracted first */
	k.push_back({"OpenCV cvtColor Y + remap", g + " yuyv->grey bilinear",
	             [p] {
		             cv::cvtColor(p->yuyv, p->yuyv_grey, cv::COLOR_YUV2GRAY_YUYV);
		             cv::remap(p->yuyv_grey, p->out_grey, p->map1_lin, p->map2_lin,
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
	catacal_view views[2] = {pano_view(), persp_view()};
	const char *names[2] = {"cylindrical panorama 1440x360", "perspective 640x480"};
	int flags[2] = {cv::omnidir::RECTIFY_CYLINDRICAL, cv::omnidir::RECTIFY_PERSPECTIVE};

	catacal_lut_source_default(&src, 640, 480);
	omnidir_camera(m, K, D, xi);
	printf("Table build, one thread, median of %d rounds (ms); 640x480 frames of the paper's "
	       "mirror\n\n",
	       rounds);
	printf("| view | catacal_lut_build | cv::omnidir::initUndistortRectifyMap (CV_16SC2) | "
	       "ratio | largest difference between the two maps |\n| --- | --- | --- | --- | --- |\n");
	for (int k = 0; k < 2; k++) {
		std::vector<double> tc, to;
		catacal_lut lut;
		int w, h;
		long n;
		double diff;

		catacal_view_size(&views[k], &w, &h);
		if (k == 0)
			omnidir_pano(views[0].u.pano, h, R, P);
		else
			omnidir_persp(views[1].u.perspective, R, P);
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
		printf("| %s | %.2f | %.2f | %.1fx | %.4f px over %ld pixels |\n", names[k],
		       1e3 * median(tc), 1e3 * median(to), median(to) / median(tc), diff, n);
	}
	printf("\nThe difference column checks the geometry: OpenCV's unified-model maps of the same "
	       "views (xi, gamma from DESIGN.md 3) agree with catacal's tables to within their\n"
	       "fixed-point step (1/64 px) plus OpenCV's float32 rounding.\n\n");
}

/* ---- throughput ---------------------------------------------------------------------- */

static void throughput(std::vector<kernel> &k, size_t npx)
{
	const int rounds = 41;

	for (auto &kk : k)
		kk.run(); /* warm the caches and OpenCV's lazy init */
	for (int r = 0; r < rounds; r++)
		for (auto &kk : k) {
			double t0 = bench_now();

			kk.run();
			kk.t.push_back(bench_now() - t0);
		}
	printf("Remap throughput, one thread (cv::setNumThreads(1)), output 1440x360 cylindrical "
	       "panorama, Mpx/s of output, median of %d rounds; the ratio is against the plain "
	       "gather (nearest) or OpenCV (the rest) of the same source size\n\n",
	       rounds);
	printf("| source, kernel | implementation | Mpx/s | ratio |\n| --- | --- | --- | --- |\n");
	std::vector<std::string> groups;
	for (auto &kk : k)
		if (std::find(groups.begin(), groups.end(), kk.group) == groups.end())
			groups.push_back(kk.group);
	std::sort(groups.begin(), groups.end());
	for (auto &g : groups) {
		double ref = 0;

		for (auto &kk : k)
			if (kk.group == g && (kk.name == "plain int32 gather" ||
			                      (g.find("nearest") == std::string::npos &&
			                       kk.name.rfind("OpenCV", 0) == 0)))
				ref = npx / median(kk.t) / 1e6;
		for (auto &kk : k) {
			double mpx;

			if (kk.group != g)
				continue;
			mpx = npx / median(kk.t) / 1e6;
			printf("| %s | %s | %.0f | %.2f |\n", g.c_str(), kk.name.c_str(), mpx,
			       ref > 0 ? mpx / ref : 0.0);
		}
	}
	printf("\n");
}

/* ---- instructions -------------------------------------------------------------------- */

/* the work callgrind counts: 20 runs of one kernel; the counted function is named too */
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

static void instructions(const char *self, std::vector<kernel> &k, size_t npx)
{
	if (system("command -v valgrind >/dev/null 2>&1") != 0) {
		printf("Instructions per output pixel: valgrind not installed, skipped\n\n");
		return;
	}
	printf("Instructions per output pixel (valgrind --tool=callgrind, %d remaps of the "
	       "1440x360 panorama, only inside the remap function; valgrind runs AVX2 but not "
	       "AVX-512, as the kernels need)\n\n",
	       ONE_RUNS);
	printf("| source, kernel | implementation | instructions per pixel |\n| --- | --- | --- |\n");
	for (auto &kk : k) {
		/* callgrind matches demangled names */
		const char *collect = kk.name == "plain int32 gather" ? "plain_gather*"
		                      : kk.name.rfind("OpenCV cvtColor", 0) == 0
		                              ? "cv::cvtColor(*|cv::remap(*"
		                      : kk.name.rfind("OpenCV", 0) == 0 ? "cv::remap(*"
		                                                        : "catacal_remap_rows";
		double ir;

		if (kk.group.rfind("640", 0) != 0)
			continue; /* the counts do not depend on the source size */
		ir = callgrind(self, kk.group + " / " + kk.name, collect);
		if (ir < 0)
			printf("| %s | %s | (callgrind failed) |\n", kk.group.c_str(), kk.name.c_str());
		else
			printf("| %s | %s | %.2f |\n", kk.group.c_str(), kk.name.c_str(),
			       ir / ONE_RUNS / (double)npx);
	}
	printf("\nThe OpenCV cvtColor row counts both calls (Y extraction and remap). Under "
	       "valgrind OpenCV dispatches to its AVX2 code (valgrind hides AVX-512).\n\n");
}

int main(int argc, char **argv)
{
	std::vector<kernel> k;
	scene s640, s1280;

	cv::setNumThreads(1);
	scene_make(s640, 640);
	add_kernels(k, s640);
	if (argc == 3 && strcmp(argv[1], "--one") == 0)
		return run_one(k, argv[2]);
	scene_make(s1280, 1280);
	add_kernels(k, s1280);

	printf("catacal unwarp benchmark: OpenCV %s, catacal kernels %s (CPU best: %s)\n"
	       "This machine is shared and its load changes: read the ratios within one run.\n\n",
	       CV_VERSION, "c, sse2, avx2", catacal_simd_name(catacal_simd_detect()));
	builds();
	throughput(k, (size_t)s640.lut.width * s640.lut.height);
	instructions(argv[0], k, (size_t)s640.lut.width * s640.lut.height);
	printf("Memory per output pixel: catacal table 4 bytes (uint32: U, V with 6 fractional bits "
	       "for these sources); OpenCV CV_16SC2 + CV_16UC1 maps 6 bytes (bilinear) or\n"
	       "CV_16SC2 alone 4 bytes (nearest only), two CV_32FC1 maps 8 bytes; the plain gather's "
	       "int32 index 4 bytes (nearest only).\n");
	catacal_lut_free(&s640.lut);
	catacal_lut_free(&s1280.lut);
	return 0;
}
