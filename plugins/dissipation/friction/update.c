/* A step's T1s as a change of M, its rank-1 updates of the factor, and their predicted cost.
 *
 * A T1 swaps junctions X-q1, Y-q2 for Y-q1, X-q2 and keeps every degree: with
 * x = e_X - e_Y and y = e_q1 - e_q2, M changes by eta (x y' + y x')
 * = (eta/2) ((x+y)(x+y)' - (x-y)(x-y)'): one rank-1 update (x + y) and one downdate (x - y),
 * half the columns of updating the four junctions one by one, applied together in one pass
 * along their common path (rank1 below). Junctions that a step rewires and then restores
 * cost nothing. */
#include <stdlib.h>
#include <string.h>

#include "friction.h"

typedef struct pair {
	int a, b;
} pair;

static int same(pair p, pair q)
{
	return (p.a == q.a && p.b == q.b) || (p.a == q.b && p.b == q.a);
}

static int other(pair p, int v)
{
	return p.a == v ? p.b : p.b == v ? p.a : -1;
}

static fr_col t1_up(int X, int Y, int q1, int q2, double h)
{
	return (fr_col){{X, Y, q1, q2}, {h, -h, h, -h}, 4};
}

static fr_col t1_down(int X, int Y, int q1, int q2, double h)
{
	return (fr_col){{X, Y, q1, q2}, {h, -h, -h, h}, 4};
}

static fr_col junction(pair p, double w)
{
	return (fr_col){{p.a, p.b}, {w, -w}, 2};
}

/* One T1's junctions e1 (X-q1 -> Y-q1) and e2 (Y-q2 -> X-q2, core/src/t1.c), when no other
 * T1 of the step rewired them: its four vertices, or 0 if the change is not of that form. */
static int t1_cycle(pair o1, pair n1, pair o2, pair n2, int v[4])
{
	int q1 = other(n1, o1.a) >= 0 ? o1.a : other(n1, o1.b) >= 0 ? o1.b : -1;
	if (q1 < 0 || same(o1, n1))
		return 0;
	int X = other(o1, q1), Y = other(n1, q1), q2 = other(o2, Y);
	if (q2 < 0 || q2 == q1 || X == Y || other(n2, X) != q2)
		return 0;
	v[0] = X, v[1] = Y, v[2] = q1, v[3] = q2;
	return 1;
}

/* the cycles of a closed walk wv[0 .. len] (see split) have four distinct vertices each */
static int walk_ok(const int *w, int len)
{
	for (int t = 1; 2 * t < len; t++) {
		int v[4] = {w[0], w[2 * t - 1], w[2 * t], w[2 * t + 1]};
		for (int i = 0; i < 4; i++)
			for (int j = i + 1; j < 4; j++)
				if (v[i] == v[j])
					return 0;
	}
	return 1;
}

/* the closed walk through del[i] into wv[0 .. len] (junctions wv[t]-wv[t+1]: deleted for
 * even t, added for odd t); 0 if it does not close */
static int walk(const pair *add, int na, const pair *del, int nd, int i, char *used_a,
		char *used_d, int *wv, int *len)
{
	int cur = del[i].b, n = 1;
	used_d[i] = 1;
	wv[0] = del[i].a;
	wv[1] = cur;
	for (int want_add = 1;; want_add = !want_add) {
		int found = -1;
		for (int j = 0; want_add && j < na; j++) /* one that closes the walk first */
			if (!used_a[j] && other(add[j], cur) >= 0 &&
			    (found < 0 || other(add[j], cur) == wv[0]))
				found = j;
		for (int j = 0; !want_add && j < nd && found < 0; j++)
			if (!used_d[j] && other(del[j], cur) >= 0)
				found = j;
		if (found < 0) {
			*len = n;
			return 0;
		}
		(want_add ? used_a : used_d)[found] = 1;
		cur = other(want_add ? add[found] : del[found], cur);
		wv[++n] = cur;
		if (want_add && cur == wv[0]) {
			*len = n;
			return 1;
		}
	}
}

