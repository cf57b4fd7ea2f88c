/* The whole-step rule: when a span of time is a whole number of steps. The core judges
 * a stage's length, an observer's interval and its sampling grid by it; an observer that
 * asks the same of a time (msd: is this sample on the grid?) uses it too. */
#ifndef VMFLOW_STEPS_H
#define VMFLOW_STEPS_H

/* A span of time is a whole number of steps of dt when span / dt lies within
 * VM_STEPS_TOL max(1, |span / dt|) of a whole number: relative, because the rounding of
 * times written in decimal (until: 6e5, dt: 0.01) or added up by the loop grows with the
 * number of steps; 1e-9 is millions of roundings, and a mistake of half a step passes
 * only beyond 5e8 steps. *n gets span / dt rounded to the nearest whole
 * number (n may be NULL). A stage's length, an observer's interval, the start of a
 * stage's sampling grid and an instant on that grid are all judged by this one rule. */
#define VM_STEPS_TOL 1e-9
int vm_steps_whole(double span, double dt, double *n);

#endif
