/* The cell track of observers of cell motion (cell_track.h). */
#include <stdlib.h>
#include <string.h>

#include "cell_track.h"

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