/* Net junction changes that are not single T1s (a junction rewired by two T1s of the step,
 * and so on): the junctions deleted and added, net of those rewired and restored. T1s keep
 * every degree, so at each vertex as many are added as deleted, and they form closed walks
 * that alternate deleted and added junctions, v0 v1 ... v2k = v0 (followed greedily; a walk
 * arriving by a deleted junction always finds an added one to leave by, and back at v0 by
 * an added one it is closed). A walk is k - 1 cycles of a T1's form about v0,
 *   del v0-v(2t-1), add v(2t-1)-v(2t), del v(2t)-v(2t+1), add v(2t+1)-v0,   t = 1 .. k-1,
 * through the chords v0-v3, v0-v5, ... (each added by one cycle and taken away by the next,
 * so every intermediate matrix is that of a graph): one column each way per cycle instead
 * of one per junction. A walk whose cycles would be degenerate (a vertex twice in one)
 * goes one junction per column. Appends to ch. */
static void split(fr_st *s, pair *add, int na, pair *del, int nd, fr_change *ch)
{
	double w = sqrt(s->c.eta), h = sqrt(0.5 * s->c.eta);
	for (int i = 0; i < na; i++)
		for (int j = 0; j < nd; j++)
			if (same(add[i], del[j])) {
				add[i--] = add[--na];
				del[j] = del[--nd];
				break;
			}
	for (int i = 0; i < nd; i++)
		fr_deleted(s, del[i].a, del[i].b);
	char *used_a = calloc(na + 1, 1), *used_d = calloc(nd + 1, 1);
	int *wv = malloc((na + nd + 2) * sizeof(int)), nla = 0, nld = 0;
	pair *lone_a = malloc((na + 1) * sizeof(pair)), *lone_d = malloc((nd + 1) * sizeof(pair));
	if (!used_a || !used_d || !wv || !lone_a || !lone_d) { /* one column per junction */
		ch->npair = ch->nup;
		for (int j = 0; j < na; j++)
			ch->up[ch->nup++] = junction(add[j], w);
		for (int j = 0; j < nd; j++)
			ch->down[ch->ndown++] = junction(del[j], w);
		goto out;
	}
	for (int i = 0; i < nd; i++) {
		int len;
		if (used_d[i])
			continue;
		if (walk(add, na, del, nd, i, used_a, used_d, wv, &len) && walk_ok(wv, len)) {
			for (int t = 1; 2 * t < len; t++) {
				int X = wv[0], q1 = wv[2 * t - 1], Y = wv[2 * t], q2 = wv[2 * t + 1];
				ch->up[ch->nup++] = t1_up(X, Y, q1, q2, h);
				ch->down[ch->ndown++] = t1_down(X, Y, q1, q2, h);
			}
			continue;
		}
		for (int t = 0; t < len; t++) {
			pair p = {wv[t], wv[t + 1]};
			if (t % 2)
				lone_a[nla++] = p;
			else
				lone_d[nld++] = p;
		}
	}
	for (int j = 0; j < na; j++) /* in no walk (the lists were not balanced) */
		if (!used_a[j])
			lone_a[nla++] = add[j];
	ch->npair = ch->nup;
	for (int j = 0; j < nla; j++)
		ch->up[ch->nup++] = junction(lone_a[j], w);
	for (int j = 0; j < nld; j++)
		ch->down[ch->ndown++] = junction(lone_d[j], w);
out:
	free(used_a);
	free(used_d);
	free(wv);
	free(lone_a);
	free(lone_d);
}

void fr_change_free(fr_change *ch)
{
	free(ch->up);
	free(ch->down);
	memset(ch, 0, sizeof *ch);
}

/* What the step's T1s (rewired: two junctions per T1, in order) changed in M since
 * the factor was made (s->fedge, brought up to date here). A T1 whose two junctions no
 * other T1 of the step touched is its own cycle, found in O(1); the rest go through
 * split(). Returns VM_OK or VM_ENOMEM. */
