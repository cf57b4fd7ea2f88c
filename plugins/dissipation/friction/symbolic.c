/* The symbolic side of the factor: the permutation it is in, and the rows of L for M on it
 * found without arithmetic (the elimination tree, the column counts, each column's pattern).
 * A refresh counts first (refresh.c's caller knows the fill before any arithmetic and may
 * order anew instead), the supernodal pass needs the patterns before its arithmetic, and
 * the cost model counts the work on a candidate ordering (cost.c). */
#include <stdlib.h>
#include <string.h>

#include "friction.h"

/* the permutation perm[n] (position -> row of M) as the solves, updates and refreshes use
 * it: pinv (row -> position), pvert (position -> vertex) */
void fr_permute(fr_st *s, const int *perm)
{
	s->padj_ok = 0; /* (M's gathered positions are those of the last permutation) */
	for (int k = 0; k < s->n; k++) {
		s->pinv[perm[k]] = k;
		s->pvert[k] = s->vert[perm[k]];
	}
}

/* The rows of L, row by row: row k is the reach in the elimination tree of M's row k (its
 * entries left of the diagonal and their ancestors below k), the parents found on the
 * way. pattern = 0 (pass 1): parents into wk[0, n), column counts into wk[4n, 5n), each
 * row's entries into rowcnt (unless NULL), returns nnz(L). pattern = 1 (after pass 2,
 * with those parents): each column's rows into the factor, sorted, and Lnz (the
 * supernodal pass needs them before its arithmetic). */
static inline __attribute__((always_inline)) double reach(fr_st *s, const vm_mesh *m, int pattern,
							    int *rowcnt)
{
	int n = s->n, *parent = s->wk, *flag = parent + n, *cnt = parent + 4 * n;
	int *Lp = pattern ? s->L->p : NULL, *Li = pattern ? s->L->i : NULL;
	int *Lnz = pattern ? s->L->nz : NULL; /* no factor yet when ordering methods compete */
	double nnz = n;
	for (int j = 0; j < n; j++) {
		flag[j] = -1;
		if (pattern) {
			Lnz[j] = 1;
			Li[Lp[j]] = j;
		} else {
			parent[j] = -1;
			cnt[j] = 1;
		}
	}
	for (int k = 0; k < n; k++) {
		int v = s->pvert[k];
		double before = nnz;
		flag[k] = k;
		for (int q = 0; q < m->vdeg[v]; q++) {
			int r = s->row[m->vnb[VM_MAXDEG * v + q]];
			int i = r >= 0 ? s->pinv[r] : n;
			for (; i < k && flag[i] != k; i = parent[i]) {
				flag[i] = k;
				if (pattern) {
					Li[Lp[i] + Lnz[i]++] = k;
					continue;
				}
				if (parent[i] < 0)
					parent[i] = k;
				cnt[i]++;
				nnz++;
			}
		}
		if (rowcnt)
			rowcnt[k] = (int)(nnz - before) + 1;
	}
	return nnz;
}

/* The elimination tree of P M P' into parent (Liu's: each entry left of the diagonal of
 * row k climbs a forest of the rows before, whose paths anc compresses towards k on the
 * way; a root reached becomes k's child). The tree the counts pass finds, in O(nnz(M))
 * steps or little more instead of O(nnz(L)). */
static void etree(const fr_st *s, const vm_mesh *m, int *parent, int *anc)
{
	int n = s->n;
	for (int k = 0; k < n; k++) {
		int v = s->pvert[k];
		parent[k] = anc[k] = -1;
		for (int q = 0; q < m->vdeg[v]; q++) {
			int r = s->row[m->vnb[VM_MAXDEG * v + q]];
			for (int i = r >= 0 ? s->pinv[r] : n; i < k;) {
				int up = anc[i];
				anc[i] = k;
				if (up < 0) {
					parent[i] = k;
					break;
				}
				i = up;
			}
		}
	}
}

/* the room the layout gives column j of count c: grow1 and grow2's room for the fill of
 * later updates (CHOLMOD's rule), at most the n - j rows there are, at least c; just c
 * for a refresh by supernodes that no update has followed since the last refresh (a
 * large factor refreshed at every step with T1s, as the boxes go: the room was never
 * used, and the solves and the refresh streamed it, 1.4 times the entries on the 200 x
 * 200 box). An update that finds no room moves its column to the end (update.c), and the
 * refresh after it leaves room again; where the factor is kept changes no value. A
 * factor refreshed by columns (the channels, where updates and refreshes alternate)
 * keeps its room: without it the 48 x 14 rows of `make bench` that update lost ~1%. (The
 * one pass lays out before the refresh chooses its way, on last_super, the last
 * refresh's: a refresh that then goes by columns lays out again, refresh.c.) */
