/*
 * The one Check runner: every tests/check_<module>.c contributes a suite, listed in the
 * generated suites.inc. Runs them all and ends with Check's summary line.
 *
 *   check_catacal                 all suites
 *   check_catacal SUITE [TCASE]   one suite (and one test case); CK_RUN_SUITE works too
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"

#define SUITE(name) Suite *catacal_suite_##name(void);
#include "suites.inc"
#undef SUITE

int main(int argc, char **argv)
{
	Suite *(*const makers[])(void) = {
#define SUITE(name) catacal_suite_##name,
#include "suites.inc"
#undef SUITE
	};
	SRunner *sr = NULL;
	size_t i;
	int failed, run;

	for (i = 0; i < sizeof makers / sizeof makers[0]; i++) {
		if (!sr)
			sr = srunner_create(makers[i]());
		else
			srunner_add_suite(sr, makers[i]());
	}
	if (!sr)
		return EXIT_FAILURE;
	srunner_run(sr, argc > 1 ? argv[1] : NULL, argc > 2 ? argv[2] : NULL, CK_ENV);
	failed = srunner_ntests_failed(sr);
	run = srunner_ntests_run(sr);
	if (failed) /* Check prints the failures after its summary: repeat it as the last line */
		printf("%d%%: Checks: %d, Failures or errors: %d\n",
		       run ? 100 * (run - failed) / run : 0, run, failed);
	srunner_free(sr);
	return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
