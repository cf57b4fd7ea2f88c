/* The run folder (io/io.h): every file a run writes in it is made relative to one
 * descriptor of the folder, never through a symbolic link (openat with O_NOFOLLOW,
 * subfolders by mkdirat and openat(O_DIRECTORY | O_NOFOLLOW), whole files under a
 * temporary name and renameat). The folder is locked (flock on .vmflow.lock) for the
 * run's life, and .vmflow-files lists every name the run made, as it makes it, so that
 * --overwrite removes exactly those and nothing of the user's. The path of the folder
 * itself may go through links: the user chose it; only what is inside is confined. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "io/io.h"

int vm_mkdir_p(const char *path)
{
	char buf[4096];
	snprintf(buf, sizeof buf, "%s", path);
	for (char *p = buf + 1; *p; p++)
		if (*p == '/') {
			*p = 0;
			if (mkdir(buf, 0777) && errno != EEXIST)
				return -1;
			*p = '/';
		}
	if (mkdir(buf, 0777) && errno != EEXIST)
		return -1;
	return 0;
}

#define LOCK_NAME ".vmflow.lock"
#define LIST_NAME ".vmflow-files"
#define NAME_MAX_LEN 1024

/* a whole file being written under its temporary name */
typedef struct pending {
	FILE *f;
	int pfd;    /* the folder it is in */
	char *name; /* its final name, relative to the run folder */
	struct pending *next;
} pending;

struct vm_outdir {
	char *path;           /* as the user gave it, for messages */
	int dfd, lockfd, listfd;
	char **set;           /* the names this run made (open addressing, NULL = free) */
	size_t nset, capset;
	pending *open;
	int resumed; /* opened to continue its run (VM_OUT_RESUME) */
};

/* ---- the set of names made by the run ---- */
static size_t slot_of(const vm_outdir *o, const char *s)
{
	size_t mask = o->capset - 1, k = vm_hash64(s, strlen(s), VM_HASH64_INIT) & mask;
	while (o->set[k] && strcmp(o->set[k], s))
		k = (k + 1) & mask;
	return k;
}

static int set_has(const vm_outdir *o, const char *s)
{
	return o->capset && o->set[slot_of(o, s)] != NULL;
}

/* 1 if added, 0 if already there, -1 out of memory */
static int set_add(vm_outdir *o, const char *s)
{
	if (set_has(o, s))
		return 0;
	if (2 * (o->nset + 1) > o->capset) {
		vm_outdir old = *o;
		o->capset = old.capset ? 2 * old.capset : 64;
		o->set = calloc(o->capset, sizeof(char *));
		if (!o->set) {
			*o = old;
			return -1;
		}
		for (size_t i = 0; i < old.capset; i++)
			if (old.set[i])
				o->set[slot_of(o, old.set[i])] = old.set[i];
		free(old.set);
	}
	char *dup = strdup(s);
	if (!dup)
		return -1;
	o->set[slot_of(o, s)] = dup;
	o->nset++;
	return 1;
}

/* A name vmflow may make: relative, no empty, "." or ".." component, no control
 * characters. Checked for every name asked for and every line of .vmflow-files (which
 * anyone who can write the folder can edit: --overwrite must never reach outside). */
static int name_ok(const char *s)
{
	size_t n = strlen(s);
	if (!n || n >= NAME_MAX_LEN || s[0] == '/' || s[n - 1] == '/')
		return 0;
	for (const char *c = s; *c; c++)
		if ((unsigned char)*c < 0x20 || *c == 0x7f)
			return 0;
	for (const char *p = s;;) {
		const char *e = strchr(p, '/');
		size_t k = e ? (size_t)(e - p) : strlen(p);
		if (!k || (k == 1 && p[0] == '.') || (k == 2 && p[0] == '.' && p[1] == '.'))
			return 0;
		if (!e)
			return 1;
		p = e + 1;
	}
}

/* Note name (a folder: "vtk/") in .vmflow-files, once. */
static int record(vm_outdir *o, const char *name)
{
	int added = set_add(o, name);
	if (added <= 0)
		return added;
	char line[NAME_MAX_LEN + 2];
	size_t n = strlen(name);
	memcpy(line, name, n);
	line[n] = '\n';
	return write(o->listfd, line, n + 1) == (ssize_t)(n + 1) ? 0 : -1;
}

/* Make name (whose last component is leaf, in folder pfd) this run's before creating it,
 * so that a run killed between the two still owns what it left (its resume and
 * --overwrite know the name). A name this run listed already is its own; an existing
 * name it did not list is refused (EEXIST, nothing listed). 0; -1 with errno set; -2 if
 * the list could not be written. */
static int claim(vm_outdir *o, int pfd, const char *leaf, const char *name)
{
	if (set_has(o, name))
		return 0;
	struct stat st;
	if (!fstatat(pfd, leaf, &st, AT_SYMLINK_NOFOLLOW)) {
		errno = EEXIST;
		return -1;
	}
	if (errno != ENOENT)
		return -1;
	return record(o, name) ? -2 : 0;
}