static inline size_t room_of(const fr_st *s, int j, int c)
{
	if (!s->updated && s->last_super)
		return (size_t)c;
	double g1 = s->cc.grow1 >= 1 ? s->cc.grow1 : 1;
	size_t g2 = s->cc.grow1 >= 1 ? s->cc.grow2 : 0;
	size_t room = (size_t)(g1 * c) + g2, most = (size_t)(s->n - j);
	room = room < most ? room : most;
	return room > (size_t)c ? room : (size_t)c;
}

/* the layout's end, Lp[n] = total: CHOLMOD's list of columns in memory order (head n + 1,
 * tail n, Lp[n] the start of the free space) */
static void close_layout(fr_st *s, size_t total)
{
	cholmod_factor *L = s->L;
	int n = s->n, *next = L->next, *prev = L->prev;
	((int *)L->p)[n] = (int)total;
	for (int j = 0; j < n; j++) {
		next[j] = j + 1;
		prev[j] = j - 1;
	}
	prev[0] = n + 1;
	next[n + 1] = 0;
	prev[n + 1] = -1;
	next[n] = -1;
	prev[n] = n - 1;
	L->is_monotonic = 1;
}

/* Pass 2's layout, after pass 1 (the counts in wk[4n, 5n)): each column's place in
 * order, with room_of()'s room, the storage grown to 1.2 times the total if short.
 * VM_OK or VM_ENOMEM. */
int fr_layout(fr_st *s)
{
	cholmod_factor *L = s->L;
	int n = s->n, *Lp = L->p;
	const int *cnt = s->wk + 4 * n;
	size_t total = 0;
	for (int j = 0; j < n; j++) {
		Lp[j] = (int)total;
		total += room_of(s, j, cnt[j]);
	}
	if (total > L->nzmax && !cholmod_reallocate_factor((size_t)(1.2 * total), L, &s->cc))
		return VM_ENOMEM;
	close_layout(s, total);
	return VM_OK;
}

/* On several threads, by ranges of rows: with the tree known beforehand (etree()), each
 * row's reach depends on the tree alone, so ranges of rows go on the threads in any
 * order, each with flags of its own and its own share of every column's count; the
 * shares are integers, summed afterwards (the same counts as the serial pass, exactly).
 * The pattern pass then walks the same ranges again: range b's rows of column j go after
 * the shares of the ranges before it, so each column gets its rows in increasing order,
 * the pattern the serial pass makes. The cuts balance the rows' entries of the last
 * counts pass that recorded them (any cuts give the same result). */
typedef struct rows_job {
	fr_st *s;
	const vm_mesh *m;
	double nnz[FR_ROW_BINS];
} rows_job;

/* range b of the counts pass: its flags and its share of each column's count in
 * rwk[2bn, 2(b + 1)n), each of its rows' entries in rowcnt */
static void count_range(void *arg, int b)
{
	rows_job *rj = arg;
	fr_st *s = rj->s;
	const vm_mesh *m = rj->m;
	int n = s->n, *flag = s->rwk + 2 * (size_t)b * n, *cnt = flag + n, *rowcnt = s->rowcnt;
	const int *parent = s->wk;
	long nnz = 0;
	for (int j = 0; j < n; j++) {
		flag[j] = -1;
		cnt[j] = 0;
	}
	for (int k = s->row_cut[b]; k < s->row_cut[b + 1]; k++) {
		int v = s->pvert[k], len = 0;
		flag[k] = k;
		for (int q = 0; q < m->vdeg[v]; q++) {
			int r = s->row[m->vnb[VM_MAXDEG * v + q]];
			for (int i = r >= 0 ? s->pinv[r] : n; i < k && flag[i] != k; i = parent[i]) {
				flag[i] = k;
				cnt[i]++;
				len++;
			}
		}
		rowcnt[k] = len + 1;
		nnz += len;
	}
	rj->nnz[b] = (double)nnz;
}

/* the cuts of nb ranges of about equal entries by the rows' last recorded entries */
static void cut_rows(fr_st *s, int nb)
{
	int n = s->n, b = 1;
	double total = 0, acc = 0;
	for (int k = 0; k < n; k++)
		total += s->rowcnt[k];
	s->row_cut[0] = 0;
	for (int k = 0; k < n && b < nb; k++) {
		acc += s->rowcnt[k];
		while (b < nb && acc >= total * b / nb)
			s->row_cut[b++] = k + 1;
	}
	while (b <= nb)
		s->row_cut[b++] = n;
}

