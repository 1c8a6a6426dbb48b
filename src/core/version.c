/*
 * The library's version at run time, so that a program can tell which libcatacal.so it
 * was linked with at run time from the one whose headers it was compiled against.
 */
#include "catacal/common.h"

const char *catacal_version(void)
{
	return CATACAL_VERSION_STRING;
}

int catacal_version_number(void)
{
	return CATACAL_VERSION_MAJOR * 10000 + CATACAL_VERSION_MINOR * 100 + CATACAL_VERSION_PATCH;
}