int fr_change_of_step(fr_st *s, vm_ctx *ctx, const int *rewired, int k, fr_change *ch)
{
	const vm_mesh *m = ctx->mesh;
	const int *t = rewired;
	int na = 0, nd = 0;
	double h = sqrt(0.5 * s->c.eta);
	memset(ch, 0, sizeof *ch);
	ch->up = malloc((k + 1) * sizeof(fr_col));
	ch->down = malloc((k + 1) * sizeof(fr_col));
	pair *add = malloc((k + 1) * sizeof(pair)), *del = malloc((k + 1) * sizeof(pair));
	if (!ch->up || !ch->down || !add || !del) {
		free(add);
		free(del);
		fr_change_free(ch);
		return VM_ENOMEM;
	}
	int *cnt = s->ecount;
	for (int q = 0; q < k; q++)
		cnt[t[q]]++;
	for (int q = 0; q + 1 < k; q += 2) {
		int e1 = t[q], e2 = t[q + 1], v[4];
		if (cnt[e1] != 1 || cnt[e2] != 1)
			continue;
		pair o1 = {s->fedge[2 * e1], s->fedge[2 * e1 + 1]};
		pair o2 = {s->fedge[2 * e2], s->fedge[2 * e2 + 1]};
		pair n1 = {m->edge[2 * e1], m->edge[2 * e1 + 1]};
		pair n2 = {m->edge[2 * e2], m->edge[2 * e2 + 1]};
		if (!t1_cycle(o1, n1, o2, n2, v))
			continue;
		ch->up[ch->nup++] = t1_up(v[0], v[1], v[2], v[3], h);
		ch->down[ch->ndown++] = t1_down(v[0], v[1], v[2], v[3], h);
		fr_deleted(s, v[0], v[2]);
		fr_deleted(s, v[1], v[3]);
		cnt[e1] = cnt[e2] = 0;
		memcpy(s->fedge + 2 * e1, m->edge + 2 * e1, 2 * sizeof(int));
		memcpy(s->fedge + 2 * e2, m->edge + 2 * e2, 2 * sizeof(int));
	}
	for (int q = 0; q < k; q++) {
		int e = t[q];
		if (!cnt[e])
			continue;
		cnt[e] = 0;
		pair old = {s->fedge[2 * e], s->fedge[2 * e + 1]};
		pair now = {m->edge[2 * e], m->edge[2 * e + 1]};
		if (same(old, now))
			continue;
		del[nd++] = old;
		add[na++] = now;
		memcpy(s->fedge + 2 * e, m->edge + 2 * e, 2 * sizeof(int));
	}
	/* pairs first: split() appends its own, then the lone junctions */
	int nfast = ch->nup;
	ch->npair = nfast;
	if (na || nd)
		split(s, add, na, del, nd, ch);
	free(add);
	free(del);
	return VM_OK;
}

/* The entries of L on the path in the elimination tree from column j to the root (a
 * column's first row below the diagonal is its parent), into root[] for every column on
 * it. The step's paths meet within a few columns: a path is climbed only up to a column
 * that an earlier one of the same call (stamp) has summed, the rest is its sum. -1 once
 * more than *budget new columns have been climbed in all. */
static double path_entries(fr_st *s, int j, long *budget)
{
	const cholmod_factor *L = s->L;
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	int *stack = s->wk, top = 0;
	unsigned *stamp = s->wstamp, now = s->stamp;
	double *root = s->wroot, above = 0;
	for (int c = j;;) {
		if (stamp[c] == now) {
			above = root[c];
			break;
		}
		if (--*budget < 0)
			return -1;
		stack[top++] = c;
		if (Lnz[c] <= 1)
			break;
		c = Li[Lp[c] + 1];
	}
	while (top > 0) { /* the same integer sums, summed from the root down */
		int c = stack[--top];
		root[c] = above = Lnz[c] + (Lnz[c] > 1 ? above : 0);
		stamp[c] = now;
	}
	return root[j];
}

/* root[j]: the entries of L from column j to the root, for every column, in one pass,
 * children before parents */
static void all_roots(const cholmod_factor *L, double *root)
{
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	for (int j = (int)L->n - 1; j >= 0; j--)
		root[j] = Lnz[j] + (Lnz[j] > 1 ? root[Li[Lp[j] + 1]] : 0);
}

