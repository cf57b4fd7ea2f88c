/* State files (JSON, docs/state-format.md). */
#ifndef VMFLOW_STATE_H
#define VMFLOW_STATE_H

#include "vmflow/mesh.h"

/* Write atomically (temporary file, then rename). with_fv adds force and velocity. */
int vm_state_write(const char *path, const vm_mesh *m, double t, int with_fv);
/* Read and validate; on failure err says what is wrong and *out is untouched. */
int vm_state_read(const char *path, vm_mesh **out, double *t, char *err, int errlen);
/* The same from len bytes of JSON in memory. */
int vm_state_parse(const char *buf, long len, vm_mesh **out, double *t, char *err, int errlen);

#endif
