/* What observers of cell motion over their window share (angles, mean_velocity), built
 * into each of them (plugins/CMakeLists.txt): a table growing by a row per sample, and
 * each cell's unwrapped centre at the first sample. init opens the table (not in a run
 * without outputs: then f is NULL); save and load carry the table's length and the
 * centres through a checkpoint. Made of the plugin API only (vmflow/output.h). */
#ifndef VMFLOW_OBSERVER_CELL_TRACK_H
#define VMFLOW_OBSERVER_CELL_TRACK_H

#include <stdio.h>

#include "vmflow/output.h"

typedef struct vm_cell_track {
	FILE *f;
	const char *name; /* the table's file name */
	int nc, started;  /* started: the first sample set x0 */
	double *x0, *c;   /* [2 nc] each: the centres at the first sample, and now */
} vm_cell_track;
int vm_cell_track_init(vm_cell_track *t, vm_ctx *ctx, const char *name, const char *header);
/* Each cell's unwrapped centre now into t->c (the first call also sets x0). */
void vm_cell_track_centres(vm_cell_track *t, const vm_mesh *m);
int vm_cell_track_flush(vm_cell_track *t, vm_ctx *ctx);
int vm_cell_track_save(vm_cell_track *t, vm_ctx *ctx, FILE *f);
int vm_cell_track_load(vm_cell_track *t, vm_ctx *ctx, FILE *f);
void vm_cell_track_free(vm_cell_track *t);

#endif