/* The predicted cost of applying ch by rank-1 updates (ns, friction.h): per column of the
 * update, the entries of L on the path from its first row to the root (the paths from its
 * other rows join it, once the update has merged them: fill only lengthens a path). A
 * step's few paths are walked (a chain of dependent loads each); when they would visit
 * more than a quarter of the factor's columns (many T1s, judged by the last walk's path
 * length, or found on the way), the entries from every column to the root come instead
 * from one pass over the factor, children before parents. Either way the same integer
 * sums: the choice changes nothing but the time. */
double fr_update_ns(fr_st *s, const fr_change *ch)
{
	const cholmod_factor *L = s->L;
	double *root = s->wroot, ns = 0, per = FR_NS_PAIR_ENTRY;
	int ncol = ch->nup + ch->ndown - ch->npair, walks = 0;
	long budget0 = s->n / 4, budget = budget0;
	int pass = ncol * s->path_cols > budget0;
	if (!pass && ++s->stamp == 0) { /* a new stamp for this call's walks */
		memset(s->wstamp, 0, s->n * sizeof(unsigned));
		s->stamp = 1;
	}
	if (pass)
		all_roots(L, root);
	for (int q = 0; q < ncol; q++) {
		const fr_col *c = q < ch->nup ? &ch->up[q] : &ch->down[q - ch->nup + ch->npair];
		int first = s->n;
		for (int r = 0; r < c->n; r++) {
			int row = s->row[c->v[r]];
			if (row >= 0 && s->pinv[row] < first)
				first = s->pinv[row];
		}
		if (first >= s->n)
			continue;
		double e = -1;
		if (!pass) {
			walks++;
			e = path_entries(s, first, &budget);
		}
		if (e < 0 && !pass) { /* the walks would cost more than the pass: take it */
			all_roots(L, root);
			pass = 1;
		}
		if (pass)
			e = root[first];
		ns += (q < ch->npair ? per : FR_LONE_SHARE * per) * e;
	}
	/* columns per path, for the next step's choice (a walk cut short counts as the
	 * budget spread over the walks begun, enough to choose the pass for as many) */
	if (walks)
		s->path_cols = (double)(budget0 - (budget > 0 ? budget : 0)) / walks;
	return ns;
}

/* One column's pivot in method C1: d' = d + a p^2, g = a p / d', a *= d / d'. 0 if d' is
 * not positive (the updated matrix would not be positive definite). */
static int pivot(double *d, double *a, double p, double *g)
{
	double dn = *d + *a * p * p;
	if (!(dn > 0))
		return 0;
	*g = *a * p / dn;
	*a *= *d / dn;
	*d = dn;
	return 1;
}

/* column j's pivots for the path: p (and p2, the second lane) = w_j, which the path
 * then leaves; 0 if one is not positive */
static inline int pivots(cholmod_factor *L, vm_v2d *w, int j, double *a, double *a2, int two,
			 double *p, double *p2, double *g, double *g2)
{
	double *d = (double *)L->x + ((const int *)L->p)[j];
	*p = w[j][0];
	*p2 = w[j][1];
	w[j] = (vm_v2d){0, 0};
	return pivot(d, a, *p, g) && (!two || pivot(d, a2, *p2, g2));
}

/* row q of a column (row i = Li[q]): w_i -= p l_qi, l_qi += g w_i; with the second lane
 * (a T1's downdate) after the first */
static inline void row1(double *restrict Lx, vm_v2d *restrict w, const int *Li, int q, double p,
			double g)
{
	int i = Li[q];
	double x = w[i][0] - p * Lx[q];
	w[i][0] = x;
	Lx[q] += g * x;
}

static inline void row2(double *restrict Lx, vm_v2d *restrict w, const int *Li, int q, double p,
			double g, double p2, double g2)
{
	int i = Li[q];
	vm_v2d wv = w[i];
	double l = Lx[q], u = wv[0] - p * l;
	l += g * u;
	double u2 = wv[1] - p2 * l;
	w[i] = (vm_v2d){u, u2};
	Lx[q] = l + g2 * u2;
}

