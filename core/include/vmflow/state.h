/* State files (JSON, docs/state-format.md). */
#ifndef VMFLOW_STATE_H
#define VMFLOW_STATE_H

#include <stdio.h>

#include "vmflow/mesh.h"

/* Write atomically (temporary file, then rename). with_fv adds force and velocity.
 * VM_ENUMERIC (nothing written) if a value to write is not finite. For a file of a
 * path the user named; a run's own folder is written through vm_output_create. */
int vm_state_write(const char *path, const vm_mesh *m, double t, int with_fv);
/* The same JSON into f; VM_ENUMERIC before writing anything, VM_EIO on a write error. */
int vm_state_fwrite(FILE *f, const vm_mesh *m, double t, int with_fv);

/* The most vertices a cell of a state may have: the mesh gives every cell the room of the
 * largest, and a vertex model's cells have 4 to ~12. */
#define VM_STATE_CELL_MAX 30

/* Read and validate; on failure err says what is wrong ("LINE:COL: ..." first when it is
 * at a place in the file) and *out is untouched. Time and memory are linear in the file:
 * the JSON is streamed into the mesh (see core/src/json_in.h). */
int vm_state_read(const char *path, vm_mesh **out, double *t, char *err, int errlen);
/* The same from len bytes of JSON in memory. */
int vm_state_parse(const char *buf, long len, vm_mesh **out, double *t, char *err, int errlen);

#endif