static const char *kind_of(int pfd, const char *leaf)
{
	struct stat st;
	if (fstatat(pfd, leaf, &st, AT_SYMLINK_NOFOLLOW))
		return "missing";
	return S_ISLNK(st.st_mode) ? "a symbolic link" : S_ISDIR(st.st_mode) ? "a folder"
			       : S_ISREG(st.st_mode)                    ? "a file"
									: "not a regular file";
}

/* Why name could not be opened or made (errno err), as one sentence naming it. */
static void explain(const vm_outdir *o, int pfd, const char *name, const char *leaf, int err,
		    char *msg, int len)
{
	const char *k = kind_of(pfd, leaf);
	if (err == ELOOP || (err == ENOTDIR && !strcmp(k, "a symbolic link")))
		snprintf(msg, len, "%s/%s is a symbolic link: vmflow never writes through a link "
			 "in its run folder; remove it", o->path, name);
	else if (err == EEXIST)
		snprintf(msg, len, "%s/%s exists (%s) and was not written by this run: vmflow "
			 "replaces only its own files; move it away or choose another folder",
			 o->path, name, k);
	else if (err == ENOENT)
		snprintf(msg, len, "%s/%s is missing", o->path, name);
	else
		snprintf(msg, len, "cannot write %s/%s: %s", o->path, name, strerror(err));
}

static void close_parent(const vm_outdir *o, int fd)
{
	if (fd >= 0 && fd != o->dfd)
		close(fd);
}

/* The folder holding name, walked one component at a time without following links
 * (made when make is set, and listed); *leaf = the last component. A descriptor to
 * close with close_parent, or -1 with msg set. */
