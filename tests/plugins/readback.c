/* readback: a test-only observer that reads a file of the run folder (vm_output_read) at
 * each sample from time `from` on, as an observer reads its input mid-run: a file that is
 * there and cannot be read must fail the run, naming the file, never pass for a disk
 * full (tests/hostile_run.sh). */
#include <stdlib.h>

#include "vmflow/output.h"
#include "vmflow/plugin.h"

typedef struct cfg {
	char file[VM_STRING_MAX];
	double from;
	int eio;
} cfg;

static const vm_param params[] = {
	{"file", VM_PARAM_STRING, offsetof(cfg, file), "input.txt", 0, 0, "the file it reads",
	 NULL, 0},
	{"from", VM_PARAM_DOUBLE, offsetof(cfg, from), "0", 0, 1e9, "read from this time on",
	 NULL, 0},
	{"eio", VM_PARAM_BOOL, offsetof(cfg, eio), "false", 0, 0,
	 "return VM_EIO for any failure, as a plugin built before VM_EREAD does", NULL, 0},
};

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)ctx;
	*out = (void *)c;
	return VM_OK;
}

static int sample(void *s, vm_ctx *ctx, const vm_sampling *smp)
{
	(void)smp;
	const cfg *c = s;
	if (ctx->t < c->from)
		return VM_OK;
	char *buf;
	size_t len;
	int rc = vm_output_read(ctx, c->file, &buf, &len);
	if (rc)
		return c->eio ? VM_EIO : rc;
	free(buf);
	return VM_OK;
}

static const vm_plugin desc = {VM_PLUGIN_INIT,
			       .kind = VM_KIND_OBSERVER,
			       .name = "readback",
			       .doc = "test only: reads a file of the run folder at each sample",
			       .params = params,
			       .nparams = VM_NPARAMS(params),
			       .config_size = sizeof(cfg),
			       .init = init,
			       .sample = sample};
VM_PLUGIN_EXPORT(desc)
