/* Replays a fuzzer's corpus (every file of the folders given) through its target, so
 * every input that ever found a bug stays a regression test in the normal suite. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);

int main(int argc, char **argv)
{
	int n = 0;
	for (int a = 1; a < argc; a++) {
		DIR *d = opendir(argv[a]);
		if (!d) {
			fprintf(stderr, "replay: cannot open %s\n", argv[a]);
			return 1;
		}
		struct dirent *e;
		while ((e = readdir(d))) {
			char path[4096];
			snprintf(path, sizeof path, "%s/%s", argv[a], e->d_name);
			struct stat st;
			if (stat(path, &st) || !S_ISREG(st.st_mode))
				continue;
			FILE *f = fopen(path, "rb");
			unsigned char *buf = malloc(st.st_size + 1);
			size_t len = f ? fread(buf, 1, st.st_size, f) : 0;
			if (f)
				fclose(f);
			LLVMFuzzerTestOneInput(buf, len);
			free(buf);
			n++;
		}
		closedir(d);
	}
	printf("replay: %d inputs, no crash\n", n);
	return n ? 0 : 1;
}
