/* libFuzzer target: the JSON state reader on arbitrary bytes. An accepted state must be
 * a valid mesh; a rejected one must say why. */
#include <stdlib.h>
#include <string.h>

#include "internal.h"

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size)
{
	vm_mesh *m = NULL;
	double t;
	char err[512] = "";
	int rc = vm_state_parse((const char *)data, (long)size, &m, &t, err, sizeof err);
	if (rc == VM_OK) {
		char e2[512];
		if (vm_mesh_validate(m, e2, sizeof e2))
			abort(); /* accepted an invalid mesh */
		vm_mesh_free(m);
	} else if (!err[0]) {
		abort();
	}
	return 0;
}