/* the counts from the ranges' shares, and each share turned into its range's first slot
 * in the column: by SHARE_RANGES ranges of columns on the threads (integers: any order) */
#define SHARE_RANGES 8

static void shares_range(void *arg, int r)
{
	const fr_st *s = ((rows_job *)arg)->s;
	int n = s->n, nb = s->row_bins, *cnt = s->wk + 4 * n;
	for (int j = (int)((long)n * r / SHARE_RANGES); j < (long)n * (r + 1) / SHARE_RANGES; j++) {
		int acc = 1;
		for (int b = 0; b < nb; b++) {
			int *share = s->rwk + (2 * (size_t)b + 1) * n + j, c = *share;
			*share = acc;
			acc += c;
		}
		cnt[j] = acc;
	}
}

/* Pass 1: parents into wk[0, n), column counts into wk[4n, 5n); nnz(L). By ranges of rows
 * on the run's threads (each range's share of the counts then becomes its cursors for
 * fr_pattern), serially on one thread, the first time (no entries recorded to cut by) or
 * without the memory. */
double fr_counts(fr_st *s, const vm_mesh *m)
{
	int n = s->n, nb = fr_threads(s);
	s->laid = 0;
	nb = nb > FR_ROW_BINS ? FR_ROW_BINS : nb;
	s->row_bins = 0;
	if (nb > 1 && !s->rowcnt)
		s->rowcnt = malloc(((size_t)n + 1) * sizeof(int));
	if (nb < 2 || !s->rowcnt || n < 2 * nb)
		return reach(s, m, 0, NULL);
	if (!s->rowcnt_ok) {
		s->rowcnt_ok = 1;
		return reach(s, m, 0, s->rowcnt);
	}
	size_t need = 2 * (size_t)nb * n;
	if (need > s->rwk_cap) {
		free(s->rwk);
		s->rwk_cap = 0;
		if (!(s->rwk = malloc(need * sizeof(int))))
			return reach(s, m, 0, s->rowcnt);
		s->rwk_cap = need;
	}
	int *parent = s->wk;
	etree(s, m, parent, s->wk + n);
	cut_rows(s, nb);
	rows_job rj = {s, m, {0}};
	fr_parallel(s, nb, count_range, &rj);
	double nnz = n;
	for (int b = 0; b < nb; b++)
		nnz += rj.nnz[b];
	s->row_bins = nb;
	fr_parallel(s, SHARE_RANGES, shares_range, &rj);
	return nnz;
}

/* range b of the pattern pass: its rows appended to their columns from its cursors */
static void pattern_range(void *arg, int b)
{
	rows_job *rj = arg;
	fr_st *s = rj->s;
	const vm_mesh *m = rj->m;
	int n = s->n, *flag = s->rwk + 2 * (size_t)b * n, *cur = flag + n;
	int *Lp = s->L->p, *Li = s->L->i, *Lnz = s->L->nz;
	const int *parent = s->wk, *cnt = s->wk + 4 * n;
	for (int j = 0; j < n; j++)
		flag[j] = -1;
	for (int k = s->row_cut[b]; k < s->row_cut[b + 1]; k++) {
		int v = s->pvert[k];
		Li[Lp[k]] = k;
		Lnz[k] = cnt[k];
		flag[k] = k;
		for (int q = 0; q < m->vdeg[v]; q++) {
			int r = s->row[m->vnb[VM_MAXDEG * v + q]];
			for (int i = r >= 0 ? s->pinv[r] : n; i < k && flag[i] != k; i = parent[i]) {
				flag[i] = k;
				Li[Lp[i] + cur[i]++] = k;
			}
		}
	}
}

/* out = the union of the sorted x[nx] and y[ny] (each without repeats), sorted; its size */
static inline int merge(const int *x, int nx, const int *y, int ny, int *out)
{
	int a = 0, b = 0, o = 0;
	while (a < nx && b < ny) {
		int xa = x[a], yb = y[b];
		out[o++] = xa < yb ? xa : yb;
		a += xa <= yb;
		b += yb <= xa;
	}
	while (a < nx)
		out[o++] = x[a++];
	while (b < ny)
		out[o++] = y[b++];
	return o;
}

