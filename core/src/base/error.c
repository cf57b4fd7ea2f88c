/* Names and messages of the vmflow error codes (see vmflow/error.h). */
#include "vmflow/error.h"

const char *vm_strerror(int code)
{
	switch (code) {
	case VM_OK: return "success";
	case VM_RETRY: return "step rejected, retry";
	case VM_DONE: return "done";
#define VM_ERR_MSG(name, c, msg) case c: return msg;
	VM_ERRNO_MAP(VM_ERR_MSG)
#undef VM_ERR_MSG
	}
	return "unknown error";
}

const char *vm_err_name(int code)
{
	switch (code) {
	case VM_OK: return "VM_OK";
	case VM_RETRY: return "VM_RETRY";
	case VM_DONE: return "VM_DONE";
#define VM_ERR_NAME(name, c, msg) case c: return "VM_E" #name;
	VM_ERRNO_MAP(VM_ERR_NAME)
#undef VM_ERR_NAME
	}
	return "VM_E?";
}
