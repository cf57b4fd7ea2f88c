/* vmflow error codes: one X-macro list gives the enum, the names and the messages.
 * Negative = fatal for the run; VM_RETRY (positive) = recoverable, e.g. a rejected step.
 * The list only grows at its end. VM_EIO is a file that could not be written (a disk
 * full: the machine's, a run stopped by it is "interrupted" and resumes); VM_EREAD a file
 * that is there and could not be read (not a regular file, changed while read): a rerun
 * reads it again, so a run it stops has "failed" (docs/reliability.md). */
#ifndef VMFLOW_ERROR_H
#define VMFLOW_ERROR_H

#define VM_ERRNO_MAP(X)                                                        \
	X(NOMEM, -1, "out of memory")                                          \
	X(IO, -2, "input/output error")                                        \
	X(CONFIG, -3, "invalid configuration")                                 \
	X(PLUGIN, -4, "plugin error")                                          \
	X(ABI, -5, "plugin ABI mismatch")                                      \
	X(NOTFOUND, -6, "not found")                                           \
	X(STATE, -7, "invalid state file")                                     \
	X(MESH, -8, "invalid mesh")                                            \
	X(NUMERIC, -9, "numerical failure")                                    \
	X(INTERRUPT, -10, "interrupted")                                       \
	X(INVAL, -11, "invalid argument")                                      \
	X(READ, -12, "a file could not be read")

enum {
	VM_OK = 0,
	VM_RETRY = 1, /* a step that failed but may succeed shorter (an adaptive integrator
			 retries; the loop stops, naming the cause) */
	VM_DONE = 2,  /* nothing left to do: the run's last stage has ended */
#define VM_ERR_ENUM(name, code, msg) VM_E##name = code,
	VM_ERRNO_MAP(VM_ERR_ENUM)
#undef VM_ERR_ENUM
};

/* Static strings; never NULL. */
const char *vm_strerror(int code);
const char *vm_err_name(int code);

#endif