/* the same union when x is much the shorter (a column's few rows of M against a child's
 * rows, most often): each of x's rows found in y by bisection and the run of y's rows
 * before it copied whole, so that y costs a copy, not a comparison a row */
static inline int insert(const int *x, int nx, const int *y, int ny, int *out)
{
	int b = 0, o = 0;
	for (int a = 0; a < nx; a++) {
		int lo = b, hi = ny, xa = x[a];
		while (lo < hi) {
			int mid = (lo + hi) >> 1;
			if (y[mid] < xa)
				lo = mid + 1;
			else
				hi = mid;
		}
		memcpy(out + o, y + b, (size_t)(lo - b) * sizeof(int));
		o += lo - b;
		out[o++] = xa;
		b = lo < ny && y[lo] == xa ? lo + 1 : lo;
	}
	memcpy(out + o, y + b, (size_t)(ny - b) * sizeof(int));
	return o + ny - b;
}

/* the union by insert() when one list is an eighth of the other or less, else merge() */
static inline int unite(const int *x, int nx, const int *y, int ny, int *out)
{
	if (8 * nx <= ny)
		return insert(x, nx, y, ny, out);
	if (8 * ny <= nx)
		return insert(y, ny, x, nx, out);
	return merge(x, nx, y, ny, out);
}

#ifdef FR_REACH_PROBES
/* measurement only: fr_pattern_clean() runs columns() again on the columns that a refresh
 * did not mark dirty (reach.c; their rows are the same), for callgrind to count */
#define SKIPPED(j) (s->clean_only && (s->dirty[j] & 1))
#else
#define SKIPPED(j) 0
#endif

/* Position j's entry of M gathered into padj[FR_ADJ j ..]: the vertex's degree, then its
 * neighbours' positions in its order of them (-1 where fixed or none). The numeric pass
 * reads M from it in the order of the positions, where the mesh's arrays, read through
 * the permutation, are a scattered read for each neighbour. */
static inline void gather_one(fr_st *s, const vm_mesh *m, int j)
{
	int v = s->pvert[j], *a = s->padj + FR_ADJ * (size_t)j, q = 0;
	a[0] = m->vdeg[v];
	for (; q < m->vdeg[v]; q++) {
		int r = s->row[m->vnb[VM_MAXDEG * v + q]];
		a[1 + q] = r >= 0 ? s->pinv[r] : -1;
	}
	for (; q < VM_MAXDEG; q++)
		a[1 + q] = -1;
}

/* M gathered into padj for every position (the refresh's numeric pass reads it) */
void fr_gather(fr_st *s, const vm_mesh *m)
{
	for (int j = 0; j < s->n; j++)
		gather_one(s, m, j);
	s->padj_ok = 1;
	s->ngdirty = 0;
}

/* A step's T1s noted for the next gather (the topology hook, every step with T1s, the
 * factor updated or refreshed): the positions of both ends of each junction rewired. A T1
 * of a-b moves a's junction to a1 onto b and b's to b2 onto a (vm_t1_apply: the junctions
 * rewired are b-a1 and a-b2 after it), so a, b, a1 and b2, their ends, are the vertices
 * whose neighbours it changed. A later T1 of the pass that takes one of them off a
 * junction rewired before is a T1 of that vertex, which the ends of its own rewired
 * junctions hold; a T1 undone within the pass leaves the mesh as it was and is not
 * reported. Where the notes would outnumber the positions, or have no room, padj goes by
 * nothing and the next gather takes every position. */
void fr_gather_note(fr_st *s, const vm_mesh *m, const int *rewired, int n)
{
	if (!s->padj_ok || n <= 0)
		return;
	size_t need = (size_t)s->ngdirty + 2 * (size_t)n;
	if (need > (size_t)s->n) {
		s->padj_ok = 0;
		return;
	}
	if (need > (size_t)s->gdirty_cap) {
		size_t cap = 2 * need;
		cap = cap < (size_t)s->n ? cap : (size_t)s->n;
		int *g = realloc(s->gdirty, cap * sizeof(int));
		if (!g) {
			s->padj_ok = 0;
			return;
		}
		s->gdirty = g;
		s->gdirty_cap = (int)cap;
	}
	for (int q = 0; q < n; q++)
		for (int k = 0; k < 2; k++) {
			int r = s->row[m->edge[2 * rewired[q] + k]];
			if (r >= 0)
				s->gdirty[s->ngdirty++] = s->pinv[r];
		}
}

