/* A plugin's cross-parameter check, before anything runs. A 2.3 plugin's check_ctx
 * reports through ctx->host->error as every other hook does; the host it gets here has
 * no run behind it: error keeps the message, log writes to stderr, summary and stream do
 * nothing, and friction_noise refuses. Older plugins' check writes into a buffer. */
#include <stdarg.h>
#include <string.h>

#include "pipeline_parts.h"

typedef struct check_core {
	const char *name;
	char *err;
	int errlen;
} check_core;

static int check_error(vm_ctx *ctx, int code, const char *fmt, ...)
{
	check_core *c = ctx->core;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(c->err, c->errlen, fmt, ap);
	va_end(ap);
	return code;
}

static void check_log(vm_ctx *ctx, const char *fmt, ...)
{
	char buf[1024];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(buf, sizeof buf, fmt, ap);
	va_end(ap);
	fprintf(stderr, "vmflow: %s: %s\n", ((check_core *)ctx->core)->name, buf);
}

static void check_summary(vm_ctx *ctx, const char *key, double value)
{
}

static void check_summary_text(vm_ctx *ctx, const char *key, const char *value)
{
}

static vm_rng *check_stream(vm_ctx *ctx)
{
	return NULL;
}

static int check_friction_noise(vm_ctx *ctx, const vm_eval *at, const double *xi, double *out)
{
	return check_error(ctx, VM_EPLUGIN, "no friction matrix before the run");
}

static int check_threads(vm_ctx *ctx)
{
	return 1;
}

static void check_parallel(vm_ctx *ctx, int n, void (*fn)(void *arg, int k), void *arg)
{
	vm_pool_run(NULL, n, fn, arg); /* no run yet: in order, on the caller */
}

static const vm_host check_host = {
	check_error,  check_log,	    check_summary, check_summary_text,
	check_stream, check_friction_noise, check_threads, check_parallel};

int vm_plugin_check(const vm_plugin *p, const void *cfg, char *err, int errlen)
{
	err[0] = 0;
	if (p->check_ctx) {
		check_core c = {p->name, err, errlen};
		vm_ctx ctx = {.host = &check_host, .core = &c};
		int rc = p->check_ctx(cfg, &ctx);
		if (rc && !err[0])
			snprintf(err, errlen, "%s", vm_strerror(rc));
		return rc;
	}
	if (p->check && p->check(cfg, err, (size_t)errlen)) {
		if (!err[0])
			snprintf(err, errlen, "rejected its parameters without saying why");
		return VM_ECONFIG;
	}
	return VM_OK;
}
