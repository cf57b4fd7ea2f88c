/* FNV-1a, 64 bits: the checkpoint's checksum, the run folder's name set, the random
 * streams' keys, the h5 observer's dataset checksums. Chained: vm_hash64(b, nb,
 * vm_hash64(a, na, h)) is the hash of a then b. Not a cryptographic hash: it detects
 * damage (any one changed byte changes it for certain, as every step is a bijection of
 * the state), not a forger. */
#ifndef VMFLOW_HASH_H
#define VMFLOW_HASH_H

#include <stddef.h>
#include <stdint.h>

#define VM_HASH64_INIT 0xcbf29ce484222325ull
/* FNV-1a 64 of n bytes, continuing from h (VM_HASH64_INIT to start). */
uint64_t vm_hash64(const void *p, size_t n, uint64_t h);

#endif
