/* The pipeline loader's parts, private to it: pipeline.c reads the file's run-wide
 * sections and its stages, stage.c fills one stage's plugin slots, window.c resolves
 * when observers sample. */
#ifndef VMFLOW_PIPELINE_PARTS_H
#define VMFLOW_PIPELINE_PARTS_H

#include "config.h"

/* Validate the plugin sections (boundary, forces, dissipation, integrator, observers) and
 * t1 of tree into st; tree gains the defaults. Returns the number of errors. */
int vm_stage_fill(vm_pipeline *pl, vm_diag *d, vm_node *tree, vm_stage *st);
void vm_stage_free(vm_stage *st);

/* An observer's `window` (window.c); errors at its place. */
int vm_window_parse(vm_diag *d, const vm_node *w, const char *path, vm_window *out);
/* Every stage's observers: windows into absolute times, intervals into steps. */
int vm_observers_resolve(vm_diag *d, vm_pipeline *pl);

/* A plugin's own check of its filled config (check_ctx, or check for a plugin older than
 * ABI 2.3): VM_OK, or a code with why in err. */
int vm_plugin_check(const vm_plugin *p, const void *cfg, char *err, int errlen);

/* The t1 section's table, for docs. */
const vm_param *vm_t1_params(int *n);

/* An empty mapping node (a section the file leaves to its defaults), or NULL out of
 * memory. */
vm_node *vm_node_new_map(const char *file);
/* map[key] = an empty node of type (VM_N_MAP, VM_N_SEQ): the new node, or NULL after
 * "out of memory" at file, for what */
vm_node *vm_cfg_add_empty(vm_diag *d, vm_node *map, const char *key, int type, const char *what);

#endif
