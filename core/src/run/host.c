/* The functions the core lends to plugins (vm_host, SQLite-style), and how a plugin's
 * failure reaches the user: its message, where it is configured, what it was doing. */
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "run_state.h"

static int host_error(vm_ctx *ctx, int code, const char *fmt, ...)
{
	vm_run *r = ctx->core;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(r->err, sizeof r->err, fmt, ap);
	va_end(ap);
	return code;
}

static void host_log(vm_ctx *ctx, const char *fmt, ...)
{
	char buf[1024];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(buf, sizeof buf, fmt, ap);
	va_end(ap);
	const vm_run *r = ctx->core;
	fprintf(stderr, "vmflow: %s: %s\n", r->caller ? r->caller : "core", buf);
}

static void host_summary(vm_ctx *ctx, const char *key, double value)
{
	vm_summary_put_num(&((vm_run *)ctx->core)->sum, key, value);
}

static void host_summary_text(vm_ctx *ctx, const char *key, const char *value)
{
	vm_summary_put_text(&((vm_run *)ctx->core)->sum, key, value);
}

static vm_rng *host_stream(vm_ctx *ctx)
{
	vm_run *r = ctx->core;
	return r->initing ? vm_inst_stream(r, r->initing) : NULL;
}

static int host_friction_noise(vm_ctx *ctx, const vm_eval *at, const double *xi, double *out)
{
	vm_run *r = ctx->core;
	const vm_plugin *p = r->dissipation.slot->p;
	if (!p->noise)
		return host_error(ctx, VM_EPLUGIN, "the dissipation plugin %s gives no factor of "
				  "its friction matrix (no noise hook), which thermal noise needs",
				  p->name);
	const char *caller = r->caller;
	r->caller = p->name;
	int rc = p->noise(r->dissipation.state, ctx, at, xi, out);
	r->caller = caller;
	return rc;
}

static int host_threads(vm_ctx *ctx)
{
	return vm_pool_threads(((vm_run *)ctx->core)->pool);
}

static void host_parallel(vm_ctx *ctx, int n, void (*fn)(void *arg, int k), void *arg)
{
	vm_pool_run(((vm_run *)ctx->core)->pool, n, fn, arg);
}

const vm_host vm_host_table = {host_error, host_log, host_summary, host_summary_text,
			       host_stream, host_friction_noise, host_threads, host_parallel};

int vm_run_fail(vm_run *r, vm_diag *d, const vm_slot *s, const char *what, int rc)
{
	/* an observer returns VM_EIO for any failure of its files (vmflow/output.h; one
	 * built before VM_EREAD existed returns it for a file it could not read too): one
	 * the file service met for want of memory is the machine's memory, and one it could
	 * not read is that, not a disk full */
	if (rc == VM_EIO && r->io_code)
		rc = r->io_code;
	r->io_code = 0;
	vm_diag_add(d, "%s: error: %s (plugin %s) %s failed at step %ld, t = %g: %s", s->where,
		    s->path, s->p->name, what, r->ctx.step, r->ctx.t,
		    r->err[0] ? r->err : vm_strerror(rc));
	r->err[0] = 0;
	return rc ? rc : VM_EPLUGIN;
}
