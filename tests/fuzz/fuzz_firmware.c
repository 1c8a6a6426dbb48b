/*
 * The daemon's files: its configuration (robotd_config_parse(), memory; the pattern it
 * names is read relative to fuzz_dir(), which holds the paper's) and an install
 * manifest (install_read_gen() with verification, from fuzz_dir()/gen-000007/, which
 * also holds one file a manifest can list).
 */
#include <stdlib.h>
#include <string.h>

#include "catacal/robotd.h"
#include "fuzz.h"

/* data/paper.pattern's values */
static const char paper_pattern[] =
	"catacal_pattern = 1\ndiameter_mm = 55\nvertical_lines = 17\nhorizontal_lines = 6\n"
	"spacing_mm = 10\nline_width_mm = 1\ntop_z_mm = 0\nmargin_mm = 5\n";

/* what tests/fuzz/corpus/manifest/ lists: camera.params, 12 bytes, FNV-1a 6f229eb8d66c9f93 */
static const char gen_file[] = "hello robot\n";

int fuzz_config(const uint8_t *data, size_t size)
{
	static int ready;
	static struct robotd_config c;
	struct catacal_diag diag;
	char *text;
	int rc, i;

	if (!ready) {
		fuzz_file("paper.pattern", paper_pattern, sizeof paper_pattern - 1);
		ready = 1;
	}
	text = fuzz_text(data, size);
	rc = robotd_config_parse(text, "fuzz.conf", fuzz_dir(), &c, &diag);
	free(text);
	fuzz_check_rc("config parse", rc, &diag);
	if (rc != CATACAL_OK)
		return 0;
	if (catacal_pattern_check(&c.pattern) != CATACAL_OK)
		fuzz_fail("config", "accepted a configuration whose pattern fails its check");
	if (c.nviews < 0 || c.nviews > ROBOTD_MAX_VIEWS || c.ncontrols < 0 ||
	    c.ncontrols > ROBOTD_MAX_CONTROLS)
		fuzz_fail("config", "accepted %d views, %d controls", c.nviews, c.ncontrols);
	for (i = 0; i < c.nviews; i++)
		if (catacal_view_check(&c.views[i].view) != CATACAL_OK)
			fuzz_fail("config", "accepted view %d, which fails catacal_view_check()", i);
	if (!memchr(c.device, '\0', sizeof c.device) ||
	    !memchr(c.install_dir, '\0', sizeof c.install_dir) || !c.install_dir[0])
		fuzz_fail("config", "accepted a device or install directory it did not store");
	return 0;
}

int fuzz_manifest(const uint8_t *data, size_t size)
{
	static int ready;
	static struct install_gen g;
	struct catacal_diag diag;
	int rc, i;

	if (!ready) {
		fuzz_file_in("gen-000007", "camera.params", gen_file, sizeof gen_file - 1);
		ready = 1;
	}
	fuzz_file_in("gen-000007", "manifest", data, size);
	rc = install_read_gen(fuzz_dir(), "gen-000007", 1, &g, &diag);
	fuzz_check_rc("manifest read", rc, &diag);
	if (rc != CATACAL_OK)
		return 0;
	if (g.number != 7 || strcmp(g.name, "gen-000007") != 0 || g.nfiles < 0 ||
	    g.nfiles > INSTALL_MAX_FILES)
		fuzz_fail("manifest", "accepted generation %ld (%.64s) with %d files", g.number,
		          g.name, g.nfiles);
	for (i = 0; i < g.nfiles; i++)
		if (!memchr(g.files[i].name, '\0', sizeof g.files[i].name) ||
		    strcmp(g.files[i].name, "camera.params") != 0)
			fuzz_fail("manifest", "verified file %d, which does not exist", i);
	if (!memchr(g.previous, '\0', sizeof g.previous) ||
	    !memchr(g.created, '\0', sizeof g.created))
		fuzz_fail("manifest", "previous or created is not a string");
	return 0;
}
