/*
 * The core on a Cortex-M7 without an OS (firmware/m7/): the example program links with
 * arm-none-eabi-gcc and newlib's nosys.specs inside 512 kB of RAM, uses no malloc, runs in
 * qemu-system-arm's mps2-an500 (a Cortex-M7) and gets the host's results: the same
 * detection, table and panorama checksums, the same calibration to 1e-6, and that
 * calibration equals catacal-calib's (NLopt's Nelder-Mead + LM on the host) to 1e-6 too.
 * Skipped where the cross compiler or QEMU is missing.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "testutil.h"

static int have(const char *tool)
{
	return tu_run(NULL, "command -v %s >/dev/null", tool) == 0;
}

/* The calibration line's 8 values (x 1e6) from a report. */
static int parse_model(const char *text, long v[8])
{
	const char *p = strstr(text, "m7: calibration (x 1e6)");

	return p && sscanf(p,
			   "m7: calibration (x 1e6) u0 %ld v0 %ld k %ld alpha %ld dx %ld dy %ld "
			   "dz %ld psi %ld",
			   &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7]) == 8;
}

START_TEST(t_m7_qemu)
{
	char *out = NULL, *target, *syms;
	long m[8], c[8];
	int rc, i, stack = -1, points = 0;

	if (!have("arm-none-eabi-gcc") || !have("qemu-system-arm")) {
		printf("t_m7_qemu: arm-none-eabi-gcc or qemu-system-arm not installed, skipped\n");
		return;
	}
	rc = tu_run(&out, "make -s -C '%s' BUILD='%s' check-m7", TOP, BUILD_DIR);
	ck_assert_msg(rc == 0 && strstr(out, "the Cortex-M7 results equal the host's"), "%s", out);
	printf("%s", out);
	free(out);
	target = tu_read_file(BUILD_DIR "/m7/target.txt", NULL);
	ck_assert_ptr_nonnull(target);
	ck_assert_msg(strstr(target, "m7: status 0 code 0"), "%s", target);
	ck_assert(sscanf(strstr(target, "points "), "points %d", &points) == 1);
	ck_assert_int_ge(points, 60);
	ck_assert(sscanf(strstr(target, "stack used "), "stack used %d", &stack) == 1);
	ck_assert_int_gt(stack, 0);
	ck_assert_int_lt(stack, 32 * 1024); /* the stack the linker script reserves */

	/* no heap: nothing of malloc's family is linked in */
	rc = tu_run(&syms, "arm-none-eabi-nm '%s/m7/catacal-m7.elf'", BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	{
		static const char *const banned[] = {" malloc\n",  " _malloc_r\n", " _sbrk\n",
						     " _sbrk_r\n", " free\n",	   " printf\n"};

		for (i = 0; i < 6; i++)
			ck_assert_msg(!strstr(syms, banned[i]), "the example links%s", banned[i]);
	}
	free(syms);

	/* the microcontroller's calibration (the core's stages, (dz, k) from a prior, the 8
	 * parameters) is catacal-calib's (Nelder-Mead by NLopt, then the same LM) on the same
	 * image and the same model: --fit none, no aspect, tilts or seam added by a test */
	rc = tu_run(&out,
		    "'%s/bin/catacal-calib' -q --fit none -p '%s/data/paper.pattern' "
		    "'%s/data/paper-320x240.pgm' -o '%s'",
		    BUILD_DIR, TOP, TOP, tu_tmp("m7.params"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	{
		struct catacal_params p;
		struct catacal_diag d;
		double v[8];

		ck_assert(catacal_params_read(tu_tmp("m7.params"), &p, &d) == CATACAL_OK);
		catacal_model_get_params(&p.model, v);
		for (i = 0; i < 8; i++)
			c[i] = (long)(v[i] < 0 ? v[i] * 1e6 - 0.5 : v[i] * 1e6 + 0.5);
	}
	ck_assert(parse_model(target, m));
	for (i = 0; i < 8; i++)
		ck_assert_msg(labs(m[i] - c[i]) <= 1,
			      "parameter %d: Cortex-M7 %ld, catacal-calib %ld "
			      "(x 1e6)",
			      i, m[i], c[i]);
	free(target);
}
END_TEST

Suite *catacal_suite_m7(void);

Suite *catacal_suite_m7(void)
{
	Suite *s = suite_create("m7");
	TCase *tc = tu_tcase("qemu", 300);

	tcase_add_test(tc, t_m7_qemu);
	suite_add_tcase(s, tc);
	return s;
}
