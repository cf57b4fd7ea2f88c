/* Observers' files (see vmflow/output.h): thin wrappers of the run folder's calls
 * (outdir.c) that report through the plugin's error hook. */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "run/run_state.h"
#include "vmflow/output.h"

/* the run folder, or NULL (after saying so) in a run without outputs (vmflow check) */
static vm_outdir *folder(vm_ctx *ctx)
{
	vm_outdir *o = ctx->core ? vm_run_outdir(ctx->core) : NULL;
	if (!o)
		ctx->host->error(ctx, VM_EIO, "no output folder to write to (ctx->outdir is NULL)");
	return o;
}

int vm_output_resuming(vm_ctx *ctx)
{
	return ctx->core ? ((vm_run *)ctx->core)->resuming : 0;
}

/* Not resuming, a name this run made already is continued (an observer started anew at
 * a stage boundary): what it wrote stays, and the header is written once, into an empty
 * file. */
FILE *vm_output_open(vm_ctx *ctx, const char *name, const char *header)
{
	char msg[1500];
	vm_outdir *o = folder(ctx);
	int resuming = vm_output_resuming(ctx);
	FILE *f = o ? vm_outdir_stream(o, name, resuming ? VM_STREAM_RESUME : VM_STREAM_APPEND,
				       msg, sizeof msg)
		    : NULL;
	if (o && !f)
		ctx->host->error(ctx, VM_EIO, "%s", msg);
	if (!f)
		return NULL;
	if (!resuming && header && ftell(f) == 0)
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
	struct stat st;
	if (fflush(f) || fstat(fileno(f), &st))
		return VM_EIO;
	if (offset < 0 || offset > st.st_size)
		return VM_ESTATE;
	if (ftruncate(fileno(f), offset) || fseek(f, offset, SEEK_SET))
		return VM_EIO;
	return VM_OK;
}

int vm_output_read(vm_ctx *ctx, const char *name, char **buf, size_t *len)
{
	char msg[1500];
	vm_outdir *o = folder(ctx);
	if (!o)
		return VM_EIO;
	int rc = vm_outdir_slurp(o, name, buf, len, msg, sizeof msg);
	if (rc)
		ctx->host->error(ctx, VM_EIO, "%s", msg);
	return rc;
}

int vm_output_dir(vm_ctx *ctx, const char *name)
{
	char msg[1500];
	vm_outdir *o = folder(ctx);
	if (!o)
		return VM_EIO;
	if (vm_outdir_mkdir(o, name, msg, sizeof msg)) {
		ctx->host->error(ctx, VM_EIO, "%s", msg);
		return VM_EIO;
	}
	return VM_OK;
}

FILE *vm_output_create(vm_ctx *ctx, const char *name)
{
	char msg[1500];
	vm_outdir *o = folder(ctx);
	FILE *f = o ? vm_outdir_create(o, name, msg, sizeof msg) : NULL;
	if (o && !f)
		ctx->host->error(ctx, VM_EIO, "%s", msg);
	return f;
}

int vm_output_commit(vm_ctx *ctx, FILE *f)
{
	char msg[1500];
	vm_outdir *o = folder(ctx);
	if (!o)
		return VM_EIO;
	if (vm_outdir_commit(o, f, 0, msg, sizeof msg)) {
		ctx->host->error(ctx, VM_EIO, "%s", msg);
		return VM_EIO;
	}
	return VM_OK;
}

void vm_output_discard(vm_ctx *ctx, FILE *f)
{
	vm_outdir *o = ctx->core ? vm_run_outdir(ctx->core) : NULL;
	if (o)
		vm_outdir_discard(o, f);
}

/* ---- an observer's cell track ---- */
int vm_cell_track_init(vm_cell_track *t, vm_ctx *ctx, const char *name, const char *header)
{
	t->name = name;
	t->nc = ctx->mesh->nc;
	t->x0 = malloc(4 * (size_t)t->nc * sizeof(double));
	if (!t->x0)
		return VM_ENOMEM;
	t->c = t->x0 + 2 * t->nc;
	if (!ctx->outdir) /* vmflow check: nothing is sampled */
		return VM_OK;
	t->f = vm_output_open(ctx, name, header);
	return t->f ? VM_OK : VM_EIO;
}

void vm_cell_track_centres(vm_cell_track *t, const vm_mesh *m)
{
	for (int k = 0; k < t->nc; k++)
		vm_cell_centre_unwrapped(m, k, t->c + 2 * k);
	if (!t->started)
		memcpy(t->x0, t->c, 2 * (size_t)t->nc * sizeof(double));
	t->started = 1;
}

int vm_cell_track_flush(vm_cell_track *t, vm_ctx *ctx)
{
	if (t->f && fflush(t->f))
		return ctx->host->error(ctx, VM_EIO, "cannot write %s", t->name);
	return VM_OK;
}

int vm_cell_track_save(vm_cell_track *t, vm_ctx *ctx, FILE *f)
{
	long off = vm_output_mark(t->f);
	if (off < 0)
		return ctx->host->error(ctx, VM_EIO, "cannot write %s", t->name);
	return vm_put(f, &off, sizeof off, 1) || vm_put(f, &t->started, sizeof t->started, 1) ||
	       vm_put(f, t->x0, sizeof(double), 2 * (size_t)t->nc);
}

int vm_cell_track_load(vm_cell_track *t, vm_ctx *ctx, FILE *f)
{
	long off;
	if (vm_get(f, &off, sizeof off, 1) || vm_get(f, &t->started, sizeof t->started, 1) ||
	    vm_get(f, t->x0, sizeof(double), 2 * (size_t)t->nc))
		return VM_EIO;
	int rc = vm_output_cut(t->f, off);
	return rc ? ctx->host->error(ctx, VM_EIO, "%s is shorter than at the checkpoint", t->name) : VM_OK;
}

void vm_cell_track_free(vm_cell_track *t)
{
	if (t->f)
		fclose(t->f);
	free(t->x0);
}
