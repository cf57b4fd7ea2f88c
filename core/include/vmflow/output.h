/* Files of observers. Every file an observer writes lives in the run folder
 * (ctx->outdir) and is made through these calls: relative to the folder, never through
 * a symbolic link, and listed in DIR/.vmflow-files, so that --overwrite removes exactly
 * what runs wrote. A name is relative ("msd.csv", "vtk/frame_000001.vtp"); missing
 * subfolders are made. On failure each call has said why through ctx->host->error, and
 * the observer returns VM_EIO. */
#ifndef VMFLOW_OUTPUT_H
#define VMFLOW_OUTPUT_H

#include <stdio.h>

#include "vmflow/plugin.h"

/* A stream that grows sample by sample (CSV rows), resumable. A new run creates it and
 * writes header; a resumed run (vm_output_resuming) opens the existing file unchanged,
 * and the observer's load() then cuts it back with vm_output_cut(). The observer fcloses
 * it. */
FILE *vm_output_open(vm_ctx *ctx, const char *name, const char *header);

/* 1 while a run resumed from a checkpoint starts its plugins (init, then load): an
 * observer reopens what it wrote instead of making it anew. */
int vm_output_resuming(vm_ctx *ctx);

/* Flush f and return its length, for an observer's save(); -1 on a write error. */
long vm_output_mark(FILE *f);

/* Truncate f to offset and continue writing there (load() of a resumed run). Only
 * back: VM_ESTATE if the file is shorter than offset (changed since the checkpoint). */
int vm_output_cut(FILE *f, long offset);

/* The whole of a file of the run folder (malloc'd, NUL-terminated, *len bytes; free()
 * it), read without following links: what the core wrote there (pipeline.resolved.yaml).
 * VM_ENOTFOUND if it is absent, VM_EREAD if it cannot be read, VM_ENOMEM: the observer
 * returns that code (a run an unreadable file stops has failed; one out of memory is
 * interrupted); one that returns VM_EIO instead (written before VM_EREAD) is taken for
 * what the read met. */
int vm_output_read(vm_ctx *ctx, const char *name, char **buf, size_t *len);

/* Make the subfolder name now (in init: a problem shows before the run starts). */
int vm_output_dir(vm_ctx *ctx, const char *name);

/* A file written whole: create gives a stream on a temporary name; commit flushes,
 * closes and renames it to name, so a reader sees the old file or the new one, never
 * half of one; discard closes it and removes the temporary. Exactly one of the two
 * for every stream create gave. */
FILE *vm_output_create(vm_ctx *ctx, const char *name);
int vm_output_commit(vm_ctx *ctx, FILE *f);
void vm_output_discard(vm_ctx *ctx, FILE *f);

#endif
