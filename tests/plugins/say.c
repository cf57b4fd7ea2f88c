/* say: a test-only observer that writes a line to the run's messages (host->log) at each
 * sample: a message in the middle of a run, where a closed pipe meets it (tests/resume.sh,
 * SIGPIPE). */
#include "vmflow/plugin.h"

static int init(void **out, const void *c, vm_ctx *ctx)
{
	(void)c;
	(void)ctx;
	*out = NULL;
	return VM_OK;
}

static int sample(void *s, vm_ctx *ctx, const vm_sampling *smp)
{
	(void)s;
	(void)smp;
	ctx->host->log(ctx, "t = %g", ctx->t);
	return VM_OK;
}

static const vm_plugin desc = {VM_PLUGIN_INIT,
			       .kind = VM_KIND_OBSERVER,
			       .name = "say",
			       .doc = "test only: a line of the run's messages at each sample",
			       .init = init,
			       .sample = sample};
VM_PLUGIN_EXPORT(desc)
