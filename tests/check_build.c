/*
 * Promises about the build itself: the core is freestanding (its objects need nothing but
 * libm and memcpy/memset/memmove, and hold no writable globals), the shared library
 * exports catacal_ symbols only, every error code has its own message, the tools answer
 * --help and --version, and `make install` gives a library that an outside program can
 * build against with pkg-config.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "testutil.h"

/* The libm functions the core may call. */
static const char *const allowed_undefined[] = {
	"memcpy", "memset", "memmove", "sqrt", "sqrtf", "cbrt", "hypot", "exp", "expf", "log",
	"logf", "log1p", "pow", "sin", "sinf", "cos", "cosf", "tan", "atan", "atan2", "atan2f",
	"asin", "acos", "floor", "floorf", "ceil", "ceilf", "round", "lround", "fmod", "fabs",
	"fmin", "fmax", "sincos", "trunc", "nearbyint", "rint", "lrint", "modf", "erf", "erfc",
	"tanh", "sinh", "cosh", "exp2", "log2", "log10", "copysign",
};

static int allowed(const char *sym)
{
	size_t i;

	/* libgcc's compiler-support routines (ARM EABI helpers) are part of a freestanding
	 * implementation; sanitizer instrumentation of the test build is allowed too */
	if (strncmp(sym, "__aeabi_", 8) == 0)
		return 1;
	if (strncmp(sym, "__asan", 6) == 0 || strncmp(sym, "__ubsan", 7) == 0 ||
	    strncmp(sym, "__gcov", 6) == 0 || strcmp(sym, "__stack_chk_fail") == 0 ||
	    strcmp(sym, "_GLOBAL_OFFSET_TABLE_") == 0)
		return 1;
	for (i = 0; i < sizeof allowed_undefined / sizeof allowed_undefined[0]; i++)
		if (strcmp(sym, allowed_undefined[i]) == 0)
			return 1;
	return 0;
}

/* Is @p sym defined (a global text symbol) by one of the core objects? @p defs is the
 * output of `nm --defined-only` over them. Core objects may call each other. */
static int core_defines(const char *defs, const char *sym)
{
	const char *p = defs;
	size_t n = strlen(sym);

	while ((p = strstr(p, sym)) != NULL) {
		if (p - defs >= 3 && p[-1] == ' ' && p[-2] == 'T' && p[-3] == ' ' &&
		    (p[n] == '\n' || p[n] == '\0'))
			return 1;
		p += n;
	}
	return 0;
}