/* row i into own[na], sorted and without repeats: the rows now */
static inline int own_insert(int *own, int na, int i)
{
	int t = na;
	while (t > 0 && own[t - 1] > i)
		t--;
	if (t > 0 && own[t - 1] == i)
		return na;
	for (int u = na; u > t; u--)
		own[u] = own[u - 1];
	own[t] = i;
	return na + 1;
}

/* M's rows below j in column j, sorted, into own[VM_MAXDEG]; how many */
static inline int rows_below(const fr_st *s, const vm_mesh *m, int j, int *own)
{
	int n = s->n, v = s->pvert[j], na = 0;
	for (int q = 0; q < m->vdeg[v]; q++) {
		int r = s->row[m->vnb[VM_MAXDEG * v + q]], i = r >= 0 ? s->pinv[r] : n;
		if (i > j && i < n)
			na = own_insert(own, na, i);
	}
	return na;
}

/* Column j's rows into col: j, then the union of own[na] (M's rows below j, sorted) and
 * each of its kids children's rows below the child (c from head, along next), merged
 * into buf and col + 1 by turns so that the last merge lands in col + 1; the rows below
 * j that it holds */
static inline int column_rows(const fr_st *s, int j, const int *own, int na, int kids,
			      const int *head, const int *next, const int *cnt, int *col,
			      int *buf)
{
	const int *Lp = s->L->p, *Li = s->L->i, *x = own;
	int nx = na, *out = kids % 2 ? col + 1 : buf;
	col[0] = j;
	if (!kids)
		memcpy(col + 1, own, na * sizeof(int));
	for (int c = head[j]; c >= 0; c = next[c]) {
		nx = unite(x, nx, Li + Lp[c] + 2, cnt[c] - 2, out);
		x = out;
		out = out == buf ? col + 1 : buf;
	}
	return nx;
}

/* The serial pattern pass column by column: column j's rows are j, M's rows below j in
 * column j, and every child c's rows below c (a child's rows below it are its parent's,
 * Liu's), merged in increasing order. A child with one row more than j has all of them
 * (its rows below it are j's and as many), so j's rows are a copy of its (a supernode's
 * next column, or a chain's). Each column is written once, end to end, from M and columns
 * already written: the same rows in the same order as the row by row pass (reach()), whose
 * writes go to every row's columns at once across the whole factor. Uses wk[n, 4n). */
static void columns(fr_st *s, const vm_mesh *m)
{
	int n = s->n, *Lp = s->L->p, *Li = s->L->i, *Lnz = s->L->nz, copies = 0;
	const int *parent = s->wk, *cnt = s->wk + 4 * n;
	int *head = s->wk + n, *next = head + n, *buf = next + n;
	for (int j = 0; j < n; j++)
		head[j] = -1;
	for (int c = n - 1; c >= 0; c--)
		if (parent[c] >= 0) {
			next[c] = head[parent[c]];
			head[parent[c]] = c;
		}
	for (int j = 0; j < n; j++) {
		if (SKIPPED(j))
			continue;
		int *col = Li + Lp[j], kids = 0, c = head[j];
		Lnz[j] = cnt[j];
		for (; c >= 0 && cnt[c] != cnt[j] + 1; c = next[c])
			kids++;
		if (c >= 0) {
			memcpy(col, Li + Lp[c] + 1, cnt[j] * sizeof(int));
			copies++;
			continue;
		}
		/* M's rows below j, sorted, then merged with each child's below j into buf and
		 * col + 1 by turns, the last merge into col + 1 */
		int own[VM_MAXDEG], na = rows_below(s, m, j, own);
		column_rows(s, j, own, na, kids, head, next, cnt, col, buf);
	}
	s->pattern_copies = copies;
}

/* Pass 2's patterns (after fr_counts and the layout): each column's rows into the factor,
 * sorted, and Lnz; by the ranges of the counts pass when it had them, else column by
 * column (or, with pattern_path 0, the serial row by row pass: the same rows) */
void fr_pattern(fr_st *s, const vm_mesh *m)
{
	if (s->row_bins < 2) {
		if (s->pattern_path)
			columns(s, m);
		else
			reach(s, m, 1, NULL);
		return;
	}
	rows_job rj = {s, m, {0}};
	fr_parallel(s, s->row_bins, pattern_range, &rj);
}

#ifdef FR_REACH_PROBES
void fr_pattern_clean(fr_st *s, const vm_mesh *m)
{
	int copies = s->pattern_copies;
	s->clean_only = 1;
	columns(s, m);
	s->clean_only = 0;
	s->pattern_copies = copies;
}
#endif

