/* How much memory this process may still take, to refuse a tissue too large for it before
 * building it (an allocation failure halfway, or the OOM killer, says much less). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "base/base.h"

/* "Key:   123 kB" from a /proc file, in bytes; -1 if absent. */
static double proc_kb(const char *path, const char *key)
{
	FILE *f = fopen(path, "r");
	if (!f)
		return -1;
	char line[256];
	size_t kl = strlen(key);
	double v = -1;
	while (fgets(line, sizeof line, f))
		if (!strncmp(line, key, kl) && line[kl] == ':') {
			v = 1024 * strtod(line + kl + 1, NULL);
			break;
		}
	fclose(f);
	return v;
}

/* One number from a cgroup file ("max" = none): -1 if absent. */
static double cg_num(const char *dir, const char *name)
{
	char path[4200], buf[64];
	snprintf(path, sizeof path, "/sys/fs/cgroup%s/%s", dir, name);
	FILE *f = fopen(path, "r");
	if (!f)
		return -1;
	int ok = fgets(buf, sizeof buf, f) != NULL;
	fclose(f);
	if (!ok || !strncmp(buf, "max", 3))
		return -1;
	return strtod(buf, NULL);
}

/* The tightest cgroup v2 limit (memory.max less memory.current) of this process's cgroup
 * and its ancestors (a batch system sets it on the job, the process may sit below). */
static double cgroup_room(void)
{
	FILE *f = fopen("/proc/self/cgroup", "r");
	if (!f)
		return -1;
	char line[4096], dir[4096] = "";
	while (fgets(line, sizeof line, f))
		if (!strncmp(line, "0::", 3)) {
			snprintf(dir, sizeof dir, "%s", line + 3);
			dir[strcspn(dir, "\n")] = 0;
		}
	fclose(f);
	double room = -1;
	while (dir[0] && strcmp(dir, "/")) {
		double max = cg_num(dir, "memory.max"), cur = cg_num(dir, "memory.current");
		if (max >= 0) {
			double r = max - (cur > 0 ? cur : 0);
			if (room < 0 || r < room)
				room = r > 0 ? r : 0;
		}
		char *slash = strrchr(dir, '/');
		if (!slash)
			break;
		*slash = 0;
	}
	return room;
}

double vm_mem_available(char *what, int len)
{
	double avail = proc_kb("/proc/meminfo", "MemAvailable");
	snprintf(what, len, "MemAvailable in /proc/meminfo");
	struct rlimit rl;
	if (!getrlimit(RLIMIT_AS, &rl) && rl.rlim_cur != RLIM_INFINITY) {
		double used = proc_kb("/proc/self/status", "VmSize");
		double r = (double)rl.rlim_cur - (used > 0 ? used : 0);
		if (r < 0)
			r = 0;
		if (avail < 0 || r < avail) {
			avail = r;
			snprintf(what, len, "the address-space limit, ulimit -v");
		}
	}
	double cg = cgroup_room();
	if (cg >= 0 && (avail < 0 || cg < avail)) {
		avail = cg;
		snprintf(what, len, "the cgroup's memory.max");
	}
	if (avail < 0) {
		snprintf(what, len, "unknown");
		return INFINITY;
	}
	return avail;
}

const char *vm_mem_format(double bytes, char *buf, int len)
{
	const char *unit[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
	int u = 0;
	while (bytes >= 1000 && u < 6) {
		bytes /= 1000;
		u++;
	}
	snprintf(buf, len, u ? "%.3g %s" : "%.0f %s", bytes, unit[u]);
	return buf;
}

int vm_mem_check(double need, const char *what, char *err, int errlen)
{
	char src[128], a[32], b[32];
	double avail = vm_mem_available(src, sizeof src);
	if (need <= avail)
		return VM_OK;
	snprintf(err, errlen, "%s needs about %s of memory; this process may use %s (%s)", what,
		 vm_mem_format(need, a, sizeof a), vm_mem_format(avail, b, sizeof b), src);
	return VM_ENOMEM;
}
