/* T1 transitions on the cell-list mesh.
 *
 * Junction a->b with c1 on its left (holds a->b) and c2 on its right (holds b->a); a1
 * precedes a in c1, b1 follows b in c1, a2 follows a in c2, b2 precedes b in c2; c3 is a's
 * third cell, c4 b's. After the rotation b sits on c1's side and a on c2's:
 *   c1: a1 a b b1 -> a1 b b1       c3: a2 a a1 -> a2 a b a1
 *   c2: b2 b a a2 -> b2 a a2       c4: b1 b b2 -> b1 b a b2
 * junction a-a1 becomes b-a1, junction b-b2 becomes a-b2, a-b now separates c3 and c4. */
#include <stdlib.h>
#include <string.h>

#include "vmflow/error.h"
#include "vmflow/geom.h"
#include "vmflow/t1.h"

static int third_cell(const vm_mesh *m, int v, int ca, int cb)
{
	for (int s = 0; s < VM_MAXDEG; s++) {
		int c = m->vcell[VM_MAXDEG * v + s];
		if (c >= 0 && c != ca && c != cb)
			return c;
	}
	return -1;
}

const char *vm_t1_blocked(const vm_mesh *m, int e, vm_t1_cells *cc)
{
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	if (m->fixed[a] || m->fixed[b])
		return "junction touches a fixed vertex";
	if (m->vdeg[a] != 3 || m->vdeg[b] != 3)
		return "vertex of degree < 3 (tissue edge)";
	int c1 = -1, c2 = -1;
	for (int s = 0; s < VM_MAXDEG; s++) {
		int c = m->vcell[VM_MAXDEG * a + s];
		if (c < 0)
			continue;
		int k = vm_cell_find(m, c, a), n = m->cell_nv[c];
		const int *cv = vm_cell_verts(m, c);
		if (cv[(k + 1) % n] == b)
			c1 = c;
		else if (cv[(k + n - 1) % n] == b)
			c2 = c;
	}
	if (c1 < 0 || c2 < 0)
		return "junction on a free edge";
	int c3 = third_cell(m, a, c1, c2), c4 = third_cell(m, b, c1, c2);
	if (c3 < 0 || c4 < 0 || c3 == c4)
		return "degenerate neighbourhood";
	if (m->cell_nv[c1] <= 3 || m->cell_nv[c2] <= 3)
		return "a neighbouring cell is a triangle";
	cc->c1 = c1;
	cc->c2 = c2;
	cc->c3 = c3;
	cc->c4 = c4;
	return NULL;
}

/* Cell c is about to lose its first vertex: its second becomes the anchor of its unwrapped
 * centre. The two vertices' image counts need not agree across a periodic edge (each
 * counts its own crossings), so record the whole boxes that keep the centre continuous. */
static void reanchor(vm_mesh *m, int c)
{
	const int *cv = vm_cell_verts(m, c);
	int o = cv[0], nw = cv[1];
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * o, m->x + 2 * nw, d);
	const double L[2] = {m->box.lx, m->box.ly};
	const int per[2] = {m->box.periodic_x, m->box.periodic_y};
	for (int k = 0; k < 2; k++) {
		if (!per[k])
			continue;
		double u_old = m->x[2 * o + k] + (m->image[2 * o + k] + m->cell_shift[2 * c + k]) * L[k];
		double own = m->x[2 * nw + k] + m->image[2 * nw + k] * L[k];
		m->cell_shift[2 * c + k] = (int)nearbyint((u_old + d[k] - own) / L[k]);
	}
}

static void cell_remove(vm_mesh *m, int c, int v)
{
	int *cv = vm_cell_verts(m, c), n = m->cell_nv[c], k = vm_cell_find(m, c, v);
	memmove(cv + k, cv + k + 1, (n - k - 1) * sizeof(int));
	m->cell_nv[c] = n - 1;
}

/* insert v right after u in cell c */
static void cell_insert_after(vm_mesh *m, int c, int u, int v)
{
	int *cv = vm_cell_verts(m, c), n = m->cell_nv[c], k = vm_cell_find(m, c, u);
	memmove(cv + k + 2, cv + k + 1, (n - k - 1) * sizeof(int));
	cv[k + 1] = v;
	m->cell_nv[c] = n + 1;
}

static int slot_of(const vm_mesh *m, int v, int nb)
{
	for (int s = 0; s < m->vdeg[v]; s++)
		if (m->vnb[VM_MAXDEG * v + s] == nb)
			return s;
	return -1;
}

