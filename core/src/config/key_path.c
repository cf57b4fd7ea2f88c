/* Key paths: the one grammar of "forces.0.K_P", shared by --set, a stage's set: and the
 * sweep file's set: / vary: / cases: (core/cli/sweep_plan.c). */
#include <string.h>

#include "config/config.h"

/* A component is a key (a letter or '_', then letters, digits and '_': the C field it
 * fills) or a list index (digits without a leading zero). A path is components joined by
 * single dots, at most VM_KEY_PATH_MAX bytes. Nothing else is taken ("", ".seed", "seed..",
 * "forces. 0.K_A", "a-b", "1a", "forces.01"), so that each place has one path: forces.01
 * would be forces.1 under another name, and a sweep's check that no override undoes
 * another compares paths as text. */
static int letter(int c)
{
	return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}

static int digit(int c)
{
	return c >= '0' && c <= '9';
}

int vm_key_path_ok(const char *path, char *err, int errlen)
{
	static const char expected[] = "expected keys (a letter or '_', then letters, digits "
				       "and '_') or list indices (0, 1, ..) joined by single dots, "
				       "e.g. forces.0.K_P";
	const char *p = path;
	size_t n = strlen(path);
	if (!n) {
		snprintf(err, errlen, "empty key path");
		return 0;
	}
	if (n > VM_KEY_PATH_MAX) {
		snprintf(err, errlen, "key path longer than %d characters", VM_KEY_PATH_MAX);
		return 0;
	}
	for (int k = 1;; k++) {
		const char *start = p;
		if (digit(*p)) {
			while (digit(*p))
				p++;
			if (*start == '0' && p - start > 1 && (!*p || *p == '.')) {
				snprintf(err, errlen, "'%s': component %d of the key path, '%.*s', is a "
					 "list index with a leading zero; %s", path, k,
					 (int)(p - start), start, expected);
				return 0;
			}
		} else if (letter(*p)) {
			while (letter(*p) || digit(*p))
				p++;
		}
		if (p == start || (*p && *p != '.')) {
			snprintf(err, errlen, "'%s': component %d of the key path is %s; %s", path, k,
				 p == start && (*p == '.' || !*p) ? "empty" : "not a key", expected);
			return 0;
		}
		if (!*p)
			return 1;
		if (!*++p) {
			snprintf(err, errlen, "'%s': the key path ends with a dot", path);
			return 0;
		}
	}
}