/* Passes 1 and 2 at once, serially, where a refresh follows on the permutation in
 * place: each column's rows found as columns() finds them, from M's rows and its
 * children's, but its count from their union itself, its place from the counts before it
 * (room_of(), fr_layout's rule) and its parent from its first row below the diagonal,
 * which enters it in its parent's list of children before the parent is reached (a
 * parent comes after its children). So no pass walks the rows of L only to count them,
 * and the tree comes with the rows. The tree, counts (wk[0, n), wk[4n, 5n)), layout and
 * rows are those of fr_counts(), fr_layout() and fr_pattern(), exactly: integers, the
 * unique sorted unions (tests/test_physics.c, `refresh_counts_laid`). Serial on any
 * number of threads: the passes by ranges of rows it replaces were no faster on two
 * threads than on one (the friction README, "Counts with the rows"). Sets s->laid, for
 * the refresh to take them as they are, and returns nnz(L) (padj brought up to date on
 * the way: the positions noted since the last gather, or every one); or, with pattern_path 0, after a refresh column by column (a small factor: that
 * refresh writes its own rows, so it counts first), after a factor made anew (no room in
 * its storage yet: last_super is 0 then), or where the storage is short of a column's
 * bound or of the layout's total (fill past the room of the last layout: what was
 * written so far is written again), is fr_counts(), the layout and rows left to the
 * refresh. An error between this and the refresh ends the run, whose factor is then not
 * checkpointed. */
double fr_counts_laid(fr_st *s, const vm_mesh *m)
{
	s->laid = 0;
	if (!s->laid_path || !s->pattern_path || !s->last_super || s->n < 1)
		return fr_counts(s, m);
	cholmod_factor *L = s->L;
	int n = s->n, *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	int *parent = s->wk, *head = s->wk + n, *next = head + n, *buf = next + n;
	int *cnt = s->wk + 4 * n, *tail = s->wk + 5 * n;
	size_t total = 0, cap = L->nzmax;
	if (s->laid_share > 0 && s->laid_share < 1) /* (tests: the pass gives up on the way) */
		cap = (size_t)(s->laid_share * (double)cap);
	double nnz = 0;
	for (int j = 0; j < n; j++)
		head[j] = -1;
	/* M: gathered again where the T1s since the last gather rewired it, else at every
	 * position on the way */
	int all = !s->padj_ok || !s->gather_path;
	if (!all) {
		for (int q = 0; q < s->ngdirty; q++)
			gather_one(s, m, s->gdirty[q]);
		s->gather_notes += s->ngdirty;
		s->ngdirty = 0;
	}
	for (int j = 0; j < n; j++) {
		if (all)
			gather_one(s, m, j);
		int own[VM_MAXDEG], na = 0, kids = 0;
		const int *a = s->padj + FR_ADJ * (size_t)j;
		for (int q = 0; q < a[0]; q++) /* M's rows below j, sorted, without repeats */
			if (a[1 + q] > j)
				na = own_insert(own, na, a[1 + q]);
		size_t bound = 1 + (size_t)na;
		for (int c = head[j]; c >= 0; c = next[c]) {
			kids++;
			bound += (size_t)cnt[c] - 2;
		}
		bound = bound < (size_t)(n - j) ? bound : (size_t)(n - j);
		if (total + bound > cap) {
			s->laid_short++;
			return fr_counts(s, m);
		}
		int *col = Li + total;
		Lp[j] = (int)total;
		int nx = column_rows(s, j, own, na, kids, head, next, cnt, col, buf);
		cnt[j] = Lnz[j] = nx + 1;
		nnz += nx + 1;
		total += room_of(s, j, nx + 1);
		/* its parent, the first row below j; j joins the end of its list of children */
		int p = nx > 0 ? col[1] : -1;
		parent[j] = p;
		if (p >= 0) {
			next[j] = -1;
			if (head[p] < 0)
				head[p] = j;
			else
				next[tail[p]] = j;
			tail[p] = j;
		}
	}
	if (all) { /* (a pass given up on the way leaves the gather to the refresh) */
		s->padj_ok = 1;
		s->ngdirty = 0;
	}
	if (total > cap) { /* the last columns' room past the storage: fr_layout() grows it */
		s->laid_short++;
		return fr_counts(s, m);
	}
	close_layout(s, total);
	s->laid = 1; /* (and padj up to date) */
	return nnz;
}