static void replace_cell(vm_mesh *m, int v, int from, int to)
{
	for (int s = 0; s < VM_MAXDEG; s++)
		if (m->vcell[VM_MAXDEG * v + s] == from)
			m->vcell[VM_MAXDEG * v + s] = to;
}

/* the T1 of junction e, whose cells vm_t1_blocked found (cc, completed with the rewired
 * junctions) */
static int apply(vm_mesh *m, int e, double new_len, vm_t1_cells *cc_)
{
	vm_t1_cells cc = *cc_;
	int a = m->edge[2 * e], b = m->edge[2 * e + 1];
	int grow = m->cell_nv[cc.c3] + 1 > m->cstride || m->cell_nv[cc.c4] + 1 > m->cstride;
	if (grow && vm_mesh_restride(m, 2 * m->cstride))
		return VM_ENOMEM;
	const int *v1 = vm_cell_verts(m, cc.c1), *v2 = vm_cell_verts(m, cc.c2);
	int n1 = m->cell_nv[cc.c1], n2 = m->cell_nv[cc.c2];
	int ka = vm_cell_find(m, cc.c1, a), kb = vm_cell_find(m, cc.c2, b);
	int a1 = v1[(ka + n1 - 1) % n1], b2 = v2[(kb + n2 - 1) % n2];

	/* cells about to lose their first vertex keep their unwrapped centre continuous */
	if (v1[0] == a)
		reanchor(m, cc.c1);
	if (v2[0] == b)
		reanchor(m, cc.c2);

	/* geometry: rotate a->b by +90 degrees about its midpoint */
	double d[2];
	vm_box_delta(&m->box, m->x + 2 * a, m->x + 2 * b, d);
	double l = sqrt(d[0] * d[0] + d[1] * d[1]);
	double ux = l > 0 ? d[0] / l : 1, uy = l > 0 ? d[1] / l : 0;
	/* each vertex moves in its own frame (a to mid - p, b to mid + p), so that wrapping
	 * counts a periodic image only when a vertex really crosses an edge */
	double px = -uy * 0.5 * new_len, py = ux * 0.5 * new_len;
	m->x[2 * a] += 0.5 * d[0] - px;
	m->x[2 * a + 1] += 0.5 * d[1] - py;
	m->x[2 * b] += -0.5 * d[0] + px;
	m->x[2 * b + 1] += -0.5 * d[1] + py;
	vm_mesh_wrap_vertex(m, a);
	vm_mesh_wrap_vertex(m, b);

	/* cells */
	cell_remove(m, cc.c1, a);
	cell_remove(m, cc.c2, b);
	cell_insert_after(m, cc.c3, a, b);
	cell_insert_after(m, cc.c4, b, a);

	/* junctions: a-a1 -> b-a1, b-b2 -> a-b2 */
	int sa = slot_of(m, a, a1), sb = slot_of(m, b, b2);
	int e_aa1 = m->vedge[VM_MAXDEG * a + sa], e_bb2 = m->vedge[VM_MAXDEG * b + sb];
	m->vnb[VM_MAXDEG * a + sa] = b2;
	m->vedge[VM_MAXDEG * a + sa] = e_bb2;
	m->vnb[VM_MAXDEG * b + sb] = a1;
	m->vedge[VM_MAXDEG * b + sb] = e_aa1;
	m->vnb[VM_MAXDEG * a1 + slot_of(m, a1, a)] = b;
	m->vnb[VM_MAXDEG * b2 + slot_of(m, b2, b)] = a;
	m->edge[2 * e_aa1] = b;
	m->edge[2 * e_aa1 + 1] = a1;
	m->edge[2 * e_bb2] = a;
	m->edge[2 * e_bb2 + 1] = b2;
	replace_cell(m, a, cc.c1, cc.c4);
	replace_cell(m, b, cc.c2, cc.c3);
	m->topo_version++;
	cc.e1 = e_aa1;
	cc.e2 = e_bb2;
	*cc_ = cc;
	return VM_OK;
}

int vm_t1_apply(vm_mesh *m, int e, double new_len, vm_t1_cells *out)
{
	vm_t1_cells cc;
	if (vm_t1_blocked(m, e, &cc))
		return VM_EINVAL;
	int rc = apply(m, e, new_len, &cc);
	if (!rc && out)
		*out = cc;
	return rc;
}


void vm_t1_list_free(vm_t1_list *l)
{
	free(l->near);
	memset(l, 0, sizeof *l);
}