/* two adjacent entries of L (their load and store, whatever their alignment) */
static inline vm_v2d load2(const double *x)
{
	vm_v2d v;
	memcpy(&v, x, sizeof v);
	return v;
}

static inline void store2(double *x, vm_v2d v)
{
	memcpy(x, &v, sizeof v);
}

/* Rows q0 .. q1 - 1 of a column, two rows to a vector op (the rows of a column are
 * distinct, so are their w's): each lane does row1's or row2's operations on its row, the
 * same numbers to the bit in half the instructions. */
static void rows1(double *restrict Lx, vm_v2d *restrict w, const int *Li, int q0, int q1, double p,
		  double g)
{
	const vm_v2d P = {p, p}, G = {g, g};
	int q = q0;
	for (; q + 1 < q1; q += 2) {
		int i0 = Li[q], i1 = Li[q + 1];
		vm_v2d x = (vm_v2d){w[i0][0], w[i1][0]} - P * load2(Lx + q);
		w[i0][0] = x[0];
		w[i1][0] = x[1];
		store2(Lx + q, load2(Lx + q) + G * x);
	}
	if (q < q1)
		row1(Lx, w, Li, q, p, g);
}

/* rows q and q + 1 for row2's two lanes: the vectors hold the two rows' values of a lane */
static inline void pair2(double *restrict Lx, vm_v2d *restrict w, const int *Li, int q, vm_v2d P,
			 vm_v2d G, vm_v2d P2, vm_v2d G2)
{
	int i0 = Li[q], i1 = Li[q + 1];
	vm_v2d a = w[i0], b = w[i1], l = load2(Lx + q);
	vm_v2d u = (vm_v2d){a[0], b[0]} - P * l;
	l += G * u;
	vm_v2d u2 = (vm_v2d){a[1], b[1]} - P2 * l;
	w[i0] = (vm_v2d){u[0], u2[0]};
	w[i1] = (vm_v2d){u[1], u2[1]};
	store2(Lx + q, l + G2 * u2);
}

static void rows2(double *restrict Lx, vm_v2d *restrict w, const int *Li, int q0, int q1, double p,
		  double g, double p2, double g2)
{
	const vm_v2d P = {p, p}, G = {g, g}, P2 = {p2, p2}, G2 = {g2, g2};
	int q = q0;
	for (; q + 3 < q1; q += 4) { /* four rows an iteration: 2% off the updates */
		pair2(Lx, w, Li, q, P, G, P2, G2);
		pair2(Lx, w, Li, q + 2, P, G, P2, G2);
	}
	if (q + 1 < q1) {
		pair2(Lx, w, Li, q, P, G, P2, G2);
		q += 2;
	}
	if (q < q1)
		row2(Lx, w, Li, q, p, g, p2, g2);
}

/* The next columns of a path start where nothing predicts them (the factor is in L2,
 * not L1): their first entries are asked for a column or two ahead. A hint only. */
static inline void prefetch_column(const cholmod_factor *L, int j)
{
	int p = ((const int *)L->p)[j];
	const double *x = (const double *)L->x + p;
	const int *i = (const int *)L->i + p;
	__builtin_prefetch(x);
	__builtin_prefetch(x + 8);
	__builtin_prefetch(i);
}

static inline void prefetch_path(const cholmod_factor *L, int j)
{
	prefetch_column(L, j);
	const int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
	if (Lnz[j] > 1)
		prefetch_column(L, Li[Lp[j] + 1]);
}

/* L D L' + sigma w w' in place (Gill, Golub, Murray and Saunders' method C1, on the sparse
 * factor): w has nw distinct rows wi (the factor's order) with values wx. Column j of the
 * path takes p = w_j: d_j' = d_j + a p^2, then w_i -= p l_ij and l_ij += (a p / d_j') w_i
 * for every row i of the column, a *= d_j / d_j'; the path goes on at the column's first
 * row, where w is now nonzero. Fill: the rows of w still ahead are merged into the column
 * first (new entries start at 0; a column without room moves to the end of the factor,
 * cholmod_reallocate_column). The pattern stays chordal (each column's rows below its
 * first lie in that row's column), so once a column needs no new rows none further up the
 * path does: only the first few columns are merged. With wx2 (a T1's downdate, sigma2, on
 * the same rows) the second column is applied on each column just updated by the first:
 * what applying it after the first along the whole path would do, in one pass. Written
 * here rather than calling cholmod_updown, which spends most of its time on workspace
 * and its symbolic pass for updates this small (update: cholmod_updown keeps it for
 * comparison). Returns 0 if a pivot is not positive or memory runs out. */
