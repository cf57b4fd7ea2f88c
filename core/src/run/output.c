/* The plugins' file service (vmflow/output.h): the run's folder lent to its observers.
 * Thin wrappers of the run folder's calls (io/outdir.c) that report through the plugin's
 * error hook; the run (run_state.h) says whether it is resuming, and which folder. */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "run_state.h"
#include "vmflow/output.h"

/* the run folder, or NULL (after saying so) in a run without outputs (vmflow check) */
static vm_outdir *folder(vm_ctx *ctx)
{
	vm_outdir *o = ctx->core ? ((vm_run *)ctx->core)->out : NULL;
	if (!o)
		ctx->host->error(ctx, VM_EIO, "no output folder to write to (ctx->outdir is NULL)");
	return o;
}

/* A failure of the folder's call just made (code), said through the plugin's error hook;
 * one for want of memory or of a file that could not be read is remembered, so that the
 * VM_EIO the observer returns (output.h; any observer built before VM_EREAD) is taken for
 * what it was (vm_run_fail) */
static int said_code(vm_ctx *ctx, int code, const char *msg)
{
	if (code == VM_ENOMEM || code == VM_EREAD)
		((vm_run *)ctx->core)->io_code = code;
	return ctx->host->error(ctx, code, "%s", msg);
}

static int said(vm_ctx *ctx, const char *msg)
{
	return said_code(ctx, vm_io_code(), msg);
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
		said(ctx, msg);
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
		said_code(ctx, rc, msg);
	return rc;
}

int vm_output_dir(vm_ctx *ctx, const char *name)
{
	char msg[1500];
	vm_outdir *o = folder(ctx);
	if (!o)
		return VM_EIO;
	if (vm_outdir_mkdir(o, name, msg, sizeof msg))
		return said(ctx, msg);
	return VM_OK;
}

FILE *vm_output_create(vm_ctx *ctx, const char *name)
{
	char msg[1500];
	vm_outdir *o = folder(ctx);
	FILE *f = o ? vm_outdir_create(o, name, msg, sizeof msg) : NULL;
	if (o && !f)
		said(ctx, msg);
	return f;
}

int vm_output_commit(vm_ctx *ctx, FILE *f)
{
	char msg[1500];
	vm_outdir *o = folder(ctx);
	if (!o)
		return VM_EIO;
	if (vm_outdir_commit(o, f, 0, msg, sizeof msg))
		return said(ctx, msg);
	return VM_OK;
}

void vm_output_discard(vm_ctx *ctx, FILE *f)
{
	vm_outdir *o = ctx->core ? ((vm_run *)ctx->core)->out : NULL;
	if (o)
		vm_outdir_discard(o, f);
}

/* ---- the core's own state files of the run folder ---- */
/* A state file of the run folder, with forces and velocities if they are finite;
 * VM_OK, or nonzero with the reason in msg. */
int vm_run_write_state(vm_run *r, const char *name, const vm_mesh *m, double t, char *msg,
		       int len)
{
	for (int with_fv = 1; with_fv >= 0; with_fv--) {
		FILE *f = vm_outdir_create(r->out, name, msg, len);
		if (!f)
			return vm_io_code();
		int rc = vm_state_fwrite(f, m, t, with_fv);
		if (rc == VM_ENUMERIC) {
			vm_outdir_discard(r->out, f);
			snprintf(msg, len, "%s/%s: the state holds a non-finite value",
				 r->o.outdir, name);
			continue;
		}
		if (rc) {
			vm_outdir_discard(r->out, f);
			snprintf(msg, len, "cannot write %s/%s (disk full?)", r->o.outdir, name);
			return rc;
		}
		return vm_outdir_commit(r->out, f, 0, msg, len);
	}
	return VM_ENUMERIC;
}
