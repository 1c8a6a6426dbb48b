/*
 * catacal_version(): the loaded library says which version it is, and the header's,
 * the library's and the Makefile's versions agree.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "catacal.h"
#include "testutil.h"

START_TEST(t_runtime_matches_headers)
{
	char want[32];
	ck_assert_str_eq(catacal_version(), CATACAL_VERSION_STRING);
	snprintf(want, sizeof want, "%d.%d.%d", CATACAL_VERSION_MAJOR, CATACAL_VERSION_MINOR,
	         CATACAL_VERSION_PATCH);
	ck_assert_str_eq(catacal_version(), want);
	ck_assert_int_eq(catacal_version_number(), CATACAL_VERSION_MAJOR * 10000 +
	                                               CATACAL_VERSION_MINOR * 100 +
	                                               CATACAL_VERSION_PATCH);
}
END_TEST

/* the shared library the Makefile builds carries the header's version in its file name,
   and its SONAME the major: a version bumped in one place only fails here */
START_TEST(t_shared_library_named_by_version)
{
	char path[512], *out = NULL, soname[64];
	int rc;
	snprintf(path, sizeof path, "%s/libcatacal.so.%s", BUILD_DIR, CATACAL_VERSION_STRING);
	ck_assert_msg(access(path, R_OK) == 0, "%s is missing: Makefile VERSION and "
	              "CATACAL_VERSION_STRING differ", path);
	rc = tu_run(&out, "readelf -d %s | grep SONAME", path);
	ck_assert_int_eq(rc, 0);
	snprintf(soname, sizeof soname, "[libcatacal.so.%d]", CATACAL_ABI_VERSION);
	ck_assert_msg(strstr(out, soname) != NULL, "SONAME is not %s: %s", soname, out);
	free(out);
}
END_TEST

Suite *catacal_suite_version(void);
Suite *catacal_suite_version(void)
{
	Suite *s = suite_create("version");
	TCase *tc = tu_tcase("version", 10);
	tcase_add_test(tc, t_runtime_matches_headers);
	tcase_add_test(tc, t_shared_library_named_by_version);
	suite_add_tcase(s, tc);
	return s;
}
