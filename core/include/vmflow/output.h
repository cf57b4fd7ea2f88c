/* Output streams of observers (CSV files that grow sample by sample), resumable. */
#ifndef VMFLOW_OUTPUT_H
#define VMFLOW_OUTPUT_H

#include <stdio.h>

#include "vmflow/plugin.h"

/* Open ctx->outdir/name for appending samples. A new run creates it and writes header;
 * a resumed run (ctx->resuming) opens the existing file unchanged, and the observer's
 * load() then cuts it back with vm_output_cut(). NULL (after ctx->host->error) on
 * failure. */
FILE *vm_output_open(vm_ctx *ctx, const char *name, const char *header);

/* Flush f and return its length, for an observer's save(); -1 on a write error. */
long vm_output_mark(FILE *f);

/* Truncate f to offset and continue writing there (load() of a resumed run). */
int vm_output_cut(FILE *f, long offset);

#endif