static int rank1(fr_st *s, const int *wi, const double *wx, const double *wx2, int nw,
		 double sigma, double sigma2)
{
	cholmod_factor *L = s->L;
	int *rows = s->wk, nrow = 0;
	/* the two columns as one two-lane vector per row: one load and one store each */
	vm_v2d *restrict w = s->ww;
	double a = sigma, a2 = sigma2;
	for (int q = 0; q < nw; q++) { /* sorted (at most four) */
		int at = nrow++;
		while (at > 0 && rows[at - 1] > wi[q]) {
			rows[at] = rows[at - 1];
			at--;
		}
		rows[at] = wi[q];
		w[wi[q]] += (vm_v2d){wx[q], wx2 ? wx2[q] : 0};
	}
	if (!nrow)
		return 1;
	int j = rows[0], merging = 1;
	/* rows[1 .. nrow-1]: the rows of w ahead of j, while they may still bring fill */
	memmove(rows, rows + 1, (nrow - 1) * sizeof(int));
	nrow--;
	double p, p2, g, g2 = 0;
	if (!pivots(L, w, j, &a, &a2, wx2 != NULL, &p, &p2, &g, &g2))
		return 0;
	for (;;) {
		int *Lp = L->p, *Li = L->i, *Lnz = L->nz;
		if (merging) {
			int p0 = Lp[j], r = Lnz[j] - 1, add = 0;
			const int *R = Li + p0 + 1;
			for (int k1 = 0, k2 = 0; k2 < nrow;) {
				if (k1 < r && R[k1] < rows[k2])
					k1++;
				else if (k1 < r && R[k1] == rows[k2])
					k1++, k2++;
				else
					add++, k2++;
			}
			if (add) {
				int need = Lnz[j] + add;
				if (need > Lp[((const int *)L->next)[j]] - p0) {
					if (!cholmod_reallocate_column(j, need, L, &s->cc))
						return 0;
					Lp = L->p;
					Li = L->i;
					p0 = Lp[j];
				}
				double *Lx = L->x;
				/* merge from the back, in place */
				int i1 = r - 1, i2 = nrow - 1, out = p0 + r + add;
				while (i2 >= 0) {
					if (i1 >= 0 && Li[p0 + 1 + i1] >= rows[i2]) {
						if (Li[p0 + 1 + i1] == rows[i2])
							i2--;
						Li[out] = Li[p0 + 1 + i1];
						Lx[out--] = Lx[p0 + 1 + i1--];
					} else {
						Li[out] = rows[i2--];
						Lx[out--] = 0;
					}
				}
				Lnz[j] = need;
				s->lnz += add;
			} else {
				merging = 0;
			}
		}
		int p0 = Lp[j], end = p0 + Lnz[j];
		if (end == p0 + 1)
			break;
		/* the column's first row is the next column of the path: its w is final once
		 * that row is done, so the next pivots (a chain of divisions) are taken before
		 * the column's other rows, which do not need them, rather than after */
		double *Lx = L->x, pn, p2n, gn, g2n = 0;
		int jn = Li[p0 + 1];
		prefetch_path(L, jn);
		if (!wx2) {
			row1(Lx, w, Li, p0 + 1, p, g);
			if (!pivots(L, w, jn, &a, &a2, 0, &pn, &p2n, &gn, &g2n))
				return 0;
			rows1(Lx, w, Li, p0 + 2, end, p, g);
		} else {
			row2(Lx, w, Li, p0 + 1, p, g, p2, g2);
			if (!pivots(L, w, jn, &a, &a2, 1, &pn, &p2n, &gn, &g2n))
				return 0;
			rows2(Lx, w, Li, p0 + 2, end, p, g, p2, g2);
		}
		if (merging) {
			nrow = end - p0 - 2;
			memcpy(rows, Li + p0 + 2, nrow * sizeof(int));
		}
		j = jn, p = pn, p2 = p2n, g = gn, g2 = g2n;
	}
	return 1;
}

