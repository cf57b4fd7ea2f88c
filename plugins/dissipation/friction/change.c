/* A step's T1s as a change of M: the columns of its rank-1 updates and downdates, and the
 * junctions they deleted (for the next ordering, order.c). Combinatorics only: nothing here
 * touches the factor.
 *
 * A T1 swaps junctions X-q1, Y-q2 for Y-q1, X-q2 and keeps every degree: with
 * x = e_X - e_Y and y = e_q1 - e_q2, M changes by eta (x y' + y x')
 * = (eta/2) ((x+y)(x+y)' - (x-y)(x-y)'): one rank-1 update (x + y) and one downdate (x - y),
 * half the columns of updating the four junctions one by one, applied together in one pass
 * along their common path (update.c). Junctions that a step rewires and then restores
 * cost nothing. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "friction.h"

/* Remember a junction a-b that a T1 deleted, in the ring that orderings are made for (the
 * oldest one is forgotten). */
static void deleted(fr_st *s, int a, int b)
{
	if (!s->hcap || s->row[a] < 0 || s->row[b] < 0)
		return;
	s->hist[2 * s->hpos] = a;
	s->hist[2 * s->hpos + 1] = b;
	s->hpos = (s->hpos + 1) % s->hcap;
	if (s->hlen < s->hcap)
		s->hlen++;
}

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
		deleted(s, del[i].a, del[i].b);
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
int fr_change_of_step(fr_st *s, const vm_mesh *m, const int *rewired, int k, fr_change *ch)
{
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
		deleted(s, v[0], v[2]);
		deleted(s, v[1], v[3]);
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
