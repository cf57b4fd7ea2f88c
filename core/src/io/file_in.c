/* Opening input files (pipelines, states): regular files only, with the real reason when
 * one cannot be read. A directory, a FIFO or a device given as a config is a mistake to
 * name, not a "syntax error"; a FIFO must not block the open and a device must not be read
 * forever. */
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/io.h"

static const char *file_kind(mode_t m)
{
	return S_ISDIR(m)    ? "is a directory"
	       : S_ISFIFO(m) ? "is a FIFO (named pipe), not a regular file"
	       : S_ISSOCK(m) ? "is a socket, not a regular file"
	       : S_ISCHR(m)  ? "is a character device, not a regular file"
	       : S_ISBLK(m)  ? "is a block device, not a regular file"
			     : "is not a regular file";
}

FILE *vm_open_input(const char *path, long long *size, char *err, int errlen)
{
	/* O_NONBLOCK: opening a FIFO with no writer must not hang; cleared after the check */
	int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
	if (fd < 0) {
		snprintf(err, errlen, "cannot open: %s", strerror(errno));
		return NULL;
	}
	struct stat st;
	if (fstat(fd, &st)) {
		snprintf(err, errlen, "cannot read: %s", strerror(errno));
		close(fd);
		return NULL;
	}
	if (!S_ISREG(st.st_mode)) {
		snprintf(err, errlen, "%s", file_kind(st.st_mode));
		close(fd);
		return NULL;
	}
	int fl = fcntl(fd, F_GETFL);
	if (fl >= 0)
		fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
	FILE *f = fdopen(fd, "rb");
	if (!f) {
		snprintf(err, errlen, "cannot read: %s", strerror(errno));
		close(fd);
		return NULL;
	}
	*size = (long long)st.st_size;
	return f;
}

char *vm_read_input(const char *path, size_t max, size_t *len, char *err, int errlen)
{
	long long size;
	FILE *f = vm_open_input(path, &size, err, errlen);
	if (!f)
		return NULL;
	if (size == 0) {
		snprintf(err, errlen, "the file is empty");
		fclose(f);
		return NULL;
	}
	if ((unsigned long long)size > max) {
		snprintf(err, errlen, "the file has %lld bytes; at most %zu are read", size, max);
		fclose(f);
		return NULL;
	}
	char *buf = malloc((size_t)size + 1);
	if (!buf) {
		snprintf(err, errlen, "out of memory reading %lld bytes", size);
		fclose(f);
		return NULL;
	}
	/* the file may shrink or grow while it is read: take what is there, up to size */
	size_t n = fread(buf, 1, (size_t)size, f);
	if (ferror(f)) {
		snprintf(err, errlen, "cannot read: %s", strerror(errno));
		free(buf);
		fclose(f);
		return NULL;
	}
	fclose(f);
	if (n == 0) {
		snprintf(err, errlen, "the file is empty");
		free(buf);
		return NULL;
	}
	buf[n] = 0;
	*len = n;
	return buf;
}