static int parent_of(vm_outdir *o, const char *name, int make, const char **leaf, char *msg,
		     int len)
{
	const char *last = strrchr(name, '/');
	*leaf = last ? last + 1 : name;
	int fd = o->dfd;
	char part[NAME_MAX_LEN + 1];
	for (const char *p = name; p < *leaf;) {
		const char *e = strchr(p, '/');
		size_t end = (size_t)(e - name);
		memcpy(part, name, end);
		part[end] = 0;
		const char *comp = part + (p - name);
		struct stat st;
		int absent = make && fstatat(fd, comp, &st, AT_SYMLINK_NOFOLLOW);
		if (absent && errno == ENOENT) {
			/* listed before it is made (see claim); a folder that exists is
			 * entered whoever made it, and kept by --overwrite unless empty */
			part[end] = '/';
			part[end + 1] = 0;
			int bad = record(o, part);
			part[end] = 0;
			if (bad) {
				snprintf(msg, len, "cannot list %s/%s in %s: %s", o->path, part,
					 LIST_NAME, strerror(errno));
				close_parent(o, fd);
				return -1;
			}
		}
		if (absent && mkdirat(fd, comp, 0777) && errno != EEXIST) {
			snprintf(msg, len, "cannot create %s/%s: %s", o->path, part,
				 strerror(errno));
			close_parent(o, fd);
			return -1;
		}
		int nfd = openat(fd, comp, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
		if (nfd < 0) {
			int err = errno;
			const char *k = kind_of(fd, comp);
			if (!strcmp(k, "a symbolic link"))
				explain(o, fd, part, comp, ELOOP, msg, len);
			else if (err == ENOTDIR)
				snprintf(msg, len, "%s/%s is %s, not a folder: move it away or "
					 "choose another folder", o->path, part, k);
			else
				explain(o, fd, part, comp, err, msg, len);
			close_parent(o, fd);
			return -1;
		}
		close_parent(o, fd);
		fd = nfd;
		p = e + 1;
	}
	return fd;
}

static int bad_name(const vm_outdir *o, const char *name, char *msg, int len)
{
	if (name_ok(name))
		return 0;
	snprintf(msg, len, "%s: invalid name '%s' for a file in the run folder (relative, "
		 "no '..')", o->path, name);
	return 1;
}

/* fd must be a regular file (not a FIFO or device planted under our name) */
static int regular(const vm_outdir *o, int fd, const char *name, char *msg, int len)
{
	struct stat st;
	if (!fstat(fd, &st) && S_ISREG(st.st_mode))
		return 1;
	snprintf(msg, len, "%s/%s is not a regular file; move it away", o->path, name);
	return 0;
}

/* fd, open as leaf of folder pfd, has other hard links (a `cp -al` copy of the run
 * folder, a file linked elsewhere): give leaf a file of its own, a copy of fd's bytes when
 * copy is set (empty otherwise), renamed over it, so that appending, cutting or truncating
 * it never reaches the other names. The descriptor to use from now on (fd is closed), or
 * -1 with errno set (fd closed too). The copy is made as leaf.tmp, which tmpname (its name
 * from the run folder) lists first, so that a run killed meanwhile leaves nothing unlisted;
 * a leaf.tmp that is not the run's is never replaced (NULL: only vmflow's own hidden
 * files, .vmflow-files and the lock, whose leftovers are removed). */
static int unshare(vm_outdir *o, int pfd, const char *leaf, const char *tmpname, int fd,
		   int flags, int copy)
{
	struct stat st;
	if (fstat(fd, &st) || st.st_nlink <= 1 || !S_ISREG(st.st_mode))
		return fd;
	char tmp[NAME_MAX_LEN + 16];
	snprintf(tmp, sizeof tmp, "%s.tmp", leaf);
	int nfd = -1, own = tmpname ? set_has(o, tmpname) : !strncmp(leaf, ".vmflow", 7);
	if (own || (tmpname && !claim(o, pfd, tmp, tmpname))) {
		if (own)
			unlinkat(pfd, tmp, 0); /* a leftover of this run's */
		nfd = openat(pfd, tmp, O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
			     st.st_mode & 0777);
	} else if (!tmpname) {
		errno = EINVAL;
	}
	char buf[1 << 16];
	int bad = nfd < 0, rfd = -1;
	if (copy && !bad) { /* fd itself may be write-only: read the same file anew */
		snprintf(buf, sizeof buf, "/proc/self/fd/%d", fd);
		bad = (rfd = open(buf, O_RDONLY | O_CLOEXEC)) < 0;
	}
	for (off_t at = 0; copy && !bad;) {
		ssize_t k = pread(rfd, buf, sizeof buf, at);
		if (k <= 0) {
			bad = k < 0;
			break;
		}
		bad = write(nfd, buf, (size_t)k) != k;
		at += k;
	}
	int err = errno;
	if (rfd >= 0)
		close(rfd);
	if (bad || renameat(pfd, tmp, pfd, leaf)) {
		err = bad ? err : errno;
		if (nfd >= 0) {
			close(nfd);
			unlinkat(pfd, tmp, 0);
		}
		close(fd);
		errno = err;
		return -1;
	}
	close(fd);
	int ffd = openat(pfd, leaf, (flags & ~(O_CREAT | O_EXCL | O_TRUNC)) | O_NOFOLLOW | O_CLOEXEC);
	close(nfd);
	return ffd;
}

FILE *vm_outdir_stream(vm_outdir *o, const char *name, int mode, char *msg, int len)
{
	if (bad_name(o, name, msg, len))
		return NULL;
	int resume = mode == VM_STREAM_RESUME;
	int append = mode == VM_STREAM_APPEND && set_has(o, name);
	const char *leaf;
	int pfd = parent_of(o, name, !resume, &leaf, msg, len);
	if (pfd < 0)
		return NULL;
	int fd;
	if (resume || append) {
		char tmpname[NAME_MAX_LEN + 8];
		snprintf(tmpname, sizeof tmpname, "%s.tmp", name);
		fd = openat(pfd, leaf, O_RDWR | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
		/* appended to and cut back in place: never through a hard link */
		if (fd >= 0)
			fd = unshare(o, pfd, leaf, tmpname, fd, O_RDWR, 1);
	} else {
		int c = claim(o, pfd, leaf, name);
		fd = c ? -1 : openat(pfd, leaf, O_WRONLY | O_CREAT | O_NOFOLLOW | O_NONBLOCK |
					     O_CLOEXEC, 0666);
		if (c == -2) {
			snprintf(msg, len, "cannot list %s/%s in %s: %s", o->path, name,
				 LIST_NAME, strerror(errno));
			close_parent(o, pfd);
			return NULL;
		}
		/* this run made it before (two observers of one name, or a run killed
		 * as it began): start again, in a file of its own if it is hard-linked
		 * elsewhere */
		char tmpname[NAME_MAX_LEN + 8];
		snprintf(tmpname, sizeof tmpname, "%s.tmp", name);
		if (fd >= 0)
			fd = unshare(o, pfd, leaf, tmpname, fd, O_WRONLY, 0);
		if (fd >= 0 && ftruncate(fd, 0)) {
			close(fd);
			fd = -1;
		}
	}
	if (fd < 0)
		explain(o, pfd, name, leaf, errno, msg, len);
	close_parent(o, pfd);
	if (fd < 0)
		return NULL;
	FILE *f = regular(o, fd, name, msg, len) ? fdopen(fd, resume || append ? "r+" : "w")
						 : NULL;
	if (!f) {
		close(fd);
		return NULL;
	}
	if (append && fseek(f, 0, SEEK_END)) {
		snprintf(msg, len, "cannot continue %s/%s: %s", o->path, name, strerror(errno));
		fclose(f);
		return NULL;
	}
	if (resume && record(o, name)) {
		snprintf(msg, len, "cannot list %s/%s in %s: %s", o->path, name, LIST_NAME,
			 strerror(errno));
		fclose(f);
		return NULL;
	}
	return f;
}

int vm_outdir_mkdir(vm_outdir *o, const char *name, char *msg, int len)
{
	char probe[NAME_MAX_LEN + 4];
	snprintf(probe, sizeof probe, "%s/x", name);
	if (bad_name(o, name, msg, len))
		return VM_EIO;
	const char *leaf;
	int fd = parent_of(o, probe, 1, &leaf, msg, len);
	close_parent(o, fd);
	return fd < 0 ? VM_EIO : VM_OK;
}

FILE *vm_outdir_create(vm_outdir *o, const char *name, char *msg, int len)
{
	char tmp[NAME_MAX_LEN + 8];
	snprintf(tmp, sizeof tmp, "%s.tmp", name);
	if (bad_name(o, name, msg, len) || bad_name(o, tmp, msg, len))
		return NULL;
	const char *leaf;
	int pfd = parent_of(o, tmp, 1, &leaf, msg, len);
	if (pfd < 0)
		return NULL;
	pending *p = calloc(1, sizeof *p);
	int flags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
	int c = p ? claim(o, pfd, leaf, tmp) : -1;
	if (c == -2) {
		snprintf(msg, len, "cannot list %s/%s in %s: %s", o->path, tmp, LIST_NAME,
			 strerror(errno));
		goto fail;
	}
	int fd = c ? -1 : openat(pfd, leaf, flags, 0666);
	/* a temporary of this run left by a failed write or a killed run (or a link put
	 * in its place): remove that name itself (unlinkat never follows it) and make a
	 * fresh file */
	if (fd < 0 && !c && errno == EEXIST && !unlinkat(pfd, leaf, 0))
		fd = openat(pfd, leaf, flags, 0666);
	if (fd < 0) {
		if (p)
			explain(o, pfd, tmp, leaf, errno, msg, len);
		else
			snprintf(msg, len, "out of memory");
		goto fail;
	}
	p->f = fdopen(fd, "w");
	p->name = strdup(name);
	if (!p->f || !p->name) {
		snprintf(msg, len, "out of memory");
		goto fail_file;
	}
	p->pfd = pfd;
	p->next = o->open;
	o->open = p;
	return p->f;
fail_file:
	if (p->f)
		fclose(p->f);
	else
		close(fd);
	unlinkat(pfd, leaf, 0);
fail:
	if (p)
		free(p->name);
	free(p);
	close_parent(o, pfd);
	return NULL;
}

static pending *take_pending(vm_outdir *o, FILE *f)
{
	for (pending **q = &o->open; *q; q = &(*q)->next)
		if ((*q)->f == f) {
			pending *p = *q;
			*q = p->next;
			return p;
		}
	return NULL;
}

static const char *leaf_of(const char *name)
{
	const char *s = strrchr(name, '/');
	return s ? s + 1 : name;
}

/* 1 if the files a and b of the folder pfd hold the same bytes (sizes known equal): read
 * until the first difference, which a rewritten checkpoint or summary meets early */
static int same_bytes(int pfd, const char *a, const char *b)
{
	int fa = openat(pfd, a, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
	int fb = openat(pfd, b, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
	char x[16384], y[16384];
	int same = fa >= 0 && fb >= 0;
	while (same) {
		ssize_t n = read(fa, x, sizeof x), m = n > 0 ? read(fb, y, (size_t)n) : n;
		if (n <= 0 || m != n) {
			same = n == 0 && m == 0;
			break;
		}
		same = !memcmp(x, y, (size_t)n);
	}
	if (fa >= 0)
		close(fa);
	if (fb >= 0)
		close(fb);
	return same;
}

static void drop_pending(vm_outdir *o, pending *p)
{
	char tmp[NAME_MAX_LEN + 8];
	snprintf(tmp, sizeof tmp, "%s.tmp", leaf_of(p->name));
	unlinkat(p->pfd, tmp, 0);
	close_parent(o, p->pfd);
	free(p->name);
	free(p);
}

int vm_outdir_commit(vm_outdir *o, FILE *f, int durable, char *msg, int len)
{
	pending *p = take_pending(o, f);
	if (!p) {
		snprintf(msg, len, "%s: internal error: commit of a file not being written",
			 o->path);
		return VM_EINVAL;
	}
	const char *leaf = leaf_of(p->name);
	char tmp[NAME_MAX_LEN + 8];
	snprintf(tmp, sizeof tmp, "%s.tmp", leaf);
	int bad = fflush(f) || ferror(f) || (durable && fsync(fileno(f)));
	int err = errno;
	bad |= fclose(f) != 0;
	if (bad) {
		snprintf(msg, len, "cannot write %s/%s: %s (disk full?)", o->path, p->name,
			 strerror(err ? err : errno));
		drop_pending(o, p);
		return VM_EIO;
	}
	struct stat st, tst;
	int there = !fstatat(p->pfd, leaf, &st, AT_SYMLINK_NOFOLLOW);
	if (there && !set_has(o, p->name)) {
		explain(o, p->pfd, p->name, leaf, EEXIST, msg, len);
		drop_pending(o, p);
		return VM_EIO;
	}
	/* A resumed run redoes what came after its checkpoint: a sample, a last good state,
	 * a final state written again with the bytes the earlier attempt wrote keeps that
	 * file as it was (its mtime too): nothing finished is rewritten. One that differs
	 * (the run went on otherwise: an input made readable) replaces it. */
	if (o->resumed && there && S_ISREG(st.st_mode) &&
	    !fstatat(p->pfd, tmp, &tst, AT_SYMLINK_NOFOLLOW) && tst.st_size == st.st_size &&
	    same_bytes(p->pfd, tmp, leaf)) {
		drop_pending(o, p);
		return VM_OK;
	}
	if (record(o, p->name) || renameat(p->pfd, tmp, p->pfd, leaf) ||
	    (durable && fsync(p->pfd))) {
		snprintf(msg, len, "cannot write %s/%s: %s", o->path, p->name, strerror(errno));
		drop_pending(o, p);
		return VM_EIO;
	}
	close_parent(o, p->pfd);
	free(p->name);
	free(p);
	return VM_OK;
}

void vm_outdir_discard(vm_outdir *o, FILE *f)
{
	pending *p = take_pending(o, f);
	if (!p)
		return;
	fclose(f);
	drop_pending(o, p);
}

int vm_outdir_slurp(vm_outdir *o, const char *name, char **buf, size_t *n, char *msg, int len)
{
	*buf = NULL;
	*n = 0;
	if (bad_name(o, name, msg, len))
		return VM_EINVAL;
	const char *leaf;
	int pfd = parent_of(o, name, 0, &leaf, msg, len);
	if (pfd < 0)
		return VM_EIO;
	int fd = openat(pfd, leaf, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0) {
		int err = errno;
		if (err == ENOENT || err == ELOOP)
			explain(o, pfd, name, leaf, err, msg, len);
		else
			snprintf(msg, len, "cannot read %s/%s: %s", o->path, name, strerror(err));
		close_parent(o, pfd);
		return err == ENOENT ? VM_ENOTFOUND : err == ENOMEM ? VM_ENOMEM : VM_EREAD;
	}
	close_parent(o, pfd);
	struct stat st;
	if (!regular(o, fd, name, msg, len) || fstat(fd, &st)) {
		close(fd);
		return VM_EREAD;
	}
	size_t want = (size_t)st.st_size, got = 0;
	char *b = malloc(want + 1);
	while (b && got < want) {
		ssize_t k = read(fd, b + got, want - got);
		if (k <= 0)
			break;
		got += (size_t)k;
	}
	close(fd);
	if (!b || got != want) {
		snprintf(msg, len, "cannot read %s/%s: %s", o->path, name,
			 b ? "it changed while being read" : "out of memory");
		free(b);
		return b ? VM_EREAD : VM_ENOMEM;
	}
	b[got] = 0;
	*buf = b;
	*n = got;
	return VM_OK;
}

/* ---- the lock ---- */
/* "vmflow pid 1234 on host h since 2026-12-15 21:03 UTC" from the holder's lock file
 * (written by lock() below; anything else in it is left out) */
static void holder(int fd, char *out, int len)
{
	char buf[512] = "", pid[32] = "", host[128] = "", since[64] = "";
	ssize_t k = pread(fd, buf, sizeof buf - 1, 0);
	buf[k > 0 ? k : 0] = 0;
	struct {
		const char *key;
		char *dst;
		size_t cap;
	} f[3] = {{"pid=", pid, sizeof pid}, {"host=", host, sizeof host},
		  {"since=", since, sizeof since}};
	char *save = NULL;
	for (char *line = strtok_r(buf, "\n", &save); line; line = strtok_r(NULL, "\n", &save))
		for (int i = 0; i < 3; i++)
			if (!strncmp(line, f[i].key, strlen(f[i].key))) {
				size_t j = 0;
				const char *c = line + strlen(f[i].key);
				for (; *c && j + 1 < f[i].cap; c++)
					if ((unsigned char)*c >= 0x20 && *c != 0x7f)
						f[i].dst[j++] = *c;
				f[i].dst[j] = 0;
			}
	if (!pid[0]) {
		snprintf(out, len, "another vmflow process (just starting)");
		return;
	}
	snprintf(out, len, "vmflow pid %s%s%s%s%s", pid, host[0] ? " on host " : "", host,
		 since[0] ? " since " : "", since);
}

/* Exclusive for the process's life: flock is released when the process ends, however
 * it ends, so the lock file of a dead run does not block. */
static int lock(vm_outdir *o, vm_diag *d)
{
	char msg[1200];
	/* A lock file hard-linked elsewhere (a `cp -al` copy of the folder) is replaced by
	 * one of its own, but only once it is locked: while another run holds it (here, or
	 * in the copy: it cannot tell) it is in use. The lock taken is then checked to be on
	 * the file the name holds now (a second run may have replaced it meanwhile: again). */
	for (int tries = 0;; tries++) {
		o->lockfd = openat(o->dfd, LOCK_NAME,
				   O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
		if (o->lockfd < 0 || !regular(o, o->lockfd, LOCK_NAME, msg, sizeof msg)) {
			if (o->lockfd < 0)
				explain(o, o->dfd, LOCK_NAME, LOCK_NAME, errno, msg, sizeof msg);
			vm_diag_add(d, "%s: error: cannot lock the run folder: %s", o->path, msg);
			return -1;
		}
		struct stat a, b;
		int locked = !flock(o->lockfd, LOCK_EX | LOCK_NB);
		if (locked && !fstat(o->lockfd, &a) && a.st_nlink > 1) {
			o->lockfd = unshare(o, o->dfd, LOCK_NAME, NULL, o->lockfd, O_RDWR, 0);
			if (o->lockfd < 0) {
				vm_diag_add(d, "%s: error: cannot lock the run folder: cannot replace "
					    "%s, linked elsewhere: %s", o->path, LOCK_NAME,
					    strerror(errno));
				return -1;
			}
			locked = !flock(o->lockfd, LOCK_EX | LOCK_NB);
		}
		if (!locked || tries == 3 ||
		    (!fstat(o->lockfd, &a) && !fstatat(o->dfd, LOCK_NAME, &b, AT_SYMLINK_NOFOLLOW) &&
		     a.st_ino == b.st_ino && a.st_dev == b.st_dev))
			break;
		close(o->lockfd);
	}
	if (flock(o->lockfd, LOCK_EX | LOCK_NB)) {
		if (errno == EWOULDBLOCK) {
			char who[400];
			holder(o->lockfd, who, sizeof who);
			vm_diag_add(d, "%s: error: in use by %s; two runs in one folder would mix "
				    "their files: wait for that run to end, or choose another "
				    "folder", o->path, who);
			return -1;
		}
		/* e.g. a cluster file system mounted without flock: run, but say so */
		vm_diag_add(d, "%s: warning: cannot lock the run folder (%s): a second run "
			    "started in it would not be refused", o->path, strerror(errno));
	}
	char host[128] = "?", since[64] = "?", text[400];
	gethostname(host, sizeof host - 1);
	time_t now = time(NULL);
	struct tm tm;
	if (gmtime_r(&now, &tm))
		strftime(since, sizeof since, "%Y-%m-%d %H:%M UTC", &tm);
	int n = snprintf(text, sizeof text, "pid=%ld\nhost=%s\nsince=%s\n", (long)getpid(), host,
			 since);
	if (ftruncate(o->lockfd, 0) || pwrite(o->lockfd, text, n, 0) != n)
		vm_diag_add(d, "%s/%s: warning: cannot note this run in the lock file: %s", o->path,
			    LOCK_NAME, strerror(errno));
	return 0;
}

/* ---- what an earlier run left ---- */
typedef struct names {
	char **v;
	int n;
} names;

static void names_free(names *l)
{
	for (int i = 0; i < l->n; i++)
		free(l->v[i]);
	free(l->v);
	l->v = NULL;
	l->n = 0;
}

/* The valid lines of .vmflow-files, each once (a folder ends in '/'). */
static int read_list(vm_outdir *o, names *l, vm_diag *d)
{
	char *buf, msg[1200];
	size_t n;
	int rc = vm_outdir_slurp(o, LIST_NAME, &buf, &n, msg, sizeof msg);
	if (rc == VM_ENOTFOUND)
		return 0;
	if (rc) {
		vm_diag_add(d, "%s: error: %s", o->path, msg);
		return -1;
	}
	vm_outdir seen = {0};
	rc = 0;
	for (char *line = buf, *e; line < buf + n; line = e + 1) {
		e = memchr(line, '\n', buf + n - line);
		if (!e) /* a line cut short by a crash */
			break;
		*e = 0;
		size_t k = strlen(line);
		int dir = k > 1 && line[k - 1] == '/';
		line[k - dir] = 0;
		int ok = name_ok(line);
		line[k - dir] = dir ? '/' : 0;
		if (!ok || (size_t)(e - line) != k)
			continue;
		int added = set_add(&seen, line);
		if (!added) /* listed twice */
			continue;
		/* a name lost for want of memory would be a file of the run's taken for the
		 * user's (never removed by --overwrite, refused by --resume): none is */
		char **v = added > 0 ? realloc(l->v, (l->n + 1) * sizeof(char *)) : NULL;
		if (v)
			l->v = v;
		char *s = v ? strdup(line) : NULL;
		if (!s) {
			vm_diag_add(d, "%s: error: cannot read %s: out of memory", o->path,
				    LIST_NAME);
			rc = -1;
			break;
		}
		l->v[l->n++] = s;
	}
	for (size_t i = 0; i < seen.capset; i++)
		free(seen.set[i]);
	free(seen.set);
	free(buf);
	return rc;
}

/* 0 if name is absent, 2 if it is a symbolic link, 1 otherwise */
static int exists(vm_outdir *o, const char *name)
{
	char msg[8], plain[NAME_MAX_LEN + 1];
	snprintf(plain, sizeof plain, "%s", name);
	size_t k = strlen(plain);
	if (k && plain[k - 1] == '/')
		plain[k - 1] = 0;
	const char *leaf;
	int pfd = parent_of(o, plain, 0, &leaf, msg, sizeof msg);
	if (pfd < 0)
		return 0;
	struct stat st;
	int yes = !fstatat(pfd, leaf, &st, AT_SYMLINK_NOFOLLOW);
	close_parent(o, pfd);
	return yes ? 1 + S_ISLNK(st.st_mode) : 0;
}

/* Files of an earlier run still there: listed ones, and the names every run writes
 * (for folders written before .vmflow-files; a link there is no run's, and is refused
 * as a link). Names the first few into what. */
static int earlier_run(vm_outdir *o, const names *l, char *what, int len)
{
	static const char *const marks[] = {"pipeline.resolved.yaml", "checkpoint",
					    "summary.json", "state_final.json"};
	int found = 0;
	what[0] = 0;
	for (int i = 0; i < l->n + 4; i++) {
		const char *s = i < l->n ? l->v[i] : marks[i - l->n];
		if (i >= l->n && set_has(o, s))
			continue;
		int e = s[strlen(s) - 1] == '/' ? 0 : exists(o, s);
		if (!e || (e == 2 && i >= l->n))
			continue;
		size_t at = strlen(what);
		if (found < 3)
			snprintf(what + at, len - at, "%s%s", found ? ", " : "", s);
		found++;
		if (i < l->n)
			set_add(o, s); /* so a mark listed already is counted once */
	}
	if (found > 3)
		snprintf(what + strlen(what), len - strlen(what), " and %d more", found - 3);
	return found;
}

static int deeper_first(const void *a, const void *b)
{
	size_t la = strlen(*(char *const *)a), lb = strlen(*(char *const *)b);
	return la < lb ? 1 : la > lb ? -1 : 0;
}

/* Remove exactly the listed names: files, then the folders vmflow made if they are empty
 * (a folder holding anything of the user's stays). Never follows a link: a link where a
 * file was is removed itself; a listed folder that became a link is not entered. */
static int remove_listed(vm_outdir *o, names *l, vm_diag *d, int *removed)
{
	int bad = 0;
	*removed = 0;
	qsort(l->v, l->n, sizeof(char *), deeper_first);
	for (int pass = 0; pass < 2; pass++)
		for (int i = 0; i < l->n; i++) {
			char name[NAME_MAX_LEN + 1], msg[1200];
			snprintf(name, sizeof name, "%s", l->v[i]);
			size_t k = strlen(name);
			int dir = name[k - 1] == '/';
			if (dir != pass)
				continue;
			name[k - dir] = 0;
			const char *leaf;
			int pfd = parent_of(o, name, 0, &leaf, msg, sizeof msg);
			if (pfd < 0)
				continue;
			if (!unlinkat(pfd, leaf, dir ? AT_REMOVEDIR : 0))
				(*removed)++;
			else if (!dir && errno != ENOENT) {
				vm_diag_add(d, "%s/%s: error: cannot remove it (--overwrite): %s",
					    o->path, name, strerror(errno));
				bad = 1;
			}
			close_parent(o, pfd);
		}
	return bad ? -1 : 0;
}

/* Links at the top of the folder: vmflow would write through none of them, but a run
 * that meets one at its end would have run for nothing, so they are refused up front. */
static int refuse_links(vm_outdir *o, vm_diag *d)
{
	int fd = openat(o->dfd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	DIR *dir = fd >= 0 ? fdopendir(fd) : NULL;
	if (!dir) {
		if (fd >= 0)
			close(fd);
		vm_diag_add(d, "%s: error: cannot list the run folder: %s", o->path,
			    strerror(errno));
		return -1;
	}
	char what[400] = "";
	int n = 0;
	for (struct dirent *e; (e = readdir(dir));) {
		struct stat st;
		int link = e->d_type == DT_LNK;
		if (e->d_type == DT_UNKNOWN)
			link = !fstatat(o->dfd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) &&
			       S_ISLNK(st.st_mode);
		if (!link)
			continue;
		size_t at = strlen(what);
		if (n < 3)
			snprintf(what + at, sizeof what - at, "%s%s", n ? ", " : "", e->d_name);
		n++;
	}
	closedir(dir);
	if (!n)
		return 0;
	vm_diag_add(d, "%s: error: holds %d symbolic link%s (%s%s): vmflow writes only real "
		    "files inside its run folder, never through a link; remove %s, or choose "
		    "another folder", o->path, n, n == 1 ? "" : "s", what, n > 3 ? ", ..." : "",
		    n == 1 ? "it" : "them");
	return -1;
}

/* A new run's folder: refused if it holds an earlier run's files, unless mode is
 * VM_OUT_OVERWRITE and they are listed (l): then those are removed. */
static int clear_earlier(vm_outdir *o, names *l, int mode, vm_diag *d)
{
	char what[600];
	int found = earlier_run(o, l, what, sizeof what);
	for (size_t i = 0; i < o->capset; i++) /* earlier_run's scratch */
		free(o->set[i]);
	free(o->set);
	o->set = NULL;
	o->nset = o->capset = 0;
	if (!found)
		return VM_OK;
	if (mode == VM_OUT_NEW) {
		vm_diag_add(d, "%s: error: holds the files of an earlier run (%s); to continue "
			    "that run: vmflow run --resume %s; to replace it: add --overwrite "
			    "(removes only the files vmflow wrote there)", o->path, what, o->path);
		return VM_EINVAL;
	}
	if (!l->n) {
		vm_diag_add(d, "%s: error: holds the files of an earlier run (%s) but no list of "
			    "them (%s: an older vmflow wrote them); --overwrite removes only "
			    "listed files: remove them yourself, or choose another folder", o->path,
			    what, LIST_NAME);
		return VM_EINVAL;
	}
	int removed;
	if (remove_listed(o, l, d, &removed))
		return VM_EIO;
	vm_diag_add(d, "%s: note: --overwrite removed %d files and folders of the earlier run",
		    o->path, removed);
	return VM_OK;
}

int vm_outdir_open(vm_outdir **out, const char *path, int mode, vm_diag *d)
{
	*out = NULL;
	vm_outdir *o = calloc(1, sizeof *o);
	names l = {0};
	if (!o || !(o->path = strdup(path))) {
		free(o);
		vm_diag_add(d, "%s: error: out of memory", path);
		return VM_ENOMEM;
	}
	o->dfd = o->lockfd = o->listfd = -1;
	int rc = VM_EIO;
	if (mode != VM_OUT_RESUME && vm_mkdir_p(path)) {
		vm_diag_add(d, "%s: error: cannot create the output directory: %s", path,
			    strerror(errno));
		goto fail;
	}
	o->dfd = open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (o->dfd < 0) {
		vm_diag_add(d, "%s: error: cannot open the output directory: %s", path,
			    strerror(errno));
		goto fail;
	}
	if (lock(o, d) || read_list(o, &l, d))
		goto fail;
	struct stat lst;
	if (mode == VM_OUT_RESUME && fstatat(o->dfd, LIST_NAME, &lst, AT_SYMLINK_NOFOLLOW)) {
		/* without the list every file of the run would be "not this run's" at its
		 * first write: refused now, not midway */
		vm_diag_add(d, "%s: error: %s is missing (the list of the files the run wrote): "
			    "a folder copied without its hidden files (cp -r DIR/*, a tool that "
			    "skips dot-files) cannot be resumed; copy the whole folder (cp -a), or "
			    "start anew in another folder", path, LIST_NAME);
		rc = VM_EINVAL;
		goto fail;
	}
	o->resumed = mode == VM_OUT_RESUME;
	if (mode == VM_OUT_RESUME) {
		for (int i = 0; i < l.n; i++)
			if (set_add(o, l.v[i]) < 0) {
				vm_diag_add(d, "%s: error: out of memory for the list of the run's "
					    "files", path);
				rc = VM_ENOMEM;
				goto fail;
			}
	} else if ((rc = clear_earlier(o, &l, mode, d))) {
		goto fail;
	}
	rc = VM_EIO;
	if (refuse_links(o, d))
		goto fail;
	/* O_NONBLOCK and a regular file only: a FIFO planted there must not stall the run */
	o->listfd = openat(o->dfd, LIST_NAME,
			   O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
	char msg[1200];
	int bad = o->listfd < 0;
	if (bad)
		explain(o, o->dfd, LIST_NAME, LIST_NAME, errno, msg, sizeof msg);
	else if (!regular(o, o->listfd, LIST_NAME, msg, sizeof msg))
		bad = 1;
	else {
		/* appended to (or emptied) in place: never through a hard link */
		o->listfd = unshare(o, o->dfd, LIST_NAME, NULL, o->listfd, O_WRONLY | O_APPEND,
				    mode == VM_OUT_RESUME);
		bad = o->listfd < 0 || (mode != VM_OUT_RESUME && ftruncate(o->listfd, 0));
		if (bad)
			snprintf(msg, sizeof msg, "cannot write %s/%s: %s", path, LIST_NAME,
				 strerror(errno));
	}
	if (bad) {
		vm_diag_add(d, "%s: error: %s", path, msg);
		goto fail;
	}
	names_free(&l);
	*out = o;
	return VM_OK;
fail:
	names_free(&l);
	vm_outdir_close(o);
	return rc;
}

void vm_outdir_remove_own(vm_outdir *o, vm_diag *d)
{
	names l = {0};
	for (size_t i = 0; i < o->capset; i++)
		if (o->set[i]) {
			char **v = realloc(l.v, (l.n + 1) * sizeof(char *));
			if (!v)
				break;
			l.v = v;
			l.v[l.n++] = strdup(o->set[i]);
		}
	int removed;
	remove_listed(o, &l, d, &removed);
	names_free(&l);
	if (o->listfd >= 0 && ftruncate(o->listfd, 0))
		vm_diag_add(d, "%s/%s: warning: cannot empty it: %s", o->path, LIST_NAME,
			    strerror(errno));
}

void vm_outdir_close(vm_outdir *o)
{
	if (!o)
		return;
	while (o->open)
		vm_outdir_discard(o, o->open->f);
	for (size_t i = 0; i < o->capset; i++)
		free(o->set[i]);
	free(o->set);
	if (o->listfd >= 0)
		close(o->listfd);
	if (o->lockfd >= 0)
		close(o->lockfd); /* releases the lock */
	if (o->dfd >= 0)
		close(o->dfd);
	free(o->path);
	free(o);
}
