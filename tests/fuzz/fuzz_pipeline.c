/* libFuzzer target: the pipeline loader on arbitrary bytes (YAML parse, --set-free
 * validation against every plugin schema). It must never crash, hang or leak, and a
 * rejected input must come with at least one message. */
#include <stdlib.h>
#include <string.h>

#include "internal.h"

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size)
{
	static vm_registry *reg; /* plugins stay loaded between inputs */
	if (!reg)
		reg = vm_registry_new();
	char *text = malloc(size + 1);
	memcpy(text, data, size);
	text[size] = 0;
	vm_diag d = {0};
	vm_pipeline *pl = vm_pipeline_load_text("fuzz.yaml", text, NULL, 0, reg, &d);
	if (!pl && d.n == 0)
		abort(); /* rejected without saying why */
	vm_pipeline_free(pl);
	vm_diag_free(&d);
	free(text);
	return 0;
}
