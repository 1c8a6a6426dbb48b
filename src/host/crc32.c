/*
 * CRC-32 (IEEE 802.3, reflected, as zlib's crc32()): the table file's checksum and the
 * onboard daemon's install manifest.
 */
#include "host.h"

void catacal_crc32_init(struct catacal_crc32 *c)
{
	uint32_t i, j, r;

	for (i = 0; i < 256; i++) {
		r = i;
		for (j = 0; j < 8; j++)
			r = r & 1 ? 0xEDB88320u ^ (r >> 1) : r >> 1;
		c->table[i] = r;
	}
	c->value = 0xFFFFFFFFu;
}

void catacal_crc32_add(struct catacal_crc32 *c, const void *data, size_t len)
{
	const uint8_t *p = data;
	uint32_t v = c->value;

	while (len--)
		v = c->table[(v ^ *p++) & 0xFFu] ^ (v >> 8);
	c->value = v;
}

uint32_t catacal_crc32_final(const struct catacal_crc32 *c)
{
	return c->value ^ 0xFFFFFFFFu;
}
