/* T1 transitions (docs/model.md, "T1 transitions"). */
#ifndef VMFLOW_T1_H
#define VMFLOW_T1_H

#include "vmflow/mesh.h"

/* The four cells of a T1 on junction a-b: c1 holds a->b (loses a), c2 holds b->a (loses b),
 * c3 is a's third cell (gains b), c4 is b's third cell (gains a). */
typedef struct vm_t1_cells {
	int c1, c2, c3, c4;
	int e1, e2; /* set by vm_t1_apply: the junctions rewired (a-a1 -> b-a1, b-b2 -> a-b2) */
} vm_t1_cells;

/* Whether every periodic side of the box is 8 or more: the T1 list's bounds (a look's
 * gap, a cell's margin) speak of walks within 2 of a junction or a cell's centre, whose
 * offsets are their own only where half a side is 4 or more (vm_t1_list below). */
static inline int vm_t1_box_roomy(const vm_vbox *vb)
{
	return vb->half[0] >= 4 && vb->half[1] >= 4;
}

typedef int (*vm_t1_veto_fn)(void *data, int e);
typedef void (*vm_t1_done_fn)(void *data, int e, const vm_t1_cells *c);
/* The domain's hold on a T1's new vertices (a channel's walls: the boundary's confine):
 * put back inside the domain every vertex of m outside it, with the veto's data; the
 * number moved, or a negative error. The pass calls it after a T1 of junction e that
 * leaves one of its four cells unsound, and judges the cells again: a T1 is judged, and
 * may be kept, where the domain holds its vertices. It may move others than the T1's two,
 * e's ends (an earlier T1 of the pass, sound as the rule put it, may have left one
 * outside): the listed pass then knows of a move that no bound counts, and makes every
 * turn-over look due. A pass moves no vertex but the ends of the junctions it gives a T1
 * (the tries it undoes put theirs back), so a domain that held every vertex before the
 * pass need look only at e's ends and those of the T1s done (vm_t1_done_fn) before. */
typedef int (*vm_t1_place_fn)(void *data, vm_mesh *m, int e);

/* Can junction e undergo a T1? 0 if yes; otherwise a reason (static string). Junctions with
 * a fixed vertex, on a free edge, or next to a triangle cannot. */
const char *vm_t1_blocked(const vm_mesh *m, int e, vm_t1_cells *cells);

/* Rotate junction e by 90 degrees about its midpoint to length new_len and rewire the four
 * cells. Keeps vertex, junction and cell counts; bumps topo_version. */
int vm_t1_apply(vm_mesh *m, int e, double new_len, vm_t1_cells *cells);

/* Every junction shorter than threshold, and every junction shorter than turnover that
 * has turned over (the two junctions on either side of it in one of its cells cross: a
 * corner of the cell closed through zero before the junction got short), that is not
 * blocked or vetoed undergoes a T1, unless the T1 would leave one of its four cells
 * crossed or inverted that was not before: then it is undone and tried again at the next
 * pass. A T1 that leaves a cell unsound is judged again with its new vertices where
 * place (if not NULL) puts them. Returns the number performed (or a negative error). */
int vm_t1_pass(vm_mesh *m, double threshold, double new_len, double turnover,
	       vm_t1_veto_fn veto, vm_t1_place_fn place, void *vdata, vm_t1_done_fn done,
	       void *ddata);

/* The same pass, testing only the junctions that can be short (a Verlet list): when the
 * list is built (a full pass) it keeps every junction shorter than
 * max(threshold, turnover) + 2 skin;
 * until the vertices may have moved by skin since (the sum of the callers' bounds
 * `moved` on how far any vertex went between passes, relative to a common translation if
 * the caller likes: the pass reads differences of positions only), no other junction can have shrunk
 * below threshold or turnover, and a pass tests the listed ones and those at the vertices of a T1,
 * in the same order as vm_t1_pass, with the same result. Reaching skin, a moved of
 * INFINITY (positions changed in an unknown way) or a topology change made elsewhere
 * (topo_version) rebuilds it. The turn-over look of a listed junction is skipped while it
 * cannot have turned over: a look that finds no crossing notes half the gap between the
 * closest pair of junctions it compares (and the length a neighbour has to lose to be
 * compared too), and no vertex has moved that far since (the same sum of `moved`); a T1
 * brings the looks near it forward by as much as it moved its vertices, and makes due
 * the looks that read the adjacency it changed. A listed junction is not measured again
 * while it cannot have changed sides of threshold or turnover (calm: its length at its
 * last measure, less twice the same sum since, or more; a T1 at one of its ends measures
 * it anew). A pass with another threshold or turnover than the last rebuilds the list.
 * The bounds speak of walks within 2 of a junction or a cell's centre: in a box with a
 * periodic side under 8 they can fail (a walk meets another image of where it started),
 * and a run there takes vm_t1_pass instead (step.c). Zero-initialise; free with
 * vm_t1_list_free. */
typedef struct vm_t1_list {
	const vm_mesh *mesh;   /* the mesh it was built for */
	int ne, nwords;
	double skin;           /* > 0 */
	double moved;          /* bound on any vertex's move since the list was built */
	uint64_t *near;        /* bit e: junction e is tested */
	uint64_t version;      /* mesh->topo_version after the last pass */
	double total;          /* bound on any vertex's move since due[] was last rebased */
	double *due;           /* junction e's turn-over look is due once total >= due[e] */
	double *seen;          /* the total at junction e's last look */
	long looks, skipped;   /* turn-over looks done and skipped (tests, benchmarks) */
	double threshold, turnover; /* the last pass's */
	/* junction e stays on its side of threshold and turnover while total < calm[e]:
	 * longer than both (under[e] 0) or between them (1, its look due as due[e] says) */
	double *calm;
	unsigned char *under;
	/* the core's, for a pass on several threads: the turn-over looks due at the
	 * pass's start that found nothing (their lengths and gaps), and the vertices a T1
	 * of the pass came near (stamped) */
	unsigned char *scan;
	double *scan_len2, *scan_gap;
	uint32_t *dirty, stamp;
	int scan_ne, scan_nv;
	/* cell c is a simple polygon while total < cert[c] (its vertices have moved less
	 * than the margin its star-shaped test left): no junction of it has turned over, and
	 * their looks are not made. -INFINITY: not known. cert[nc + c]: a cell that did not
	 * pass is not asked again while total is below it. */
	double *cert;
	int cert_nc;
	int no_cert; /* 1: no cell is ever known simple, every look made as its gap says (the
		      * tests of the looks' gaps); set before the list's first pass */
} vm_t1_list;

int vm_t1_pass_listed(vm_mesh *m, vm_t1_list *l, double moved, double threshold,
		      double new_len, double turnover, vm_t1_veto_fn veto,
		      vm_t1_place_fn place, void *vdata, vm_t1_done_fn done, void *ddata);
void vm_t1_list_free(vm_t1_list *l);

#endif