/* A column of the update in the factor's order (row, value pairs), and with c2 (the
 * same vertices: a T1's downdate after its update) a second one along the same path. */
static int rank1_col(fr_st *s, const fr_col *c, const fr_col *c2, double sigma, double sigma2)
{
	int wi[4], nw = 0;
	double wx[4], wx2[4];
	for (int q = 0; q < c->n; q++) {
		int r = s->row[c->v[q]];
		if (r < 0)
			continue;
		wi[nw] = s->pinv[r];
		wx2[nw] = c2 ? c2->c[q] : 0;
		wx[nw++] = c->c[q];
	}
	return rank1(s, wi, wx, c2 ? wx2 : NULL, nw, sigma, sigma2);
}

/* Each T1's update and downdate in one pass; then lone junctions, updates first: every
 * intermediate matrix is that of a valid tissue, or larger. 1, or 0 on failure (the caller
 * factorizes anew). */
int fr_update(fr_st *s, const fr_change *ch)
{
	double w0 = s->c.profile ? fr_clock() : 0;
	int ok = 1;
	for (int q = 0; q < ch->npair && ok; q++)
		ok = rank1_col(s, &ch->up[q], &ch->down[q], 1, -1);
	for (int q = ch->npair; q < ch->nup && ok; q++)
		ok = rank1_col(s, &ch->up[q], NULL, 1, 0);
	for (int q = ch->npair; q < ch->ndown && ok; q++)
		ok = rank1_col(s, &ch->down[q], NULL, -1, 0);
	if (s->c.profile)
		s->tm_update += fr_clock() - w0;
	return ok;
}

/* n x k matrix of the columns, rows in the factor's order and sorted, fixed vertices
 * dropped (their rows are not in M). */
static cholmod_sparse *columns(fr_st *s, const fr_col *cl, int k)
{
	cholmod_sparse *C = cholmod_allocate_sparse(s->n, k, 4 * (size_t)k, 1, 1, 0, CHOLMOD_REAL,
						    &s->cc);
	if (!C)
		return NULL;
	int *Cp = C->p, *Ci = C->i, nz = 0;
	double *Cx = C->x;
	for (int j = 0; j < k; j++) {
		Cp[j] = nz;
		for (int q = 0; q < cl[j].n; q++) {
			int r = s->row[cl[j].v[q]];
			if (r < 0)
				continue;
			/* insertion into the column's sorted rows (at most four) */
			int p = s->pinv[r], at = nz;
			while (at > Cp[j] && Ci[at - 1] > p) {
				Ci[at] = Ci[at - 1];
				Cx[at] = Cx[at - 1];
				at--;
			}
			Ci[at] = p;
			Cx[at] = cl[j].c[q];
			nz++;
		}
	}
	Cp[k] = nz;
	return C;
}

/* The same change through CHOLMOD's cholmod_updown (for comparison): all updates, then all
 * downdates. 1, or 0 on failure. */
int fr_cholmod_updown(fr_st *s, const fr_change *ch)
{
	double w0 = s->c.profile ? fr_clock() : 0;
	cholmod_sparse *Cu = ch->nup ? columns(s, ch->up, ch->nup) : NULL;
	cholmod_sparse *Cd = ch->ndown ? columns(s, ch->down, ch->ndown) : NULL;
	int ok = (!ch->nup || (Cu && cholmod_updown(1, Cu, s->L, &s->cc))) &&
		 (!ch->ndown || (Cd && cholmod_updown(0, Cd, s->L, &s->cc)));
	cholmod_free_sparse(&Cu, &s->cc);
	cholmod_free_sparse(&Cd, &s->cc);
	s->lnz = fr_nnz(s->L);
	if (s->c.profile)
		s->tm_update += fr_clock() - w0;
	return ok && s->cc.status >= CHOLMOD_OK && s->L->minor >= s->L->n;
}
