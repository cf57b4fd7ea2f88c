/* The io layer (see base/base.h for the layers): files in and out. Input files opened
 * as regular files only, state files read and written (vmflow/state.h), and the run
 * folder that every file of a run is made in. Needs tissue/ (a state is a mesh) and base/.
 * The plugins' file service on top of the run folder (vmflow/output.h) is the run's: it
 * lives in run/. */
#ifndef VMFLOW_IO_H
#define VMFLOW_IO_H

#include <errno.h>

#include "../tissue/tissue.h"
#include "vmflow/state.h"

/* ---- input files ---- */
/* Open a regular file for reading: a directory, FIFO, device or socket is refused with
 * what it is ("is a directory"), an unopenable file with strerror; err says which.
 * *size is the file's length in bytes. */
FILE *vm_open_input(const char *path, long long *size, char *err, int errlen);
/* Read a whole regular file (NUL-terminated, *len bytes, which may hold NULs of their own);
 * an empty file or one longer than max bytes is refused. malloc'd; NULL with err. */
char *vm_read_input(const char *path, size_t max, size_t *len, char *err, int errlen);

/* ---- state files ---- */
/* Add a state reader's message about path to d: "path:LINE:COL: error: ..." when the
 * message starts with its place, "path: error: ..." otherwise. */
void vm_state_diag(vm_diag *d, const char *path, const char *err);

/* ---- the run folder (outdir.c) ----
 * Every file a run writes in its folder is made relative to one descriptor of the
 * folder, never through a symbolic link, and listed (as it is made) in DIR/.vmflow-files;
 * the folder is locked (flock on DIR/.vmflow.lock) until vm_outdir_close. Names are
 * relative ("log.csv", "vtk/frame_000001.vtp"); missing subfolders are made. Functions
 * with msg write one sentence naming the file into it on failure. */
typedef struct vm_outdir vm_outdir;
enum {
	VM_OUT_NEW,       /* refuse a folder holding an earlier run's files */
	VM_OUT_OVERWRITE, /* remove the files an earlier run listed, then as NEW */
	VM_OUT_RESUME,    /* continue the run whose files these are */
};
/* Make (unless resuming) and lock the folder path; every refusal goes to d. */
int vm_outdir_open(vm_outdir **out, const char *path, int mode, vm_diag *d);
/* Discards files not committed, releases the lock. NULL is fine. */
void vm_outdir_close(vm_outdir *o);
/* A file that grows sample by sample. VM_STREAM_NEW: made new (a name this run made
 * already is emptied); VM_STREAM_RESUME: opened as it is, at its start (the caller cuts
 * it back); VM_STREAM_APPEND: a name this run made already is continued at its end
 * (an observer started anew at a stage boundary), another is made new. */
enum { VM_STREAM_NEW, VM_STREAM_RESUME, VM_STREAM_APPEND };
FILE *vm_outdir_stream(vm_outdir *o, const char *name, int mode, char *msg, int len);
int vm_outdir_mkdir(vm_outdir *o, const char *name, char *msg, int len);
/* A file written whole: a stream on NAME.tmp; commit flushes, closes and renames it
 * over NAME (durable: fsync of the file and, after the rename, of its folder); discard
 * closes and removes it. A NAME that exists and is not this run's is never replaced. */
FILE *vm_outdir_create(vm_outdir *o, const char *name, char *msg, int len);
int vm_outdir_commit(vm_outdir *o, FILE *f, int durable, char *msg, int len);
void vm_outdir_discard(vm_outdir *o, FILE *f);
/* The whole of a file of the folder (malloc'd, NUL-terminated); VM_ENOTFOUND if absent,
 * VM_EREAD if it is there and cannot be read (not a regular file, changed while read),
 * VM_ENOMEM, VM_EIO if its folder cannot be opened. */
int vm_outdir_slurp(vm_outdir *o, const char *name, char **buf, size_t *n, char *msg, int len);
/* Remove everything this run made (a run that failed to start leaves nothing). */
void vm_outdir_remove_own(vm_outdir *o, vm_diag *d);

/* The code of a run-folder call's failure just met (before anything else touches errno):
 * VM_ENOMEM when it was for want of memory (an allocation, or the kernel's ENOMEM), else
 * VM_EIO. A run stopped by either is "interrupted", and its stopped_by says which. */
static inline int vm_io_code(void)
{
	return errno == ENOMEM ? VM_ENOMEM : VM_EIO;
}

/* Make path and its missing parents (mkdir -p); 0, or -1 with errno. */
int vm_mkdir_p(const char *path);

#endif
