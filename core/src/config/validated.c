/* The integrator settings docs/integrators.md validated for each dissipation model (its
 * section "The fast setting across the study": every observable of the study against
 * Euler dt = 0.01, three seeds), as one table: the one home of that rule. A stage outside
 * it still runs; vmflow says so, naming the combination and the section. A dissipation
 * plugin the table does not name (one of your own) is not judged. */
#include <string.h>

#include "config/config.h"

static const struct {
	const char *dissipation, *integrator;
	double max_dt; /* the largest validated step (0: any; adaptive) */
} validated[] = {
	{"internal", "euler", 0.01},  {"internal", "heun", 0.16}, {"internal", "bs32", 0},
	{"mixed", "euler", 0.01},     {"mixed", "heun", 0.04},
	{"substrate", "euler", 0.01},
};
#define NVALID ((int)(sizeof validated / sizeof validated[0]))

int vm_pipeline_check_validated(const vm_pipeline *pl, vm_diag *d)
{
	int warned = 0;
	for (int s = 0; s < pl->nstages; s++) {
		const vm_stage *st = &pl->stages[s];
		const char *dn = st->dissipation.p->name, *in = st->integrator.p->name;
		double dt = st->integrator.dt;
		char what[256] = "";
		int known = 0, ok = 0;
		for (int k = 0; k < NVALID; k++) {
			if (strcmp(validated[k].dissipation, dn))
				continue;
			size_t at = strlen(what);
			snprintf(what + at, sizeof what - at, "%s%s", known ? ", " : "",
				 validated[k].integrator);
			at = strlen(what);
			if (validated[k].max_dt > 0)
				snprintf(what + at, sizeof what - at, " dt <= %g", validated[k].max_dt);
			known = 1;
			if (!strcmp(validated[k].integrator, in) &&
			    (validated[k].max_dt == 0 || dt <= validated[k].max_dt * (1 + 1e-12)))
				ok = 1;
		}
		if (!known || ok)
			continue;
		const vm_stage *pv = s ? &pl->stages[s - 1] : NULL; /* said once for a run of them */
		if (pv && pv->dissipation.p == st->dissipation.p &&
		    pv->integrator.p == st->integrator.p && pv->integrator.dt == dt)
			continue;
		vm_diag_add(d, "%s: warning: stage '%s'%s: integrator %s dt = %g under %s dissipation "
			    "is outside what docs/integrators.md validated for it (%s; section \"The "
			    "fast setting across the study\"): the run goes on, its observables may "
			    "differ from the reference; e.g. --set 'integrator={plugin: euler, dt: "
			    "0.01}'", st->integrator.where, st->name,
			    s + 1 < pl->nstages ? " (and those after it like it)" : "", in, dt, dn,
			    what);
		warned++;
	}
	return warned;
}
