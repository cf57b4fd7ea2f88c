/* render: a cairo RGB24 image as an 8-bit RGB PNG (png_rgb.c) */
#ifndef VMFLOW_PNG_RGB_H
#define VMFLOW_PNG_RGB_H

#include <stdio.h>

/* The w x h image (rows stride bytes apart, pixels 0x00RRGGBB in native order) as a PNG
 * into f. 1, or 0 on a write error or out of memory. */
int vm_png_rgb(FILE *f, const unsigned char *pixels, int w, int h, int stride);

#endif