/* Fail on any undefined symbol of `nm -u` output that is not allowed; count them. */
static int check_undefined(char *nm_out, const char *defs)
{
	char *line, *save = NULL;
	int nsym = 0;

	for (line = strtok_r(nm_out, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
		char type[8], sym[256];

		if (sscanf(line, " %7s %255s", type, sym) != 2 || strcmp(type, "U") != 0)
			continue; /* file headers "x.o:" and blank lines */
		if (defs && core_defines(defs, sym))
			continue;
		nsym++;
		ck_assert_msg(allowed(sym), "core object needs '%s', which is not libm or mem*",
		              sym);
	}
	return nsym;
}

START_TEST(t_core_freestanding)
{
	char *out, *line, *save = NULL, *objects, *defs;
	int rc, nobj = 0, nsym = 0;

	rc = tu_run(&objects, "ls '%s'/obj/src/core/*.o '%s'/obj/src/core/detect/*.o",
	            BUILD_DIR, BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	for (line = objects; (line = strstr(line, ".o")); line += 2)
		nobj++;
	free(objects);
	ck_assert_int_ge(nobj, 5);

	/* undefined symbols of every core object, less those another core object defines */
	rc = tu_run(&defs, "nm --defined-only '%s'/obj/src/core/*.o '%s'/obj/src/core/detect/*.o",
	            BUILD_DIR, BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	rc = tu_run(&out, "nm -u '%s'/obj/src/core/*.o '%s'/obj/src/core/detect/*.o",
	            BUILD_DIR, BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	nsym = check_undefined(out, defs);
	free(out);
	free(defs);
	ck_assert_int_gt(nsym, 0); /* it does call libm: the check saw real output */

	/* no writable data: no .data / .bss symbols, global or static */
	rc = tu_run(&out, "nm '%s'/obj/src/core/*.o '%s'/obj/src/core/detect/*.o",
	            BUILD_DIR, BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	save = NULL;
	for (line = strtok_r(out, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
		char addr[64], type[8], sym[256];

		if (sscanf(line, "%63s %7s %255s", addr, type, sym) != 3)
			continue;
		ck_assert_msg(strchr("BbDdCGgSs", type[0]) == NULL || strncmp(sym, "__asan", 6) == 0 ||
		                  strncmp(sym, "__ubsan", 7) == 0 || strncmp(sym, ".L", 2) == 0,
		              "core object has writable data '%s' (type %s)", sym, type);
	}
	free(out);
}
END_TEST

START_TEST(t_core_cross_compiles)
{
	/* the core builds freestanding for a Cortex-M7 when the cross compiler is present */
	char *out, *defs;
	int rc = tu_run(NULL, "command -v arm-none-eabi-gcc >/dev/null");

	if (rc != 0) {
		printf("t_core_cross_compiles: arm-none-eabi-gcc not installed, skipped\n");
		return;
	}
	rc = tu_run(&out,
	            "make -s -C '%s' BUILD='%s' cross && nm -u '%s'/cortex-m/*.o '%s'/cortex-m/detect/*.o",
	            TOP, BUILD_DIR, BUILD_DIR, BUILD_DIR);
	ck_assert_msg(rc == 0, "cross compile failed:\n%s", out);
	rc = tu_run(&defs, "nm --defined-only '%s'/cortex-m/*.o '%s'/cortex-m/detect/*.o", BUILD_DIR,
	            BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	ck_assert_int_gt(check_undefined(out, defs), 0);
	free(out);
	free(defs);
}
END_TEST

START_TEST(t_exports)
{
	char *out, *line, *save = NULL;
	int rc, n = 0;

	rc = tu_run(&out, "nm -D --defined-only '%s'/libcatacal.so", BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	for (line = strtok_r(out, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
		char addr[64], type[8], sym[256];

		if (sscanf(line, "%63s %7s %255s", addr, type, sym) != 3)
			continue;
		if (strchr("TtDdBbRrVvWw", type[0]) == NULL)
			continue;
		if (strncmp(sym, "_init", 5) == 0 || strncmp(sym, "_fini", 5) == 0)
			continue;
		ck_assert_msg(strncmp(sym, "catacal_", 8) == 0, "exported symbol '%s' lacks the prefix",
		              sym);
		n++;
	}
	free(out);
	printf("exports: %d catacal_ symbols in libcatacal.so\n", n);
	ck_assert_int_gt(n, 30);
	rc = tu_run(&out, "readelf -d '%s'/libcatacal.so | grep SONAME", BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	ck_assert_msg(strstr(out, "[libcatacal.so." TU_STR(CATACAL_ABI_VERSION) "]") != NULL,
	              "SONAME: %s", out);
	free(out);
}
END_TEST

/* The converse of t_exports: every global symbol libcatacal.a defines is either exported by
 * libcatacal.so or spelt catacal__ (an internal, STYLE.md 1), so that a reader tells the API
 * from the internals at the call site. */
START_TEST(t_exports_converse)
{
	char *out;
	int rc, n;

	rc = tu_run(&out, "nm -g --defined-only '%s'/libcatacal.a | awk 'NF == 3 && $2 ~ /[TDRB]/ "
	            "{ print $3 }' | sort -u > '%s' && nm -D --defined-only '%s'/libcatacal.so | "
	            "awk 'NF == 3 { print $3 }' | sort -u > '%s' && wc -l < '%s'",
	            BUILD_DIR, tu_tmp("archive"), BUILD_DIR, tu_tmp("exports"), tu_tmp("archive"));
	ck_assert_int_eq(rc, 0);
	n = atoi(out);
	free(out);
	ck_assert_int_gt(n, 100); /* nm saw the archive */
	rc = tu_run(&out, "comm -23 '%s' '%s' | grep -v '^catacal__'", tu_tmp("archive"),
	            tu_tmp("exports"));
	ck_assert_msg(rc == 1, "global symbols of libcatacal.a neither exported nor catacal__:\n%s",
	              out);
	printf("exports converse: %d global symbols in libcatacal.a, all exported or catacal__\n", n);
	free(out);
}
END_TEST

/* The layer graph (tests/layers.sh): nothing includes from or links to a layer above it,
 * and firmware and tools use the library's public headers and exports only. The known
 * violations being removed are in tests/layers.allow, printed here at every run. */
START_TEST(t_layers)
{
	char *out;
	int rc = tu_run(&out, "sh '%s/tests/layers.sh' -r '%s' -b '%s'", TOP, TOP, BUILD_DIR);

	printf("%s", out);
	/* the whole output is printed above: Check's messages hold 4 kB at most */
	ck_assert_msg(rc == 0, "tests/layers.sh: layer violations (exit %d), listed above", rc);
	ck_assert_msg(strstr(out, " 0 violations") != NULL, "no summary line (output above)");
	/* it read the tree and the objects: the counts are not zero */
	ck_assert_msg(strstr(out, "layers: 0 files") == NULL && strstr(out, " 0 objects") == NULL,
	              "tests/layers.sh read nothing:\n%s", out);
	free(out);
}
END_TEST

/* A small tree with one violation of each kind: the script must name every one, and an
 * allow-list must excuse exactly what it lists and report its stale entries. */
START_TEST(t_layers_fails)
{
	static const struct {
		const char *path, *text;
	} files[] = {
		{"include/catacal/file.h", "/* a host header */\n"},
		{"include/catacal/model.h", "/* a core header */\n"},
		{"src/core/bad.c", "#include \"catacal/model.h\"\n#include \"catacal/file.h\"\n"
		                   "#include <stdio.h>\n"},
		{"src/host/ok.c", "#include \"catacal/file.h\"\n#include \"../core/bad.c\"\n"},
		{"tools/tool.h", "/* a tool's header */\n"},
		{"firmware/up.c", "#include \"tool.h\"\n"},
		{"firmware/peek.c", "#include \"../src/host/ok.c\"\n"},
		{"tools/gpio.c", "#include <gpiod.h>\n"},
		{"up.c", "int catacal_zz_host(void);\nint catacal_zz_core(void);\n"
		         "int catacal_zz_core(void) { return catacal_zz_host(); }\n"},
		{"down.c", "int catacal_zz_host(void);\nint catacal_zz_host(void) { return 1; }\n"},
	};
	static const char *const expect[] = {
		"VIOLATION: include src/core/bad.c include/catacal/file.h: core includes from host",
		"VIOLATION: include src/core/bad.c <stdio.h>: the core is freestanding",
		"VIOLATION: include firmware/up.c tools/tool.h: firmware includes from tools",
		"VIOLATION: include firmware/peek.c src/host/ok.c: firmware reaches into the "
		"internals of host",
		"VIOLATION: include tools/gpio.c <gpiod.h>: only the firmware uses libgpiod",
		"VIOLATION: symbol src/core/up.o catacal_zz_host: core needs it from host",
		"layers: 8 files, 8 includes, 2 objects; 6 violations, 0 allowed",
	};
	const char *tree = tu_tmp("tree"), *allow = tu_tmp("layers.allow");
	char *out, path[4096];
	size_t i;
	int rc;

	rc = tu_run(&out, "mkdir -p '%s'/include/catacal '%s'/src/core '%s'/src/host '%s'/tools "
	            "'%s'/firmware '%s'/build/obj/src/core '%s'/build/obj/src/host",
	            tree, tree, tree, tree, tree, tree, tree);
	ck_assert_int_eq(rc, 0);
	free(out);
	for (i = 0; i < sizeof files / sizeof files[0]; i++) {
		snprintf(path, sizeof path, "%s/%s", tree, files[i].path);
		tu_write_file(path, files[i].text, strlen(files[i].text));
	}
	rc = tu_run(&out, "cd '%s' && cc -c up.c -o build/obj/src/core/up.o && "
	            "cc -c down.c -o build/obj/src/host/down.o", tree);
	ck_assert_msg(rc == 0, "%s", out);
	free(out);

	/* no allow-list: every violation is named, and the exit status says so */
	tu_write_file(allow, "", 0);
	rc = tu_run(&out, "sh '%s/tests/layers.sh' -r '%s' -b '%s/build' -a '%s'", TOP, tree, tree,
	            allow);
	printf("%s", out);
	ck_assert_msg(rc == 1, "exit %d, not 1:\n%s", rc, out);
	for (i = 0; i < sizeof expect / sizeof expect[0]; i++)
		ck_assert_msg(strstr(out, expect[i]) != NULL, "'%s' missing:\n%s", expect[i], out);
	/* what is allowed is not reported: the host may include the core's internals */
	ck_assert_msg(strstr(out, "src/host/ok.c src/core") == NULL, "%s", out);
	free(out);

	/* an allow-list excuses what it lists, and names the entry nothing matches */
	{
		static const char list[] = "# known\ninclude src/core/* include/catacal/*\n"
		                           "include src/core/bad.c <*>\ninclude firmware/* *\n"
		                           "include tools/gpio.c <gpiod.h>\n"
		                           "symbol src/core/*.o catacal_zz_*\n"
		                           "symbol tools/* nothing_matches_this\n";

		tu_write_file(allow, list, strlen(list));
	}
	rc = tu_run(&out, "sh '%s/tests/layers.sh' -r '%s' -b '%s/build' -a '%s'", TOP, tree, tree,
	            allow);
	ck_assert_msg(rc == 0, "exit %d with every violation listed:\n%s", rc, out);
	ck_assert_msg(strstr(out, "allowed (layers.allow:2): include src/core/bad.c "
	                          "include/catacal/file.h") != NULL, "%s", out);
	ck_assert_msg(strstr(out, "stale allow-list entry 7") != NULL, "%s", out);
	ck_assert_msg(strstr(out, "0 violations, 6 allowed") != NULL, "%s", out);
	free(out);
}
END_TEST

START_TEST(t_strerror)
{
	int code, known = 0, i;
	const char *seen[400];

	ck_assert_str_eq(catacal_strerror(CATACAL_OK), "success");
	ck_assert_str_eq(catacal_strerror(12345), "unknown error code");
	for (code = -1; code > -400; code--) {
		const char *msg = catacal_strerror(code);

		if (strcmp(msg, "unknown error code") == 0)
			continue;
		for (i = 0; i < known; i++)
			ck_assert_msg(strcmp(seen[i], msg) != 0, "code %d repeats a message: %s", code,
			              msg);
		seen[known++] = msg;
	}
	ck_assert_int_ge(known, 60);
	/* a few that tests elsewhere rely on */
	ck_assert(strcmp(catacal_strerror(CATACAL_E_MODEL_K), "unknown error code") != 0);
	ck_assert(strcmp(catacal_strerror(CATACAL_E_GRAB_TIMEOUT), "unknown error code") != 0);
}
END_TEST

START_TEST(t_tools_help)
{
	char *out, *list, *name, *save = NULL;
	int rc, ntools = 0;

	rc = tu_run(&list, "ls '%s'/bin", BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	for (name = strtok_r(list, "\n", &save); name; name = strtok_r(NULL, "\n", &save)) {
		rc = tu_run(&out, "'%s'/bin/%s --help", BUILD_DIR, name);
		ck_assert_msg(rc == 0 && strstr(out, "Usage:"), "%s --help: %d\n%s", name, rc, out);
		free(out);
		rc = tu_run(&out, "'%s'/bin/%s --version", BUILD_DIR, name);
		ck_assert_msg(rc == 0 && strstr(out, CATACAL_VERSION_STRING), "%s --version", name);
		free(out);
		rc = tu_run(&out, "'%s'/bin/%s --no-such-option", BUILD_DIR, name);
		ck_assert_msg(rc != 0, "%s accepted an unknown option", name);
		free(out);
		ntools++;
	}
	free(list);
	ck_assert_int_ge(ntools, 1);
}
END_TEST

START_TEST(t_project_tool)
{
	char *out;
	int rc;

	rc = tu_run(&out, "'%s'/bin/catacal-project --radii '%s'/data/paper.params", BUILD_DIR,
	            TOP);
	ck_assert_int_eq(rc, 0);
	ck_assert_msg(strstr(out, "238.0744") != NULL, "first point missing:\n%s", out);
	ck_assert(strstr(out, "82.4311") != NULL);
	ck_assert(strstr(out, "102 of 102 intersections inside the 320x240 image") != NULL);
	free(out);
	rc = tu_run(&out, "'%s'/bin/catacal-project '%s'/no.params", BUILD_DIR, TOP);
	ck_assert_int_ne(rc, 0);
	ck_assert(strstr(out, "no.params") != NULL);
	free(out);
}
END_TEST

static const char user_program[] =
	"#include <catacal.h>\n#include <stdio.h>\n"
	"int main(void) { struct catacal_model m; double px[2], pw[3] = {27.5, 0, 0};\n"
	"  catacal_model_default(&m);\n"
	"  if (catacal_model_project(&m, pw, px)) return 1;\n"
	"  printf(\"%.4f %.4f\\n\", px[0], px[1]); return 0; }\n";

START_TEST(t_install)
{
	char *out;
	const char *dest = tu_tmp("dest");
	int rc;

	rc = tu_run(&out, "make -s -C '%s' BUILD='%s' PREFIX=/opt/cc DESTDIR='%s' install", TOP,
	            BUILD_DIR, dest);
	ck_assert_msg(rc == 0, "make install failed:\n%s", out);
	free(out);
	rc = tu_run(&out,
	            "cd '%s/opt/cc' && test -f include/catacal.h && test -f include/catacal/model.h "
	            "&& test -f lib/libcatacal.a && test -L lib/libcatacal.so && "
	            "test -L lib/libcatacal.so." TU_STR(CATACAL_ABI_VERSION) " && test -f lib/libcatacal.so." CATACAL_VERSION_STRING
	            " && test -x bin/catacal-project && grep -q 'Requires.private: nlopt' "
	            "lib/pkgconfig/catacal.pc && grep -q 'Libs.private: -lm' lib/pkgconfig/catacal.pc",
	            dest);
	ck_assert_msg(rc == 0, "installed tree incomplete:\n%s", out);
	free(out);
	/* an outside program builds against the installed library through pkg-config */
	tu_write_file(tu_tmp("user.c"), user_program, strlen(user_program));
	rc = tu_run(&out,
	            "cd '%s' && export PKG_CONFIG_SYSROOT_DIR='%s' PKG_CONFIG_PATH='%s/opt/cc/lib/pkgconfig' && "
	            "cc -std=c99 -Wall -Werror %s user.c -o user $(pkg-config --cflags --libs "
	            "catacal) -Wl,-rpath,'%s/opt/cc/lib' && ./user",
	            tu_tmpdir(), dest, dest, CATACAL_TEST_CFLAGS, dest);
	ck_assert_msg(rc == 0 && strstr(out, "238.0744 92.1841"), "outside program:\n%s", out);
	free(out);
	/* LIBDIR is honoured, by the files and by catacal.pc (not a hard-coded lib/) */
	dest = tu_tmp("dest64");
	rc = tu_run(&out, "make -s -C '%s' BUILD='%s' PREFIX=/opt/cc LIBDIR=/opt/cc/lib64 "
	            "DESTDIR='%s' install && cd '%s/opt/cc' && test -f lib64/libcatacal.a && "
	            "test ! -e lib/libcatacal.a && test ! -e lib/pkgconfig && grep -qxF 'libdir=${prefix}/lib64' lib64/pkgconfig/catacal.pc "
	            "&& PKG_CONFIG_SYSROOT_DIR='%s' PKG_CONFIG_PATH='%s/opt/cc/lib64/pkgconfig' "
	            "pkg-config --libs catacal",
	            TOP, BUILD_DIR, dest, dest, dest, dest);
	ck_assert_msg(rc == 0 && strstr(out, "/opt/cc/lib64 -lcatacal"), "LIBDIR=lib64:\n%s", out);
	free(out);
}
END_TEST

Suite *catacal_suite_build(void);
Suite *catacal_suite_build(void)
{
	Suite *s = suite_create("build");
	TCase *tc = tu_tcase("symbols", 60);

	tcase_add_test(tc, t_core_freestanding);
	tcase_add_test(tc, t_core_cross_compiles);
	tcase_add_test(tc, t_exports);
	tcase_add_test(tc, t_exports_converse);
	tcase_add_test(tc, t_strerror);
	tcase_add_test(tc, t_layers);
	tcase_add_test(tc, t_layers_fails);
	suite_add_tcase(s, tc);
	tc = tu_tcase("tools", 120);
	tcase_add_test(tc, t_tools_help);
	tcase_add_test(tc, t_project_tool);
	tcase_add_test(tc, t_install);
	suite_add_tcase(s, tc);
	return s;
}
