/* An 8-bit RGB PNG of a cairo RGB24 image, deflated for speed (render.c).
 *
 * cairo's own writer goes through libpng at zlib's default level with adaptive row
 * filters: two thirds of a frame's time, 35 of 53 ms for a 1400-pixel 48 x 14 channel.
 * Frames are flat colour and thin lines: the Sub filter (each byte less the one a pixel
 * to its left) and zlib's fastest level make files about as small, in a fifth of the
 * time. Chunks per the PNG specification (ISO/IEC 15948): signature, IHDR, one IDAT,
 * IEND, each with its CRC-32. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "png_rgb.h"

static void be32(unsigned char *p, uint32_t v)
{
	p[0] = (unsigned char)(v >> 24);
	p[1] = (unsigned char)(v >> 16);
	p[2] = (unsigned char)(v >> 8);
	p[3] = (unsigned char)v;
}

/* one chunk: length, type, data, CRC of type and data; 0 on a write error */
static int chunk(FILE *f, const char *type, const unsigned char *data, uint32_t len)
{
	unsigned char head[8], tail[4];
	be32(head, len);
	memcpy(head + 4, type, 4);
	uLong crc = crc32(0L, (const Bytef *)type, 4);
	if (len)
		crc = crc32(crc, data, len);
	be32(tail, (uint32_t)crc);
	return fwrite(head, 1, 8, f) == 8 && (!len || fwrite(data, 1, len, f) == len) &&
	       fwrite(tail, 1, 4, f) == 4;
}

int vm_png_rgb(FILE *f, const unsigned char *pixels, int w, int h, int stride)
{
	static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
	size_t row = 1 + 3 * (size_t)w, raw_len = row * (size_t)h;
	unsigned char *raw = malloc(raw_len ? raw_len : 1);
	uLong bound = compressBound((uLong)raw_len);
	unsigned char *z = raw ? malloc(bound) : NULL;
	if (!raw || !z) {
		free(raw);
		free(z);
		return 0;
	}
	for (int y = 0; y < h; y++) {
		const uint32_t *px = (const uint32_t *)(pixels + (size_t)y * stride);
		unsigned char *out = raw + (size_t)y * row;
		unsigned char prev[3] = {0, 0, 0};
		*out++ = 1; /* Sub */
		for (int x = 0; x < w; x++) {
			unsigned char rgb[3] = {(unsigned char)(px[x] >> 16), (unsigned char)(px[x] >> 8),
						(unsigned char)px[x]};
			for (int k = 0; k < 3; k++) {
				*out++ = (unsigned char)(rgb[k] - prev[k]);
				prev[k] = rgb[k];
			}
		}
	}
	uLongf zlen = bound;
	int ok = compress2(z, &zlen, raw, (uLong)raw_len, Z_BEST_SPEED) == Z_OK;
	unsigned char ihdr[13];
	be32(ihdr, (uint32_t)w);
	be32(ihdr + 4, (uint32_t)h);
	ihdr[8] = 8;  /* bits per sample */
	ihdr[9] = 2;  /* RGB */
	ihdr[10] = 0; /* deflate */
	ihdr[11] = 0; /* adaptive filtering, the filter byte per row */
	ihdr[12] = 0; /* no interlace */
	ok = ok && fwrite(sig, 1, 8, f) == 8 && chunk(f, "IHDR", ihdr, 13) &&
	     chunk(f, "IDAT", z, (uint32_t)zlen) && chunk(f, "IEND", NULL, 0);
	free(raw);
	free(z);
	return ok;
}
