/* Resumable output streams for observers (see vmflow/output.h). */
#include <unistd.h>

#include "vmflow/output.h"

FILE *vm_output_open(vm_ctx *ctx, const char *name, const char *header)
{
	char path[4200];
	snprintf(path, sizeof path, "%s/%s", ctx->outdir, name);
	FILE *f = fopen(path, ctx->resuming ? "r+" : "w");
	if (!f) {
		ctx->host->error(ctx, "cannot %s %s", ctx->resuming ? "reopen" : "write", path);
		return NULL;
	}
	if (!ctx->resuming && header)
		fputs(header, f);
	return f;
}

long vm_output_mark(FILE *f)
{
	if (fflush(f))
		return -1;
	return ftell(f);
}

int vm_output_cut(FILE *f, long offset)
{
	if (fflush(f) || ftruncate(fileno(f), offset) || fseek(f, offset, SEEK_SET))
		return VM_EIO;
	return VM_OK;
}