/* the junctions at the two vertices of a T1 moved with them: test them from now on */
static void list_mark_t1(const vm_mesh *m, uint64_t *near, int e)
{
	for (int q = 0; q < 2; q++) {
		int v = m->edge[2 * e + q];
		for (int s = 0; s < m->vdeg[v]; s++) {
			int f = m->vedge[VM_MAXDEG * v + s];
			near[f >> 6] |= 1ull << (f & 63);
		}
	}
}

/* junction e: a T1 if it is shorter than the threshold (the length test as in the geometry
 * pass: pairs, the minimum image by masks) and neither blocked nor vetoed; 1 after a T1,
 * 0 if none, < 0 on error. *len2 = its squared length. */
static int t1_try(vm_mesh *m, const vm_vbox *vb, int e, double th2, double new_len,
		  vm_t1_veto_fn veto, void *vdata, vm_t1_done_fn done, void *ddata, double *len2)
{
	const vm_v2d *X = (const vm_v2d *)m->x;
	vm_v2d d = vm_vbox_delta(vb, X[m->edge[2 * e + 1]] - X[m->edge[2 * e]]);
	*len2 = d[0] * d[0] + d[1] * d[1];
	if (*len2 >= th2)
		return 0;
	vm_t1_cells cc;
	if (vm_t1_blocked(m, e, &cc) || (veto && veto(vdata, e)))
		return 0;
	int rc = apply(m, e, new_len, &cc); /* the cells just found: not looked for again */
	if (rc)
		return rc;
	if (done)
		done(ddata, e, &cc);
	return 1;
}

int vm_t1_pass(vm_mesh *m, double threshold, double new_len, vm_t1_veto_fn veto, void *vdata,
	       vm_t1_done_fn done, void *ddata)
{
	int count = 0;
	double th2 = threshold * threshold, len2;
	const vm_vbox vb = vm_vbox_of(&m->box);
	for (int e = 0; e < m->ne; e++) {
		int rc = t1_try(m, &vb, e, th2, new_len, veto, vdata, done, ddata, &len2);
		if (rc < 0)
			return rc;
		count += rc;
	}
	return count;
}

int vm_t1_pass_listed(vm_mesh *m, vm_t1_list *l, double moved, double threshold,
		      double new_len, vm_t1_veto_fn veto, void *vdata, vm_t1_done_fn done,
		      void *ddata)
{
	double skin = l->skin, th2 = threshold * threshold;
	const vm_vbox vb = vm_vbox_of(&m->box);
	l->moved += moved;
	/* a junction off the list was >= threshold + 2 skin long, and each end has moved
	 * less than skin since: it is still >= threshold (NaN compares false: rebuild) */
	int rebuild = l->mesh != m || l->ne != m->ne || l->version != m->topo_version ||
		      !l->near || !(l->moved < 0.999 * skin);
	int count = 0;
	if (rebuild) {
		if (l->mesh != m || l->ne != m->ne || !l->near) {
			double keep_skin = l->skin;
			vm_t1_list_free(l);
			l->skin = keep_skin;
			l->nwords = (m->ne + 63) / 64;
			l->near = malloc((size_t)(l->nwords ? l->nwords : 1) * sizeof(uint64_t));
			if (!l->near)
				return VM_ENOMEM;
			l->mesh = m;
			l->ne = m->ne;
		}
		l->moved = 0;
		memset(l->near, 0, (size_t)l->nwords * sizeof(uint64_t));
		double keep = (threshold + 2 * skin) * (threshold + 2 * skin);
		for (int e = 0; e < m->ne; e++) {
			double len2;
			int rc = t1_try(m, &vb, e, th2, new_len, veto, vdata, done, ddata, &len2);
			if (rc < 0)
				return rc;
			if (len2 < keep)
				l->near[e >> 6] |= 1ull << (e & 63);
			if (rc) {
				list_mark_t1(m, l->near, e);
				count++;
			}
		}
	} else {
		/* the listed junctions in index order; a T1 may list later ones of this word
		 * or of later words, which this pass then tests too (as vm_t1_pass would) */
		for (int w = 0; w < l->nwords; w++) {
			uint64_t bits = l->near[w];
			while (bits) {
				int b = __builtin_ctzll(bits), e = 64 * w + b;
				double len2;
				int rc = t1_try(m, &vb, e, th2, new_len, veto, vdata, done, ddata, &len2);
				if (rc < 0)
					return rc;
				if (rc) {
					list_mark_t1(m, l->near, e);
					count++;
				}
				bits = b == 63 ? 0 : l->near[w] & (~0ull << (b + 1));
			}
		}
	}
	l->version = m->topo_version;
	return count;
}
